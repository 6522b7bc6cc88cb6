// mpc-terminal-value: closed-loop cost against horizon without a terminal
// cost-to-go, with one fitted to grid DP targets on cubic B-splines, and with
// a finer grid DP's own nodes (the grid value), from (pi, 0) over 200 steps
// and (pi, 1) over 500, next to the reference optima, with the gap to them
// per horizon and both values checked on the held-out states of the optimal
// swing-ups.
#include <algorithm>
#include <memory>
#include <string>
#include <tuple>

#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/terminal_value.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace mpc_common;

// Columns of the table, by name.
enum Column {
  kHorizon,
  kWithValue,
  kCost0,
  kOptimum0,
  kGap0,
  kCost1,
  kOptimum1,
  kGap1,
  kStepUs,
  kFitRmse
};

// with_value: which terminal value a row ran with.
constexpr double kNoValue = 0, kSplineValue = 1, kGridValue = 2;

std::vector<Finding> findings(const CsvTable& t, const std::vector<int>& ts, double best0,
                              double best1, const ValueFitReport& fit_report) {
  std::vector<Finding> out;
  // The T = 10 pair (the horizon of the base closed loop), or the first horizon.
  const double T10 = std::find(ts.begin(), ts.end(), 10) != ts.end() ? 10.0 : double(ts.front());
  double without = 0, with = 0, without1 = 0, with1 = 0;
  for (const auto& row : t.rows)
    if (row[kHorizon] == T10 && row[kWithValue] != kGridValue)
      (row[kWithValue] == kSplineValue ? with : without) = row[kCost0],
                                                (row[kWithValue] == kSplineValue ? with1
                                                                                 : without1) =
                                                    row[kCost1];
  FindingBuilder f;
  f << "At T = " << f.num("horizon", T10) << " the closed-loop cost from (pi, 0) was "
    << f.num("cost_without", without) << " without and " << f.num("cost_with", with)
    << " with the fitted cost-to-go (optimum " << f.num("optimum_0", best0) << "); from (pi, 1) "
    << f.num("cost_without_1", without1) << " and " << f.num("cost_with_1", with1) << " (optimum "
    << f.num("optimum_1", best1) << "). The fit's "
    << (fit_report.folds > 0 ? "cross-validated" : "training") << " RMSE was "
    << f.num("fit_rmse", fit_report.folds > 0 ? fit_report.cv_rmse : fit_report.train_rmse)
    << " over " << f.num("samples", fit_report.samples) << " cost-to-go samples.";
  out.push_back(f.done());
  // The gap to the optimum at every horizon, with the value.
  FindingBuilder h;
  h << "With the fitted value the gap to the optimum from (pi, 0) / (pi, 1) was";
  bool first = true;
  for (const auto& row : t.rows) {
    if (row[kWithValue] != kSplineValue) continue;
    const std::string T = std::to_string(static_cast<int>(row[kHorizon]));
    h << (first ? " " : "; ") << "T = " << h.num("gap_horizon_" + T, row[kHorizon]) << ": "
      << h.num("gap_0_T" + T, row[kGap0]) << "% / " << h.num("gap_1_T" + T, row[kGap1]) << "%";
    first = false;
  }
  h << ".";
  out.push_back(h.done());
  // The shortest horizon at which V brings both starts within 5% of the
  // optimum, and what V costs in solve time at T = 10.
  FindingBuilder g;
  double t_ok = -1, c0 = 0, c1 = 0, us_with = 0, us_without = 0;
  for (const auto& row : t.rows) {
    if (row[kHorizon] == T10 && row[kWithValue] != kGridValue)
      (row[kWithValue] == kSplineValue ? us_with : us_without) = row[kStepUs];
    if (row[kWithValue] == kSplineValue && t_ok < 0 && row[kCost0] <= 1.05 * best0 &&
        row[kCost1] <= 1.05 * best1)
      t_ok = row[kHorizon], c0 = row[kCost0], c1 = row[kCost1];
  }
  if (t_ok > 0)
    g << "With the fitted value, T = " << g.num("horizon_within_5_percent", t_ok)
      << " was the shortest horizon within 5% of both optima (" << g.num("cost_0_at", c0) << " and "
      << g.num("cost_1_at", c1) << ").";
  else
    g << "No horizon tried brought both starts within 5% of the optimum with the fitted value.";
  g << " At T = " << g.num("horizon", T10) << " the value raised the median solve time per step "
    << "from " << g.num("step_us_without", us_without) << " to " << g.num("step_us_with", us_with)
    << " us.";
  out.push_back(g.done());
  // The grid value: the 1% target at T = 10, every horizon's gap, the time.
  double grid0 = 0, grid1 = 0, us_grid = 0;
  for (const auto& row : t.rows)
    if (row[kHorizon] == T10 && row[kWithValue] == kGridValue)
      grid0 = row[kCost0], grid1 = row[kCost1], us_grid = row[kStepUs];
  FindingBuilder q;
  q << "With the grid value (the DP's own nodes) T = " << q.num("horizon", T10) << " cost "
    << q.num("grid_cost_0", grid0) << " from (pi, 0) and " << q.num("grid_cost_1", grid1)
    << " from (pi, 1): " << q.num("grid_gap_0", 100.0 * (grid0 / best0 - 1.0)) << "% and "
    << q.num("grid_gap_1", 100.0 * (grid1 / best1 - 1.0)) << "% above the optima ("
    << (grid0 <= 1.01 * best0 && grid1 <= 1.01 * best1 ? "within" : "not within")
    << " 1% of both), at " << q.num("grid_step_us", us_grid) << " us per step against "
    << q.num("step_us_without", us_without) << " without a value. Gap per horizon:";
  first = true;
  for (const auto& row : t.rows) {
    if (row[kWithValue] != kGridValue) continue;
    const std::string T = std::to_string(static_cast<int>(row[kHorizon]));
    q << (first ? " " : "; ") << "T = " << q.num("grid_gap_horizon_" + T, row[kHorizon]) << ": "
      << q.num("grid_gap_0_T" + T, row[kGap0]) << "% / " << q.num("grid_gap_1_T" + T, row[kGap1])
      << "%";
    first = false;
  }
  q << ".";
  // Whether a longer horizon with the grid value is ever worse than T = 10.
  bool longer_no_worse = true;
  for (const auto& row : t.rows)
    if (row[kWithValue] == kGridValue && row[kHorizon] > T10 &&
        (row[kCost0] > grid0 || row[kCost1] > grid1))
      longer_no_worse = false;
  q << " Every horizon longer than T = " << std::to_string(static_cast<int>(T10)) << " was "
    << (longer_no_worse ? "no worse" : "worse somewhere") << " than it from both starts.";
  out.push_back(q.done());
  return out;
}

