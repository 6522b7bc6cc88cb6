// Figures of the MPC task's experiments (gnuplot panels over their CSV tables).
#include <algorithm>

#include <lookahead/mpc/experiments.hpp>

#include "figures.hpp"

namespace lookahead::cli {

namespace {

std::string lp(const std::string& x, const std::string& y, const std::string& title) {
  return "DATA using \"" + x + "\":\"" + y + "\" with linespoints lw 2 pt 7 title '" + title + "'";
}

}  // namespace

std::optional<Figure> mpc_figure(const std::string& name, const std::string& suffix) {
  (void)suffix;
  const auto names = mpc_experiment_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
  if (name == "mpc-lqr-iter")
    return Figure{
        "MPC: iterations per tick (T = 10, Pendulum-v1 from hanging down)",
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
  if (name == "mpc-horizon") {
    // Column 2 is switch_restarts: 0 = plain warm start.
    const auto by_restarts = [](const std::string& col) {
      return std::vector<std::string>{
          "DATA using \"horizon\":($2 == 0 ? column(\"" + col +
              "\") : 1/0) with linespoints lw 2 pt 7 title 'warm start only'",
          "DATA using \"horizon\":($2 > 0 ? column(\"" + col +
              "\") : 1/0) with linespoints lw 2 pt 7 title 'with bang-bang restarts'"};
    };
    return Figure{"MPC: horizon (10 LQR iterations per tick)",
                  {{"horizon T [steps]", "total reward", by_restarts("total_reward")},
                   {"horizon T [steps]", "solve time per step [us]", by_restarts("step_us_median"),
                    false, true}}};
  }
  if (name == "mpc-batch")
    return Figure{
        "MPC: batches of closed-loop episodes (T = 10, 5 iterations)",
        {{"batch size",
          "problems per second",
          {"DATA using \"batch\":($2 == 1 ? $3 : 1/0) with linespoints lw 2 pt 7 title '1 thread'",
           "DATA using \"batch\":($2 > 1 ? $3 : 1/0) with linespoints lw 2 pt 7 title 'more "
           "threads'"},
          true}}};
  if (name == "mpc-init")
    return Figure{"MPC: start states (T = 10)",
                  {{"start (theta0, thetadot0)",
                    "total reward",
                    {"DATA using 0:\"total_reward\":xtic(sprintf('(%.2f, %.1f)', $1, $2)) with "
                     "points pt 7 ps 1.5 title 'total reward'"}},
                   {"start (theta0, thetadot0)",
                    "swing-up step",
                    {"DATA using 0:\"swing_up_step\":xtic(sprintf('(%.2f, %.1f)', $1, $2)) with "
                     "points pt 7 ps 1.5 title 'first step upright for good'"}}}};
  if (name == "mpc-episode")
    return Figure{"MPC: one episode (T = 10, 5 iterations, from hanging down)",
                  {{"step", "angle [rad]", {lp("step", "angle", "angle from upright")}},
                   {"step", "torque [N m]", {lp("step", "action", "action")}},
                   {"step", "reward", {lp("step", "reward", "reward")}}}};
  if (name == "mpc-terminal-value")
    return Figure{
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
    return Figure{
        "MPC on learned models (T = 10)",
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
  return Figure{
      "MPC without the model's derivatives (T = 20)",
      {{"solver",
        "total reward",
        {"DATA using 0:\"total_reward\":xtic(1) with points pt 7 ps 1.5 title 'total reward'"}},
       {"solver",
        "solve time per step [us]",
        {"DATA using 0:\"step_us_median\":xtic(1) with points pt 7 ps 1.5 title 'median'"},
        false,
        true}}};
}

}  // namespace lookahead::cli
