// `lookahead experiment <name>`: runs one of the MPC task's or the Dyna-Q
// task's experiments and writes DIR/<name>.csv and DIR/<name>.png.
#include <algorithm>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <unistd.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/mpc/experiments.hpp>
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
#include <lookahead/rl/tabular/dyna_runner.hpp>
#endif

#include "cli_util.hpp"
#include "commands.hpp"
#include "experiment_output.hpp"
#include "figures.hpp"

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

#ifdef LOOKAHEAD_HAVE_RL_TABULAR
bool is_dyna_experiment(const std::string& name) {
  const auto names = rl::dyna_experiment_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

int run_dyna_experiment_command(const ExperimentArgs& a) {
  rl::DynaExperimentSettings s;
  s.quick = a.quick;
  s.threads = a.threads;
  s.progress = progress_line(a);
  const rl::DynaExperiment e = rl::run_dyna_experiment(a.name, s);
  std::ostringstream os;
  os << e.name << ": " << e.question << "\n";
  for (const auto& t : e.tables) {
    const std::string stem = e.name + (t.suffix.empty() ? "" : "-" + t.suffix);
    const std::string csv = a.out + "/" + stem + ".csv";
    write_output(csv, to_csv(t.table));
    std::string png;
    if (!a.no_plot) {
      png = a.out + "/" + stem + ".png";
      plot_png(*dyna_figure(e.name, t.suffix), csv, png);
    }
    if (t.table.rows.size() <= 30) os << to_csv(t.table);
    os << "  data   " << csv << "\n";
    if (!png.empty()) os << "  figure " << png << "\n";
  }
  if (!a.quiet) std::cout << os.str();
  return 0;
}
#endif


int run_experiment(const ExperimentArgs& a) {
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
  if (is_dyna_experiment(a.name)) return run_dyna_experiment_command(a);
#endif
  ExperimentSettings s;
  s.profile = parse_experiment_profile(a.profile, "--profile");
  s.threads = a.threads;
  s.progress = progress_line(a);
  const ExperimentResult e = run_mpc_experiment(a.name, s);
  const auto files = write_experiment_files(e, a.out, a.no_plot ? "" : a.out);
  if (!a.quiet) std::cout << describe_experiment(e, files);
  return 0;
}

}  // namespace

Runner add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  auto* cmd = app.add_subcommand(
      "experiment",
      "Run one of the MPC task's experiments (every run goes through `lookahead mpc`'s code "
      "path) or the Dyna-Q task's (through `lookahead dyna`'s) and write DIR/<name>.csv and "
      "DIR/<name>.png");
  std::vector<std::string> names = mpc_experiment_names();
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
  for (const auto& n : rl::dyna_experiment_names()) names.push_back(n);
#endif
  cmd->add_option("name", args->name, "Experiment")->required()->check(CLI::IsMember(names));
  cmd->add_option("--out", args->out, "Output directory (default results/experiments)");
  cmd->add_option("--profile", args->profile,
                  "How much to run: tiny (seconds), quick (the quick report's settings) or full "
                  "(the task issues' settings; default)")
      ->check(CLI::IsMember({"tiny", "quick", "full"}));
  cmd->add_flag("--quick", args->quick, "The same as --profile quick");
  cmd->add_option("--threads", args->threads,
                  "Threads for the batch experiment and across the seeds of dyna experiments "
                  "(default 2)");
  cmd->add_flag("--no-plot", args->no_plot, "Write the CSV only");
  cmd->add_flag("--quiet", args->quiet, "No progress or summary");
  return [args] {
    if (args->quick) args->profile = "quick";
    args->quick = args->profile != "full";
    return run_experiment(*args);
  };
}

}  // namespace lookahead::cli
