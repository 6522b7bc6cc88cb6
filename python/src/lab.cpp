// The lab as `_lookahead.lab_experiment` (one experiment of the lab at a
// profile, its tables, findings and metadata) and `_lookahead.lab_report`
// (the report of `lookahead report`, single process). Both run without the
// GIL and stop on Ctrl-C (KeyboardInterrupt); the names, settings and their
// checks are the lab's own.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/lab/experiment.hpp>
#include <lookahead/lab/questions.hpp>
#include <lookahead/lab/report.hpp>

#include "bindings.hpp"
#include "interrupt.hpp"

namespace py = pybind11;

namespace lookahead::python {

namespace {

using Params = std::map<std::string, std::vector<double>>;

// The most a Python call may ask for, as `lookahead report` bounds its flags.
constexpr int kMaxSeeds = lab::kMaxSeeds;
constexpr int kMaxThreads = lab::kMaxThreads;
constexpr long long kMaxSeed = lab::report::kMaxReportSeed;

int checked_seeds(std::optional<long long> seeds, const char* who) {
  if (!seeds) return 0;
  if (*seeds < 1 || *seeds > kMaxSeeds)
    throw make_error(who, ": seeds = ", *seeds, " is out of range [1, ", kMaxSeeds,
                     "] (None: the profile's)");
  return static_cast<int>(*seeds);
}

std::uint64_t checked_seed(long long seed, const char* who) {
  if (seed < 0 || seed > kMaxSeed)
    throw make_error(who, ": seed = ", seed, " is out of range [0, ", kMaxSeed, "]");
  return static_cast<std::uint64_t>(seed);
}

// A table as (header, labels, rows): rows a float64 (rows, columns) array.
py::dict table_dict(const lab::ExperimentTable& t) {
  const CsvTable& c = t.table;
  const auto nr = static_cast<py::ssize_t>(c.rows.size());
  const auto nc = static_cast<py::ssize_t>(c.header.size());
  py::array_t<double> values({nr, nc});
  auto w = values.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < nr; ++r) {
    const auto& row = c.rows[std::size_t(r)];
    if (static_cast<py::ssize_t>(row.size()) != nc)
      throw make_error("experiment table '", t.suffix, "': row ", r, " has ", row.size(),
                       " values for ", nc, " columns");
    for (py::ssize_t k = 0; k < nc; ++k) w(r, k) = row[std::size_t(k)];
  }
  py::dict d;
  d["suffix"] = t.suffix;
  d["caption"] = t.caption;
  d["header"] = c.header;
  d["labels"] = c.labels;
  d["values"] = values;
  return d;
}

const char* predicts_text(lab::Evidence::Predicts p) {
  return p == lab::Evidence::Predicts::Higher  ? "higher"
         : p == lab::Evidence::Predicts::Lower ? "lower"
                                               : "same";
}

py::dict finding_dict(const lab::ExperimentSpec& spec, const lab::Finding& f) {
  py::dict d;
  d["text"] = f.text;
  d["verdict"] = f.verdict;
  d["claim"] = f.claim;
  d["claim_text"] = f.claim.empty() ? std::string() : lab::find_claim(f.claim).text;
  d["question"] = f.claim.empty() ? lab::finding_question(spec, f) : std::string();
  py::dict numbers;
  for (const auto& [name, value] : f.numbers) numbers[name.c_str()] = value;
  d["numbers"] = numbers;
  py::list evidence;
  for (const auto& e : f.evidence) {
    py::dict x;
    x["name"] = e.name;
    x["what"] = e.what;
    x["effect"] = e.effect;
    x["standard_error"] = e.standard_error;
    x["tolerance"] = e.tolerance;
    x["n"] = e.n;
    x["deterministic"] = e.deterministic;
    x["ceiling"] = e.ceiling;
    x["predicts"] = predicts_text(e.predicts);
    x["verdict"] = lab::judge(e);
    evidence.append(x);
  }
  d["evidence"] = evidence;
  return d;
}

py::dict spec_dict(const lab::ExperimentSpec& spec) {
  py::dict d;
  d["name"] = spec.name;
  d["family"] = spec.family;
  d["title"] = spec.title;
  d["questions"] = spec.questions;
  d["default_threads"] = spec.default_threads;
  d["measures_time"] = spec.measures_time;
  py::list params;
  for (const auto& p : spec.params) {
    py::dict x;
    x["key"] = p.key;
    x["description"] = p.description;
    x["low"] = p.lo;
    x["high"] = p.hi;
    x["integer"] = p.integer;
    x["list"] = p.list;
    params.append(x);
  }
  d["settings"] = params;
  return d;
}

py::dict lab_experiment(const std::string& name, const std::string& profile,
                        std::optional<long long> seeds, long long seed,
                        std::optional<long long> threads, const Params& params) {
  const char* who = "experiment";
  const lab::ExperimentSpec& spec = lab::find_experiment(name);  // lists the valid names
  lab::ExperimentSettings s;
  s.profile = lab::parse_experiment_profile(profile, "profile");
  s.seeds = checked_seeds(seeds, who);
  s.seed = checked_seed(seed, who);
  if (threads && (*threads < 1 || *threads > kMaxThreads))
    throw make_error(who, ": threads = ", *threads, " is out of range [1, ", kMaxThreads,
                     "] (None: the experiment's ", spec.default_threads, ")");
  s.threads = threads ? static_cast<int>(*threads) : spec.default_threads;
  s.params = params;
  lab::validate_params(name, s.params, spec.params);  // "<name>.<key>: ... (valid: ...)"
  for (const auto& [key, values] : s.params)
    if (values.size() > lab::kMaxSettingValues)
      throw make_error(who, ": ", name, ".", key, " has ", values.size(), " values, more than ",
                       lab::kMaxSettingValues, " (each is a run of the sweep)");
  lab::ExperimentResult result;
  double seconds = 0.0;
  {
    const InterruptScope interrupt;  // Ctrl-C: KeyboardInterrupt
    const py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    result = lab::run_experiment(spec, s);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  py::dict out = spec_dict(spec);
  out["profile"] = lab::to_string(s.profile);
  out["seeds"] = seeds ? py::object(py::int_(s.seeds)) : py::object(py::none());
  out["seed"] = s.seed;
  out["threads"] = s.threads;
  out["params"] = s.params;
  out["wall_seconds"] = seconds;
  py::list tables;
  for (const auto& t : result.tables) tables.append(table_dict(t));
  out["tables"] = tables;
  py::list findings;
  for (const auto& f : result.findings) findings.append(finding_dict(spec, f));
  out["findings"] = findings;
  return out;
}

// `lookahead report` in this process: the plan checked (only, ranges) and
// the output checked before any experiment runs, then the lab's report.
py::dict lab_report(const std::string& profile, const std::string& out,
                    std::optional<long long> seeds, long long seed,
                    std::optional<std::vector<std::string>> only, long long jobs, bool latex,
                    bool quiet, const std::string& command_line, const std::string& identity) {
  const char* who = "report";
  lab::report::ReportRequest r;
  r.source = "(lookahead.report)";
  r.profile = lab::parse_experiment_profile(profile, "profile");
  r.seeds = checked_seeds(seeds, who);
  r.seed = static_cast<long long>(checked_seed(seed, who));
  if (jobs < 1 || jobs > lab::report::kMaxJobs)
    throw make_error(who, ": jobs = ", jobs, " is out of range [1, ", lab::report::kMaxJobs, "]");
  r.jobs = static_cast<int>(jobs);
  r.only = std::move(only);
  r.only_flag = "only";
  lab::report::ReportConfig config = lab::report::plan_report(r);
  lab::report::ReportOutput output;
  output.out = out;
  output.latex = latex;
  output.quiet = quiet;
  output.command_line = command_line;
  output.identity = identity;
  lab::report::ReportWritten written;
  {
    const InterruptScope interrupt;  // Ctrl-C: KeyboardInterrupt, no report written
    const py::gil_scoped_release release;
    written = lab::report::write_report(config, output);
  }
  py::dict d;
  d["out"] = written.directory.string();
  d["index_md"] = (written.directory / "index.md").string();
  d["index_html"] = (written.directory / "index.html").string();
  d["summary_json"] = (written.directory / "summary.json").string();
  d["latex_note"] = written.latex_note;
  py::list names;
  for (const auto& p : config.plan) names.append(p.spec->name);
  d["experiments"] = names;
  return d;
}

}  // namespace

void bind_lab(py::module_& m) {
  m.attr("lab_version") = LOOKAHEAD_VERSION;
  m.def("lab_experiment_names", &lab::experiment_names);
  m.def(
      "lab_experiment_spec",
      [](const std::string& name) { return spec_dict(lab::find_experiment(name)); },
      py::arg("name"));
  m.def("lab_experiment", &lab_experiment, py::arg("name"), py::arg("profile"), py::arg("seeds"),
        py::arg("seed"), py::arg("threads"), py::arg("params"));
  m.def("lab_report", &lab_report, py::arg("profile"), py::arg("out"), py::arg("seeds"),
        py::arg("seed"), py::arg("only"), py::arg("jobs"), py::arg("latex"), py::arg("quiet"),
        py::arg("command_line"), py::arg("identity"));
}

}  // namespace lookahead::python
