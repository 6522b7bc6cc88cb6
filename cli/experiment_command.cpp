// `lookahead experiment <name>`: runs one experiment of any family (MPC,
// Dyna-Q, search, MuZero) through the same code as `lookahead report`,
// prints its tables and findings, and writes DIR/<name>[-<table>].csv and,
// with gnuplot, the matching PNG figures. `--set key=v1,v2` overrides one
// of the experiment's own settings (the keys of [experiment.<name>] in a
// report config); `--list-params` lists them.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include <unistd.h>

#include <lookahead/dist/ranks.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/lab/experiment.hpp>

#include <lookahead/lab/experiment_output.hpp>
#include <lookahead/lab/plot.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"
#include "report_cli.hpp"

namespace lookahead::cli {

namespace {

struct ExperimentArgs {
  std::string name;
  std::string out = "results/experiments";
  bool quick = false;            // --quick: the same as --profile quick
  std::string profile = "full";  // tiny | quick | full
  int threads = 2;
  bool no_plot = false;
  bool quiet = false;
  std::vector<std::string> sets;  // --set KEY=V1,V2,...
  bool list_params = false;
};

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// The experiment's settings, one line each: key, what values it takes, description.
std::string describe_params(const std::string& name,
                            const std::vector<lab::ExperimentParam>& spec) {
  std::ostringstream os;
  if (spec.empty()) {
    os << name << ": no settings to override\n";
    return os.str();
  }
  os << name << ": settings for --set KEY=V1,V2,... (or [experiment." << name
     << "] in a report config); unset, the profile chooses\n";
  std::size_t width = 0;
  for (const auto& p : spec) width = std::max(width, p.key.size());
  for (const auto& p : spec) {
    std::string kind = p.list ? (p.integer ? "whole numbers" : "numbers")
                              : (p.integer ? "a whole number" : "a number");
    kind += " in [" + short_number(p.lo) + ", " + short_number(p.hi) + "]";
    os << "  " << p.key << std::string(width - p.key.size() + 2, ' ') << kind << ": "
       << p.description << "\n";
  }
  return os.str();
}

// --set KEY=V1,V2,... into params; Error naming the flag and the key.
std::map<std::string, std::vector<double>> parse_sets(const std::string& name,
                                                      const std::vector<std::string>& sets) {
  std::map<std::string, std::vector<double>> params;
  for (const std::string& item : sets) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw make_error("--set: '", item, "' is not KEY=V1,V2,...");
    const std::string key = item.substr(0, eq);
    const std::string what = "--set " + name + "." + key;
    if (params.count(key)) throw make_error(what, ": given twice");
    const std::string list = item.substr(eq + 1);
    // split() drops a trailing empty item: "1,2," would silently be "1,2".
    if (list.back() == ',') throw make_error(what, ": '", list, "' ends in ','");
    std::vector<double> values;
    for (const std::string& v : split(list, ',')) values.push_back(parse_number(v, what));
    if (values.size() > lab::kMaxSettingValues)
      throw make_error(what, ": ", values.size(), " values, more than ", lab::kMaxSettingValues,
                       " (each is a run of the sweep)");
    params[key] = values;
  }
  return params;
}

std::function<void(int, int)> progress_line(const ExperimentArgs& a) {
  if (a.quiet) return {};
  return [&a, tty = ::isatty(2) == 1](int done, int total) {
    // A live line on a terminal, one line per run in a log.
    std::cerr << (tty ? "\r" : "") << a.name << ": " << done << "/" << total << " runs"
              << (tty && done < total ? "" : "\n") << std::flush;
  };
}

int run_experiment(const ExperimentArgs& a) {
  const lab::ExperimentSpec& spec = lab::find_experiment(a.name);
  if (a.list_params) {
    std::cout << describe_params(a.name, spec.params);
    return 0;
  }
  lab::ExperimentSettings s;
  s.profile = lab::parse_experiment_profile(a.profile, "--profile");
  s.threads = a.threads;
  s.progress = progress_line(a);
  s.params = parse_sets(a.name, a.sets);
  try {
    lab::validate_params(a.name, s.params, spec.params);
  } catch (const Error& e) {
    throw make_error("--set ", e.what());
  }
  // Under mpirun the other ranks run the cells rank 0 sends them.
  const dist::World& world = dist::world();
  std::vector<report::Planned> plan{{&spec, s}};
  if (!world.root()) {
    report::serve_plan(plan);
    return 0;
  }
  std::optional<dist::Scheduler> remote;
  std::optional<report::RankCells> ranks;
  if (world.size > 1) {
    remote.emplace();  // stops the workers on every way out
    ranks.emplace(*remote);
  }
  // Everything the outputs need is checked before the experiment runs: a
  // full-profile run is minutes of work that an unusable --out would lose.
  const std::string png_dir = a.no_plot ? "" : a.out;
  lab::check_experiment_files(spec, a.out, png_dir);
  if (!a.no_plot && !lab::gnuplot_available())
    throw Error(
        "gnuplot is not installed: pass --no-plot for the CSV only, or run scripts/setup "
        "(Debian package gnuplot-nox)");
  lab::ExperimentResult e;
  if (remote) {
    const std::vector<report::Outcome> outcomes = report::run_plan(plan, 1, true, nullptr, &*ranks);
    remote->stop();
    if (!outcomes[0].error.empty()) throw Error(outcomes[0].error);
    e = outcomes[0].result;
  } else {
    e = lab::run_experiment(spec, s);
  }
  const auto files = lab::write_experiment_files(spec, e, a.out, png_dir);
  if (!a.quiet) std::cout << lab::describe_experiment(spec, e, files);
  return 0;
}

}  // namespace

Runner add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  auto* cmd = app.add_subcommand(
      "experiment",
      "Run one experiment of the MPC, Dyna-Q, search or MuZero task (through the same code as "
      "their own subcommands and the report), print its findings and write DIR/<name>.csv and "
      "DIR/<name>.png");
  const std::vector<std::string> names = lab::experiment_names();
  cmd->add_option("name", args->name, "Experiment")->required()->check(CLI::IsMember(names));
  cmd->add_option("--out", args->out, "Output directory (default results/experiments)");
  cmd->add_option("--profile", args->profile,
                  "How much to run: tiny (seconds), quick (the quick report's settings) or full "
                  "(the task issues' settings; default)")
      ->check(CLI::IsMember({"tiny", "quick", "full"}));
  cmd->add_flag("--quick", args->quick, "The same as --profile quick");
  add_number(cmd, "--threads", args->threads,
             "Threads an experiment may use (across seeds, batches or solves; default 2; the "
             "range of a report config's [experiment.<name>] threads)",
             1, lab::kMaxThreads);
  cmd->add_flag("--no-plot", args->no_plot, "Write the CSV only");
  cmd->add_flag("--quiet", args->quiet, "No progress or summary");
  cmd->add_option("--set", args->sets,
                  "KEY=V1,V2,...: override one of the experiment's settings (repeatable; "
                  "--list-params shows the keys)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_flag("--list-params", args->list_params,
                "List the experiment's settings (keys for --set, with range and meaning) and "
                "exit");
  return [args] {
    if (args->quick) args->profile = "quick";
    return run_experiment(*args);
  };
}

}  // namespace lookahead::cli
