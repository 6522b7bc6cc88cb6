// `lookahead experiment <name>`: runs one experiment of any family (MPC,
// Dyna-Q, search, MuZero) through the same code as `lookahead report`,
// prints its tables and findings, and writes DIR/<name>[-<table>].csv and,
// with gnuplot, the matching PNG figures.
#include <algorithm>
#include <functional>
#include <iostream>
#include <memory>

#include <unistd.h>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/experiment.hpp>

#include "commands.hpp"
#include "experiment_output.hpp"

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
};

std::function<void(int, int)> progress_line(const ExperimentArgs& a) {
  if (a.quiet) return {};
  return [&a, tty = ::isatty(2) == 1](int done, int total) {
    // A live line on a terminal, one line per run in a log.
    std::cerr << (tty ? "\r" : "") << a.name << ": " << done << "/" << total << " runs"
              << (tty && done < total ? "" : "\n") << std::flush;
  };
}

int run_experiment(const ExperimentArgs& a) {
  for (const ExperimentFamily& f : experiment_families()) {
    if (std::find(f.experiments.begin(), f.experiments.end(), a.name) == f.experiments.end())
      continue;
    ExperimentSettings s;
    s.profile = parse_experiment_profile(a.profile, "--profile");
    s.threads = a.threads;
    s.progress = progress_line(a);
    if (a.threads < 1) throw make_error("--threads: ", a.threads, " must be at least 1");
    const ExperimentResult e = f.run(a.name, s);
    const auto files = write_experiment_files(e, a.out, a.no_plot ? "" : a.out);
    if (!a.quiet) std::cout << describe_experiment(e, files);
    return 0;
  }
  throw make_error("unknown experiment '", a.name, "'");  // CLI11 checked the name already
}

}  // namespace

Runner add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  auto* cmd = app.add_subcommand(
      "experiment",
      "Run one experiment of the MPC, Dyna-Q, search or MuZero task (through the same code as "
      "their own subcommands and the report), print its findings and write DIR/<name>.csv and "
      "DIR/<name>.png");
  std::vector<std::string> names;
  for (const ExperimentFamily& f : experiment_families())
    names.insert(names.end(), f.experiments.begin(), f.experiments.end());
  cmd->add_option("name", args->name, "Experiment")->required()->check(CLI::IsMember(names));
  cmd->add_option("--out", args->out, "Output directory (default results/experiments)");
  cmd->add_option("--profile", args->profile,
                  "How much to run: tiny (seconds), quick (the quick report's settings) or full "
                  "(the task issues' settings; default)")
      ->check(CLI::IsMember({"tiny", "quick", "full"}));
  cmd->add_flag("--quick", args->quick, "The same as --profile quick");
  cmd->add_option("--threads", args->threads,
                  "Threads an experiment may use (across seeds, batches or solves; default 2)");
  cmd->add_flag("--no-plot", args->no_plot, "Write the CSV only");
  cmd->add_flag("--quiet", args->quiet, "No progress or summary");
  return [args] {
    if (args->quick) args->profile = "quick";
    return run_experiment(*args);
  };
}

}  // namespace lookahead::cli
