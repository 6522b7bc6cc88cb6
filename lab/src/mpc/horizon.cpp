// mpc-horizon: horizon T against reward, time and the gap to the reference
// optimum (reference_swingup_cost; K = 10), without and with bang-bang
// restarts.
#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace mpc_common;

// The rows of `t` whose column `col` equals `value`.
CsvTable rows_where(const CsvTable& t, const std::string& col, double value) {
  CsvTable out;
  out.header = t.header;
  const std::size_t c = t.column(col);
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    if (t.rows[i][c] == value) {
      out.rows.push_back(t.rows[i]);
      if (!t.labels.empty()) out.labels.push_back(t.labels[i]);
    }
  return out;
}

std::vector<Finding> findings(const CsvTable& all, int restarts_count, int steps) {
  const CsvTable t = rows_where(all, "switch_restarts", 0);
  const CsvTable restarts = rows_where(all, "switch_restarts", restarts_count);
  std::vector<Finding> out;
  const std::size_t b = argmax(t, "total_reward");
  const std::size_t T = t.column("horizon"), R = t.column("total_reward"),
                    G = t.column("gap_to_optimum"), H = t.column("held_upright");
  {
    FindingBuilder f;
    f << "The best horizon was T = " << f.num("best_horizon", t.rows[b][T]) << " with reward "
      << f.num("best_reward", t.rows[b][R]) << ", " << f.num("best_gap_percent", 100 * t.rows[b][G])
      << "% above the optimal cost; T = " << f.num("t_min", t.rows.front()[T]) << " gave "
      << f.num("reward_t_min", t.rows.front()[R]) << ".";
    // Longer is not always better: count horizons worse than a shorter one.
    int worse = 0;
    std::string worse_text;
    for (std::size_t i = 1; i < t.rows.size(); ++i) {
      double best_shorter = -1e300;
      for (std::size_t j = 0; j < i; ++j) best_shorter = std::max(best_shorter, t.rows[j][R]);
      if (t.rows[i][R] < best_shorter - 1e-6 * std::fabs(best_shorter)) {
        ++worse;
        if (worse <= 2)
          worse_text += std::string(worse == 1 ? "" : ", ") +
                        "T = " + f.num("worse_horizon_" + std::to_string(worse), t.rows[i][T]) +
                        " (" + f.num("worse_reward_" + std::to_string(worse), t.rows[i][R]) +
                        (t.rows[i][H] > 0 ? ")" : ", never held upright)");
      }
    }
    if (worse > 0)
      f << " Longer was not always better: " << worse_text
        << " did worse than a shorter horizon (without restarts).";
    // Deterministic episodes: the longest horizon beats the shortest (by
    // more than 0.1% of the reward), and none is worse than a shorter one.
    const double tol = 1e-3 * std::fabs(t.rows[b][R]);
    f.add({.name = "longest_vs_shortest",
           .what = "the reward at the longest horizon minus at the shortest",
           .effect = t.rows.back()[R] - t.rows.front()[R],
           .tolerance = tol,
           .deterministic = true});
    f.add({.name = "worse_horizons",
           .what = "horizons worse than a shorter one",
           .effect = double(worse),
           .deterministic = true,
           .predicts = Evidence::Predicts::Same});
    out.push_back(f.judged("horizon-plans-better"));
  }
  if (!restarts.rows.empty()) {
    // The same horizons with bang-bang restarts: the failures above are local
    // optima of the box-constrained problem, not a property of the horizon.
    FindingBuilder f;
    const std::size_t br = argmax(restarts, "total_reward");
    const double t_best = restarts.rows[br][T];
    double plain_at = std::nan("");
    for (const auto& row : t.rows)
      if (row[T] == t_best) plain_at = row[R];
    int plain_held = 0, restart_held = 0;
    for (const auto& row : t.rows) plain_held += row[H] > 0;
    for (const auto& row : restarts.rows) restart_held += row[H] > 0;
    f << "With " << f.num("restarts", restarts.rows[br][restarts.column("switch_restarts")])
      << " bang-bang restarts per tick the best horizon was T = " << f.num("best_horizon_r", t_best)
      << " with reward " << f.num("best_reward_r", restarts.rows[br][R]) << " ("
      << f.num("best_gap_percent_r", 100 * restarts.rows[br][G])
      << "% above the optimal cost; without restarts " << f.num("reward_plain_at_best", plain_at)
      << "), and " << f.num("held_r", restart_held) << " of "
      << f.num("horizons", restarts.rows.size()) << " horizons swung up and held against "
      << f.num("held_plain", plain_held)
      << " without: the long-horizon failures are plans stuck with every torque on its limit "
         "(a local optimum of the box-constrained problem), which more iterations do not leave.";
    // The longest horizon is the best (beyond 0.1%) and beats the shortest.
    double best_shorter = -1e300;
    for (std::size_t i = 0; i + 1 < restarts.rows.size(); ++i)
      best_shorter = std::max(best_shorter, restarts.rows[i][R]);
    const double tol = 1e-3 * std::fabs(restarts.rows[br][R]);
    if (restarts.rows.size() > 1) {
      f.add(
          {.name = "longest_vs_best_shorter_r",
           .what = "with restarts, the reward at the longest horizon minus the best shorter one's",
           .effect = restarts.rows.back()[R] - best_shorter,
           .tolerance = tol,
           .deterministic = true});
      f.add({.name = "longest_vs_shortest_r",
             .what = "minus the shortest's",
             .effect = restarts.rows.back()[R] - restarts.rows.front()[R],
             .tolerance = tol,
             .deterministic = true});
    }
    out.push_back(restarts.rows.size() > 1 ? f.judged("horizon-plans-better") : f.done());
  }
  {
    FindingBuilder f;
    const double t0 = t.rows.front()[t.column("step_us_median")];
    const double t1 = t.rows.back()[t.column("step_us_median")];
    const double ratio = t1 / t0, hratio = t.rows.back()[T] / t.rows.front()[T];
    f << "The median solve time per step rose from " << f.num("step_us_t_min", t0) << " us to "
      << f.num("step_us_t_max", t1) << " us (x" << f.num("time_ratio", ratio) << ") for "
      << f.num("horizon_ratio", hratio) << " times the horizon.";
    const std::size_t P = t.column("step_us_p90");
    f.add(step_time_evidence("log_time_ratio", "ln(time ratio)", t0, t.rows.front()[P], t1,
                             t.rows.back()[P], steps));
    out.push_back(f.judged("horizon-costs-more"));
  }
  return out;
}