ExperimentResult run(const ExperimentSettings& s) {
  CsvTable t;
  t.header = {"horizon",          "with_value",     "cost_from_pi_0", "optimum_pi_0",
              "gap_pi_0_percent", "cost_from_pi_1", "optimum_pi_1",   "gap_pi_1_percent",
              "step_us_median",   "fit_rmse"};
  // The value: every node of a grid DP of the cost-to-go (and LQR samples
  // at the top), fitted on periodic cubic B-splines with a low expectile.
  PendulumTerminalValueOptions vo;
  vo.dp.angles = by_profile(s, 128, 256, 512);
  vo.dp.speeds = by_profile(s, 81, 161, 321);
  vo.dp.threads = std::max(1, s.threads);
  vo.basis.theta_cells = by_profile(s, 32, 64, 96);
  vo.basis.speed_cells = by_profile(s, 24, 48, 64);
  ValueFitReport fit_report;
  const auto value =
      std::make_shared<PeriodicValueFunction>(fit_pendulum_terminal_value(vo, &fit_report));
  // The grid value: a finer DP whose nodes are the value, Catmull-Rom between
  // them (nothing fitted). A tolerance of 1e-3 (on values of hundreds) stops
  // the 2048 x 1025 DP after about 120 sweeps instead of about 700.
  PendulumTerminalValueOptions go;
  go.dp.angles = static_cast<int>(s.number("grid_angles", by_profile(s, 128, 512, 2048)));
  go.dp.speeds = static_cast<int>(s.number("grid_speeds", by_profile(s, 81, 321, 1025)));
  go.dp.tolerance = 1e-3;
  go.dp.threads = std::max(1, s.threads);
  go.basis.kind = ValueBasisKind::Grid;
  ValueFitReport grid_report;
  const auto grid =
      std::make_shared<PeriodicValueFunction>(fit_pendulum_terminal_value(go, &grid_report));
  const Vec hanging{{kPi, 0.0}}, pushed{{kPi, 1.0}};
  // Held out: no state of the optimal swing-ups is a DP node.
  const SwingupValueCheck check0 = check_value_along_swingup(*value, hanging, 200);
  const SwingupValueCheck check1 = check_value_along_swingup(*value, pushed, 500);
  const SwingupValueCheck grid_check0 = check_value_along_swingup(*grid, hanging, 200);
  const SwingupValueCheck grid_check1 = check_value_along_swingup(*grid, pushed, 500);
  const double best0 = check0.optimal_cost, best1 = check1.optimal_cost;
  const std::vector<int> ts = s.int_list(
      "horizon", by_profile<std::vector<int>>(s, {10}, {5, 10, 20}, {5, 10, 15, 20, 30}));
  // Three iterations per tick: with V the solver rarely meets eps (V's
  // kinks make it oscillate), so a larger cap buys time, not cost.
  const int iterations = static_cast<int>(s.number("lqr_iter", 3));
  // The first tick's own cap (0: lqr_iter): from hanging at rest a few
  // iterations leave the first plan undecided between the two swings.
  const int cold = static_cast<int>(s.number("cold_start_iter", 0));
  // Bang-bang restarts per tick (0: off): with 2 iterations and 8 restarts
  // the long horizons stop riding the torque limit during the swing-up.
  const int restarts = static_cast<int>(s.number("switch_restarts", 0));
  const int total = static_cast<int>(ts.size()) * 3;
  int done = 0;
  for (int T : ts)
    for (const double with : {kNoValue, kSplineValue, kGridValue}) {
      PendulumMpcConfig c = base_config();
      c.horizon = T;
      c.solver.iterations = iterations;
      c.cold_start_iterations = cold;
      c.switch_restarts = restarts;
      if (with == kSplineValue) c.terminal_value = value;
      if (with == kGridValue) c.terminal_value = grid;
      const EpisodeMetrics m0 = run_pendulum_mpc(c).metrics;
      c.init = pushed;
      c.steps = 500;
      const EpisodeMetrics m1 = run_pendulum_mpc(c).metrics;
      t.rows.push_back({double(T), with, -m0.total_reward, best0,
                        100.0 * (-m0.total_reward / best0 - 1.0), -m1.total_reward, best1,
                        100.0 * (-m1.total_reward / best1 - 1.0), m0.step_us_median,
                        with == kGridValue ? grid_report.train_rmse : fit_report.train_rmse});
      s.report_progress(++done, total);
    }
  ExperimentResult e = single_table(
      "Closed-loop cost per horizon (" + std::to_string(iterations) +
          " iLQR iterations per tick), without a value (with_value = 0), with the B-spline fit "
          "(1) and with the grid value (2), next to the reference optima",
      t);
  e.findings = findings(e.tables[0].table, ts, best0, best1, fit_report);
  CsvTable held;
  held.header = {"with_value", "theta_dot0", "steps",         "states",
                 "rmse",       "bias",       "max_abs_error", "optimal_cost"};
  for (const auto& [v, w0, steps, c] :
       {std::tuple{kSplineValue, 0.0, 200, check0}, std::tuple{kSplineValue, 1.0, 500, check1},
        std::tuple{kGridValue, 0.0, 200, grid_check0},
        std::tuple{kGridValue, 1.0, 500, grid_check1}})
    held.rows.push_back(
        {v, w0, double(steps), double(c.states), c.rmse, c.bias, c.max_abs_error, c.optimal_cost});
  e.tables.push_back(
      {"heldout",
       "The B-spline fit (1) and the grid value (2) against the remaining cost along "
       "the optimal swing-ups from (pi, 0) and (pi, 1) (first half of each; no "
       "state is a DP node)",
       held});
  FindingBuilder g;
  g << "Along the optimal swing-ups, held out from the fit, V was off by "
    << g.num("heldout_rmse_0", check0.rmse) << " RMS (bias " << g.num("heldout_bias_0", check0.bias)
    << ") from (pi, 0) and " << g.num("heldout_rmse_1", check1.rmse) << " (bias "
    << g.num("heldout_bias_1", check1.bias) << ") from (pi, 1); the grid value by "
    << g.num("grid_heldout_rmse_0", grid_check0.rmse) << " (bias "
    << g.num("grid_heldout_bias_0", grid_check0.bias) << ") and "
    << g.num("grid_heldout_rmse_1", grid_check1.rmse) << " (bias "
    << g.num("grid_heldout_bias_1", grid_check1.bias) << ").";
  e.findings.push_back(g.done());
  return e;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "mpc-terminal-value";
  s.family = "mpc";
  s.title = "Does a fitted terminal cost-to-go let a short horizon swing up near the optimum?";
  s.questions = {"3.x"};
  s.params = {{"horizon", "planning horizons T [steps]", 1, 500, true, true},
              lqr_iter_param(),
              {"cold_start_iter", "iLQR iterations of the first tick (0: lqr_iter)", 0, 100000,
               true, false},
              {"switch_restarts", "bang-bang restarts per tick (0: off)", 0, 1000, true, false},
              {"grid_angles", "angle nodes of the grid value's DP", 8, 4096, true, false},
              {"grid_speeds", "speed nodes of the grid value's DP", 3, 4096, true, false}};
  const auto panel = [](const std::string& cost, const std::string& optimum,
                        const std::string& ylabel) {
    Series opt = line("horizon", optimum, "optimum");
    opt.style = Series::Style::DashedLines;
    return Panel{"horizon T [steps]",
                 ylabel,
                 {only(line("horizon", cost, "no V"), "with_value", 0),
                  only(line("horizon", cost, "B-spline V"), "with_value", 1),
                  only(line("horizon", cost, "grid V"), "with_value", 2), opt}};
  };
  s.figures = {
      {"",
       "MPC with a fitted terminal cost-to-go (3 iLQR iterations per tick)",
       {panel("cost_from_pi_0", "optimum_pi_0", "closed-loop cost from (pi, 0), 200 steps"),
        panel("cost_from_pi_1", "optimum_pi_1", "closed-loop cost from (pi, 1), 500 steps")}}};
  // The fit needs many long-horizon solves, spread over the threads.
  s.default_threads = 2;
  s.expected_seconds = {4, 25, 150};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
