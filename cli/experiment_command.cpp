// `lookahead experiment <name>`: runs one of the MPC task's experiments and
// writes DIR/<name>.csv and DIR/<name>.png.
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <unistd.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/mpc/experiments.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "plot.hpp"

namespace lookahead::cli {

namespace {

struct ExperimentArgs {
  std::string name;
  std::string out = "results/experiments";
  bool quick = false;
  int threads = 2;
  bool no_plot = false;
  bool quiet = false;
};

std::string lp(const std::string& x, const std::string& y, const std::string& title) {
  return "DATA using \"" + x + "\":\"" + y + "\" with linespoints lw 2 pt 7 title '" + title + "'";
}

Figure figure_for(const std::string& name) {
  if (name == "mpc-lqr-iter")
    return {"MPC: iterations per tick (T = 10, Pendulum-v1 from hanging down)",
            {{"LQR iterations per tick",
              "total reward",
              {lp("lqr_iter", "total_reward", "reward")},
              true},
             {"LQR iterations per tick",
              "solve time per step [us]",
              {lp("lqr_iter", "step_us_median", "median"), lp("lqr_iter", "step_us_p90", "p90")},
              true},
             {"LQR iterations per tick",
              "iterations used",
              {lp("lqr_iter", "iterations_mean", "mean"), lp("lqr_iter", "iterations_max", "max")},
              true}}};
  if (name == "mpc-horizon")
    return {"MPC: horizon (10 LQR iterations per tick)",
            {{"horizon T [steps]", "total reward", {lp("horizon", "total_reward", "reward")}},
             {"horizon T [steps]",
              "solve time per step [us]",
              {lp("horizon", "step_us_median", "median"), lp("horizon", "step_us_p90", "p90")}}}};
  if (name == "mpc-batch")
    return {
        "MPC: batches of closed-loop episodes (T = 10, 5 iterations)",
        {{"batch size",
          "problems per second",
          {"DATA using \"batch\":($2 == 1 ? $3 : 1/0) with linespoints lw 2 pt 7 title '1 thread'",
           "DATA using \"batch\":($2 > 1 ? $3 : 1/0) with linespoints lw 2 pt 7 title 'more "
           "threads'"},
          true}}};
  if (name == "mpc-init")
    return {"MPC: start states (T = 10)",
            {{"start (theta0, thetadot0)",
              "total reward",
              {"DATA using 0:\"total_reward\":xtic(sprintf('(%.2f, %.1f)', $1, $2)) with "
               "points pt 7 ps 1.5 title 'total reward'"}},
             {"start (theta0, thetadot0)",
              "swing-up step",
              {"DATA using 0:\"swing_up_step\":xtic(sprintf('(%.2f, %.1f)', $1, $2)) with "
               "points pt 7 ps 1.5 title 'first step upright for good'"}}}};
  if (name == "mpc-episode")
    return {"MPC: one episode (T = 10, 5 iterations, from hanging down)",
            {{"step", "angle [rad]", {lp("step", "angle", "angle from upright")}},
             {"step", "torque [N m]", {lp("step", "action", "action")}},
             {"step", "reward", {lp("step", "reward", "reward")}}}};
  if (name == "mpc-learned")
    return {"MPC on learned models (T = 10)",
            {{"run",
              "total reward",
              {"DATA using 0:\"total_reward\":xtic(sprintf('%s %g/%g/%g', strcol(1), $2, $3, $4)) "
               "with points pt 7 ps 1.5 title 'total reward'"}},
             {"run",
              "20-step prediction RMSE",
              {"DATA using 0:\"multi_step_rmse_20\":xtic(sprintf('%s %g/%g/%g', strcol(1), $2, $3, "
               "$4)) with points pt 7 ps 1.5 title 'episodes/steps/noise'"},
              false,
              true}}};
  return {"MPC without the model's derivatives (T = 20)",
          {{"solver",
            "total reward",
            {"DATA using 0:\"total_reward\":xtic(1) with points pt 7 ps 1.5 title 'total reward'"}},
           {"solver",
            "solve time per step [us]",
            {"DATA using 0:\"step_us_median\":xtic(1) with points pt 7 ps 1.5 title 'median'"},
            false,
            true}}};
}

int run_experiment(const ExperimentArgs& a) {
  MpcExperimentSettings s;
  s.quick = a.quick;
  s.threads = a.threads;
  if (!a.quiet)
    s.progress = [&a, tty = ::isatty(2) == 1](int done, int total) {
      // A live line on a terminal, one line per run in a log.
      std::cerr << (tty ? "\r" : "") << a.name << ": " << done << "/" << total << " runs"
                << (tty && done < total ? "" : "\n") << std::flush;
    };
  const MpcExperiment e = run_mpc_experiment(a.name, s);
  const std::string csv = a.out + "/" + e.name + ".csv";
  write_output(csv, to_csv(e.table));
  std::string png;
  if (!a.no_plot) {
    png = a.out + "/" + e.name + ".png";
    plot_png(figure_for(e.name), csv, png);
  }
  if (!a.quiet) {
    std::ostringstream os;
    os << e.name << ": " << e.question << "\n";
    os << to_csv(e.table).substr(0, e.table.rows.size() > 30 ? 2000 : std::string::npos);
    os << "  data   " << csv << "\n";
    if (!png.empty()) os << "  figure " << png << "\n";
    std::cout << os.str();
  }
  return 0;
}

}  // namespace

Runner add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  auto* cmd = app.add_subcommand(
      "experiment",
      "Run one of the MPC task's experiments (every run goes through `lookahead mpc`'s code "
      "path) and write DIR/<name>.csv and DIR/<name>.png");
  cmd->add_option("name", args->name, "Experiment")
      ->required()
      ->check(CLI::IsMember(mpc_experiment_names()));
  cmd->add_option("--out", args->out, "Output directory (default results/experiments)");
  cmd->add_flag("--quick", args->quick, "Fewer points (seconds instead of minutes)");
  cmd->add_option("--threads", args->threads, "Threads for the batch experiment (default 2)");
  cmd->add_flag("--no-plot", args->no_plot, "Write the CSV only");
  cmd->add_flag("--quiet", args->quiet, "No progress or summary");
  return [args] { return run_experiment(*args); };
}

}  // namespace lookahead::cli
