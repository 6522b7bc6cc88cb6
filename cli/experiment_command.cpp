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
  if (name == "mpc-terminal-value")
    return {
        "MPC with a fitted terminal cost-to-go (10 iterations per tick)",
        {{"horizon T [steps]",
          "closed-loop cost from (pi, 0), 200 steps",
          {"DATA using \"horizon\":($2 == 0 ? $3 : 1/0) with linespoints lw 2 pt 7 title 'no V'",
           "DATA using \"horizon\":($2 == 1 ? $3 : 1/0) with linespoints lw 2 pt 7 title 'with V'",
           "DATA using \"horizon\":4 with lines dt 2 title 'optimum'"}},
         {"horizon T [steps]",
          "closed-loop cost from (pi, 1), 500 steps",
          {"DATA using \"horizon\":($2 == 0 ? $5 : 1/0) with linespoints lw 2 pt 7 title 'no V'",
           "DATA using \"horizon\":($2 == 1 ? $5 : 1/0) with linespoints lw 2 pt 7 title 'with V'",
           "DATA using \"horizon\":6 with lines dt 2 title 'optimum'"}}}};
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

// Points per labelled row (the first CSV column), one panel per column.
Panel labelled_panel(const std::string& column, const std::string& ylabel, bool logy = false) {
  return {
      "",
      ylabel,
      {"DATA using 0:\"" + column + "\":xtic(1) with points pt 7 ps 1.5 title '" + column + "'"},
      false,
      logy};
}

