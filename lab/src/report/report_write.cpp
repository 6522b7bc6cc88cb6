// The report from a request to its installed directory: the plan (only,
// settings, ranges, checked against the specs), then the single-process
// flow of `lookahead report` — check the output, run the cells (kept in a
// store beside the report), write the document, summary and files into a
// temporary directory and swap it into place.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <set>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/lab/plot.hpp>
#include <lookahead/lab/report.hpp>

namespace lookahead::lab::report {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// Writes the finished report into the fresh temporary directory `tmp`.
// Returns the note on report.tex / report.pdf ("" without latex).
std::string write_files(const ReportOutput& output, const ReportInputs& in, const fs::path& tmp) {
  const ReportDocument doc = build_document(in);
  OutputSet files;
  const auto md = files.add("--out", (tmp / "index.md").string());
  const auto html = files.add("--out", (tmp / "index.html").string());
  const auto summary = files.add("--out", (tmp / "summary.json").string());
  files.set(md, render_markdown(doc));
  files.set(html, render_html(doc, tmp.string()));
  // Paths and the command line may hold bytes that are not UTF-8: JSON
  // shows them as U+FFFD instead of failing.
  files.set(summary,
            summary_json(in).dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  if (output.latex) files.set(files.add("--out", (tmp / "report.tex").string()), render_latex(doc));
  files.commit();
  if (!output.latex) return "";
  if (!have_program("pdflatex"))
    return "report.tex written; install pdflatex (Debian: texlive-latex-recommended) for "
           "report.pdf";
  const std::string cmd = "cd '" + tmp.string() +
                          "' && pdflatex -interaction=nonstopmode -halt-on-error report.tex "
                          ">pdflatex.log 2>&1 && pdflatex -interaction=nonstopmode "
                          "-halt-on-error report.tex >>pdflatex.log 2>&1";
  return std::system(cmd.c_str()) == 0
             ? "report.pdf written"
             : "pdflatex failed (see pdflatex.log); report.tex is complete";
}

void check_range(const std::string& what, long long v, long long lo, long long hi) {
  if (v < lo || v > hi) throw make_error(what, " = ", v, " is out of range [", lo, ", ", hi, "]");
}

}  // namespace

ReportConfig plan_report(const ReportRequest& r) {
  ReportConfig rc;
  rc.source = r.source;
  rc.profile = r.profile;
  check_range("seeds", r.seeds, 0, kMaxSeeds);
  check_range("jobs", r.jobs, 1, kMaxJobs);
  check_range("seed", r.seed, 0, kMaxReportSeed);
  rc.seeds = r.seeds;
  rc.jobs = r.jobs;
  rc.seed = r.seed;
  const std::vector<std::string> names_all = lab::experiment_names();
  const auto& fams = lab::families();
  // only: experiment or family names. Given, it must name something: an
  // empty list is a mistake, not "everything".
  std::set<std::string> only;
  if (r.only) {
    if (r.only->empty())
      throw make_error(r.only_flag, ": the list is empty (name experiments or families, or leave ",
                       r.only_flag, " out)");
    for (const auto& item : *r.only) {
      if (item.empty()) throw make_error(r.only_flag, ": the list has an empty name");
      const bool known = std::find(names_all.begin(), names_all.end(), item) != names_all.end() ||
                         std::find(fams.begin(), fams.end(), item) != fams.end();
      if (!known) {
        std::vector<std::string> valid = fams;
        valid.insert(valid.end(), names_all.begin(), names_all.end());
        throw make_error(r.only_flag, ": '", item,
                         "' is not an experiment or family (valid: ", join(valid), ")");
      }
      only.insert(item);
    }
  }
  for (const auto& [name, entry] : r.experiments)
    if (std::find(names_all.begin(), names_all.end(), name) == names_all.end())
      throw make_error(r.source, ": [experiment.", name,
                       "] is not an experiment (valid: ", join(names_all), ")");
  nlohmann::json run_list = nlohmann::json::array();
  for (const lab::ExperimentSpec* spec : lab::experiments()) {
    const std::string& name = spec->name;
    const auto found = r.experiments.find(name);
    const ExperimentEntry entry = found == r.experiments.end() ? ExperimentEntry{} : found->second;
    Planned p;
    p.spec = spec;
    p.settings.profile = rc.profile;
    p.settings.seeds = entry.seeds.value_or(rc.seeds);
    p.settings.seed = static_cast<std::uint64_t>(rc.seed);
    p.settings.threads = entry.threads.value_or(spec->default_threads);
    check_range(r.source + ": experiment." + name + ".threads", p.settings.threads, 1, kMaxThreads);
    check_range(r.source + ": experiment." + name + ".seeds", p.settings.seeds, 0, kMaxSeeds);
    p.settings.params = entry.params;
    for (const auto& [key, values] : p.settings.params)
      if (values.size() > kMaxSettingValues)
        throw make_error(r.source, ": experiment.", name, ".", key, " has ", values.size(),
                         " values, more than ", kMaxSettingValues, " (each is a run of the sweep)");
    try {
      lab::validate_params(name, p.settings.params, spec->params);
    } catch (const Error& e) {
      throw make_error(r.source, ": experiment.", e.what());
    }
    const bool chosen = only.empty() || only.count(name) || only.count(spec->family);
    if (entry.enabled && chosen) {
      run_list.push_back({{"name", name},
                          {"family", spec->family},
                          {"threads", p.settings.threads},
                          {"seeds", p.settings.seeds},
                          {"params", p.settings.params}});
      rc.plan.push_back(std::move(p));
    }
  }
  if (rc.plan.empty())
    throw make_error("report: no experiment selected (check ", r.only_flag, " and 'enabled')");
  rc.as_json = {{"source", rc.source}, {"profile", lab::to_string(rc.profile)},
                {"seeds", rc.seeds},   {"seed", rc.seed},
                {"jobs", rc.jobs},     {"experiments", run_list}};
  return rc;
}

ReportWritten write_report(ReportConfig& rc, const ReportOutput& output, RemoteCells* remote) {
  // Every check of the output comes before the first experiment.
  const fs::path out = report_directory(output.out);
  check_replaceable(out, output.out);
  if (!gnuplot_available())
    throw Error("report: gnuplot is not installed (run scripts/setup; Debian package gnuplot-nox)");
  if (const int stale = remove_stale_temporaries(out); stale > 0 && !output.quiet)
    std::cerr << "report: removed " << stale << " temporary director" << (stale == 1 ? "y" : "ies")
              << " left by an interrupted run\n";
  const std::string started = utc_now();
  const auto t0 = Clock::now();
  if (!output.quiet)
    std::cerr << "report: " << rc.plan.size() << " experiments, profile "
              << lab::to_string(rc.profile) << ", "
              << (remote ? std::to_string(remote->workers()) + " MPI worker ranks"
                         : std::to_string(rc.jobs) + " in parallel")
              << " -> " << output.out << "\n";
  std::error_code ec;
  fs::create_directories(out.parent_path(), ec);
  if (ec)
    throw make_error("--out: cannot create '", out.parent_path().string(), "': ", ec.message());
  // Finished cells are kept beside the report until it is installed: a
  // killed run, rerun with the same command, runs only what is left.
  const fs::path cells_dir = cells_directory_for(out);
  const lab::CellStore store(cells_dir.string(), output.identity);
  const std::vector<Outcome> outcomes = run_plan(rc.plan, rc.jobs, output.quiet, &store, remote);
  std::vector<std::string> failed;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (!outcomes[i].error.empty())
      failed.push_back(rc.plan[i].spec->name + ": " + outcomes[i].error);
  if (!failed.empty())
    throw make_error("report: ", failed.size(), " experiment(s) failed, no report written (",
                     join(failed, "; "), "); the finished cells are kept in '", cells_dir.string(),
                     "' for a rerun");
  const fs::path tmp = temporary_for(out);
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp / "figures", ec);
  if (!ec) fs::create_directories(tmp / "data", ec);
  if (ec)
    throw make_error("--out: cannot create the temporary report '", tmp.string(),
                     "': ", ec.message());
  ReportWritten written;
  written.directory = out;
  try {
    ReportInputs in;
    in.config = &rc;
    in.outcomes = &outcomes;
    in.command_line = output.command_line;
    in.started = started;
    in.machine = machine_json();
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const auto& o = outcomes[i];
      auto files = write_experiment_files(*rc.plan[i].spec, o.result, (tmp / "data").string(),
                                          (tmp / "figures").string());
      // Paths in the report are relative to it.
      for (auto& f : files) {
        f.csv = fs::relative(f.csv, tmp).string();
        if (!f.png.empty()) f.png = fs::relative(f.png, tmp).string();
      }
      in.files[o.result.name] = files;
    }
    in.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    written.latex_note = write_files(output, in, tmp);
    write_manifest(tmp);
    const auto kept = install_report(tmp, out);
    fs::remove_all(cells_dir, ec);  // the report holds every cell's numbers now
    if (kept)
      std::cerr << "report: files that the earlier report did not write were added to '"
                << output.out << "' while this one ran; they are kept in '" << kept->string()
                << "'\n";
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    throw make_error("--out: cannot write the report at '", output.out, "': ", e.code().message());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  return written;
}

}  // namespace lookahead::lab::report