ExperimentResult run(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics({"horizon", "switch_restarts", "gap_to_optimum"});
  const double best = reference_swingup_cost(base_config().init, base_config().steps);
  const MachineLoad load = machine_load();  // after the reference solves, before the timings
  const std::vector<int> ts =
      s.int_list("horizon", by_profile<std::vector<int>>(s, {5, 10, 20}, {5, 10, 20, 30, 40, 70},
                                                         {5, 10, 15, 20, 30, 40, 50, 70, 100}));
  const int restarts = static_cast<int>(s.number("switch_restarts", 8));
  const int total = static_cast<int>(ts.size()) * 2;
  int done = 0;
  for (int r : {0, restarts})
    for (int T : ts) {
      PendulumMpcConfig c = base_config();
      c.horizon = T;
      c.solver.iterations = 10;
      c.switch_restarts = r;
      const EpisodeMetrics metrics = run_pendulum_mpc(c).metrics;
      t.rows.push_back(
          with_metrics({double(T), double(r), (-metrics.total_reward - best) / best}, metrics));
      s.report_progress(++done, total);
    }
  ExperimentResult e = single_table(
      "Closed-loop episode per horizon T (10 iterations per tick), without (switch_restarts = 0) "
      "and with bang-bang restarts; gap_to_optimum is (cost - C) / C for the reference optimum "
      "C = " +
          format_quoted(best),
      t);
  e.findings = findings(e.tables[0].table, restarts, base_config().steps);
  for (Finding& f : e.findings)
    if (f.claim == "horizon-costs-more") add_load_note(f, load);
  return e;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "mpc-horizon";
  s.family = "mpc";
  s.title = "Do TIMESTEPS (the horizon) matter?";
  s.questions = {"3.3"};
  s.params = {
      {"horizon", "planning horizons T [steps]", 1, 500, true, true},
      {"switch_restarts", "bang-bang restarts per tick of the second sweep", 1, 100, true, false}};
  // switch_restarts = 0: the plain warm start.
  const auto by_restarts = [](const std::string& col) {
    return std::vector<Series>{only(line("horizon", col, "warm start only"), "switch_restarts", 0),
                               only(line("horizon", col, "with bang-bang restarts"),
                                    "switch_restarts", 0, Series::Compare::Greater)};
  };
  const std::string h = "horizon T [steps]";
  s.figures = {{"",
                "MPC: horizon (10 LQR iterations per tick)",
                {{h, "total reward", by_restarts("total_reward")},
                 {h, "solve time per step [us]", by_restarts("step_us_median"), false, true}}}};
  // The last finding's verdict compares solve times per step.
  s.measures_time = true;
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