// Figures of the Dyna-Q experiments, one per table.
Figure dyna_figure(const std::string& name, const std::string& suffix) {
  if (name == "dyna-maze" && suffix.empty()) {
    std::vector<std::string> steps, optimal;
    for (const char* n : {"0", "5", "50"}) {
      steps.push_back(std::string("DATA using \"episode\":\"steps_n") + n +
                      "\" with linespoints lw 2 pt 7 ps 0.6 title 'n = " + n + "'");
      optimal.push_back(std::string("DATA using \"episode\":\"optimal_fraction_n") + n +
                        "\" with lines lw 2 title 'n = " + n + "'");
    }
    return {"Dyna maze (Sutton & Barto Figure 8.2): Dyna-Q, mean over runs",
            {{"episode", "steps per episode", steps, false, true},
             {"episode", "runs with a 14-step greedy policy", optimal}}};
  }
  if (name == "dyna-maze")
    return {"Dyna maze: first near-optimal episode against n (ours and the book's)",
            {{"planning steps n",
              "episode",
              {"DATA using \"n\":\"near_optimal_episode\" with linespoints lw 2 pt 7 title "
               "'mean steps within 25% of 14 (ours)'",
               "DATA using \"n\":\"book_near_optimal_episode\" with linespoints lw 2 pt 7 "
               "title 'near-optimal (book)'",
               "DATA using \"n\":\"first_optimal_median\" with linespoints lw 2 pt 7 title "
               "'first 14-step greedy policy (median)'"}}}};
  if (name == "dyna-ps-maze")
    return {"Example 8.4: value updates until the greedy policy is shortest (median, quartiles)",
            {{"states",
              "value updates",
              {"DATA using \"states\":\"dyna_updates_median\":\"dyna_updates_q1\":"
               "\"dyna_updates_q3\" with yerrorlines lw 2 pt 7 title 'Dyna-Q (n = 5)'",
               "DATA using \"states\":\"ps_updates_median\":\"ps_updates_q1\":"
               "\"ps_updates_q3\" with yerrorlines lw 2 pt 7 title 'prioritized sweeping (n = "
               "5)'"},
              true,
              true},
             {"states",
              "Dyna-Q / prioritized sweeping",
              {"DATA using \"states\":\"ratio\" with linespoints lw 2 pt 7 title 'ratio of "
               "medians'"},
              true}}};
  if (name == "dyna-slippery" && suffix.empty()) {
    std::vector<std::string> curves;
    for (const char* a : {"dyna", "dyna-stoch", "dyna-stoch-expected", "ps-stoch"})
      curves.push_back(std::string("DATA using \"episode\":\"greedy_success_") + a +
                       "\" with lines lw 2 title '" + a + "'");
    return {"Slippery 8x8: exact greedy success within 200 steps (median over seeds)",
            {{"episode", "greedy success probability", curves}}};
  }
  if (name == "dyna-slippery")
    return {"Slippery 8x8: final greedy success and cost per agent",
            {labelled_panel("final_success_median", "final greedy success"),
             labelled_panel("total_updates", "value updates (all seeds)", true)}};
  if (name == "dyna-improvements")
    return {"Improvements against plain Dyna-Q on the non-slippery 8x8 (medians)",
            {labelled_panel("n1_median", "N1 (episodes to the first goal)", true),
             labelled_panel("first_optimal_median", "first optimal episode", true),
             labelled_panel("updates_to_optimal_median", "updates to optimal", true)}};
  if (suffix == "n")
    return {
        "Dyna-Q on the non-slippery 8x8: episodes against planning steps n (median, "
        "quartiles as bars)",
        {{"planning steps n",
          "episodes",
          {"DATA using \"n\":\"n1_median\":\"n1_q1\":\"n1_q3\" with yerrorlines lw 2 pt 7 "
           "title 'N1 (first goal)'",
           "DATA using \"n\":\"n2_median\":\"n2_q1\":\"n2_q3\" with yerrorlines lw 2 pt 7 "
           "title 'N2 (first to second goal)'",
           "DATA using \"n\":\"first_optimal_median\":\"first_optimal_q1\":"
           "\"first_optimal_q3\" with yerrorlines lw 2 pt 7 title 'first optimal episode'"}},
         {"planning steps n",
          "value updates",
          {"DATA using \"n\":\"updates_to_optimal_median\" with linespoints lw 2 pt 7 title "
           "'updates to the optimal policy (median)'"},
          false,
          true}}};
  std::vector<std::string> rate, greedy;
  for (const char* n : {"0", "5", "10", "50"}) {
    rate.push_back(std::string("DATA using \"episode\":\"success_rate_n") + n +
                   "\" with lines lw 2 title 'n = " + n + "'");
    greedy.push_back(std::string("DATA using \"episode\":\"greedy_success_n") + n +
                     "\" with lines lw 2 title 'n = " + n + "'");
  }
  return {"Dyna-Q learning curves on the non-slippery 8x8 (epsilon 0.1, Q0 = 0)",
          {{"episode", "goal reached (20-episode avg)", rate},
           {"episode", "greedy success (median)", greedy}}};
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
      plot_png(dyna_figure(e.name, t.suffix), csv, png);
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
  MpcExperimentSettings s;
  s.quick = a.quick;
  s.threads = a.threads;
  s.progress = progress_line(a);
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
      "path) or the Dyna-Q task's (through `lookahead dyna`'s) and write DIR/<name>.csv and "
      "DIR/<name>.png");
  std::vector<std::string> names = mpc_experiment_names();
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
  for (const auto& n : rl::dyna_experiment_names()) names.push_back(n);
#endif
  cmd->add_option("name", args->name, "Experiment")->required()->check(CLI::IsMember(names));
  cmd->add_option("--out", args->out, "Output directory (default results/experiments)");
  cmd->add_flag("--quick", args->quick, "Fewer points (seconds instead of minutes)");
  cmd->add_option("--threads", args->threads,
                  "Threads for the batch experiment and across the seeds of dyna experiments "
                  "(default 2)");
  cmd->add_flag("--no-plot", args->no_plot, "Write the CSV only");
  cmd->add_flag("--quiet", args->quiet, "No progress or summary");
  return [args] { return run_experiment(*args); };
}

}  // namespace lookahead::cli
