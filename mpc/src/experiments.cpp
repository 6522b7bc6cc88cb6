#include <lookahead/mpc/experiments.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/mpc/terminal_value.hpp>

namespace lookahead {

namespace {

constexpr double kPi = std::numbers::pi;
using P = ExperimentProfile;

PendulumMpcConfig base_config() {
  PendulumMpcConfig c;
  c.horizon = 10;
  c.steps = 200;
  c.solver.name = "ilqr";
  return c;
}

void report(const ExperimentSettings& s, int done, int total) {
  if (s.progress) s.progress(done, total);
}

template <class T>
T by_profile(const ExperimentSettings& s, T tiny, T quick, T full) {
  return s.profile == P::Tiny ? tiny : s.profile == P::Quick ? quick : full;
}

std::vector<double> metric_columns(const EpisodeMetrics& m) {
  return {m.total_reward,          m.step_us_median,          m.step_us_p90,
          m.iterations_mean,       double(m.iterations_max),  double(m.unconverged) / m.steps,
          double(m.swing_up_step), m.held_upright ? 1.0 : 0.0};
}

const std::vector<std::string> kMetricNames = {
    "total_reward",   "step_us_median",       "step_us_p90",   "iterations_mean",
    "iterations_max", "unconverged_fraction", "swing_up_step", "held_upright"};

std::vector<std::string> with_metrics(std::vector<std::string> head) {
  head.insert(head.end(), kMetricNames.begin(), kMetricNames.end());
  return head;
}

double first(const CsvTable& t, const std::string& col) {
  return t.rows.front()[t.column(col)];
}
double last(const CsvTable& t, const std::string& col) {
  return t.rows.back()[t.column(col)];
}

// The row index with the largest value of `col`.
std::size_t argmax(const CsvTable& t, const std::string& col) {
  const std::size_t c = t.column(col);
  std::size_t best = 0;
  for (std::size_t i = 1; i < t.rows.size(); ++i)
    if (t.rows[i][c] > t.rows[best][c]) best = i;
  return best;
}

ExperimentResult make_result(std::string name, std::string question, std::string caption,
                             CsvTable table) {
  ExperimentResult e;
  e.name = std::move(name);
  e.question = std::move(question);
  e.tables.push_back({"", std::move(caption), std::move(table)});
  return e;
}

// ---------------------------------------------------------------- lqr-iter

std::vector<Finding> lqr_iter_findings(const CsvTable& t) {
  std::vector<Finding> out;
  const std::size_t b = argmax(t, "total_reward");
  const double best = t.rows[b][t.column("total_reward")];
  const double k_lo = first(t, "lqr_iter"), k_hi = last(t, "lqr_iter");
  const double r_lo = first(t, "total_reward"), r_hi = last(t, "total_reward");
  // Smallest K within 0.1% of the best reward: where returns stop.
  double k_enough = k_hi;
  for (const auto& row : t.rows)
    if (best - row[t.column("total_reward")] <= 1e-3 * std::fabs(best)) {
      k_enough = row[t.column("lqr_iter")];
      break;
    }
  {
    FindingBuilder f;
    const double gap = (best - r_lo) / std::fabs(best);
    f << "With " << f.num("k_min", k_lo) << " iteration(s) per tick the episode reward was "
      << f.num("reward_k_min", r_lo) << ", " << f.num("gap_k_min_percent", 100 * gap)
      << "% below the best (" << f.num("reward_best", best)
      << "); from K = " << f.num("k_enough", k_enough)
      << " on, more iterations changed the reward by less than 0.1% (K = " << f.num("k_max", k_hi)
      << ": " << f.num("reward_k_max", r_hi) << ").";
    const bool few_suboptimal = gap > 0.005;
    const bool balance_in_5_10 = k_enough <= 10;
    out.push_back(f.done(few_suboptimal && balance_in_5_10   ? "confirms"
                         : few_suboptimal || balance_in_5_10 ? "partly"
                                                             : "refutes",
                         "1-3 iterations are fast but suboptimal; 5-10 are a good balance; "
                         "diminishing returns past 10-15"));
  }
  {
    FindingBuilder f;
    const double used = last(t, "iterations_mean"), used_max = last(t, "iterations_max");
    const double unconv_1 = first(t, "unconverged_fraction");
    f << "Warm-started by the shifted plan, iLQR converged (eps 1e-6) in "
      << f.num("iterations_mean_uncapped", used) << " iterations per tick on average and at most "
      << f.num("iterations_max_uncapped", used_max) << " when allowed " << f.num("k_max", k_hi)
      << "; with a cap of " << f.num("k_min", k_lo) << ", "
      << f.num("unconverged_percent_k_min", 100 * unconv_1) << "% of the ticks stopped at the cap.";
    out.push_back(f.done(used_max <= 10 ? "confirms" : "refutes",
                         "LQR typically converges within 5-10 iterations"));
  }
  {
    FindingBuilder f;
    const double t_lo = first(t, "step_us_median"), t_hi = last(t, "step_us_median");
    const double ratio = t_hi / t_lo;
    const bool linear = ratio > 0.5 * k_hi / k_lo;
    f << "The median solve time per step went from " << f.num("step_us_k_min", t_lo)
      << " us (K = " << f.num("k_min", k_lo) << ") to " << f.num("step_us_k_max", t_hi)
      << " us (K = " << f.num("k_max", k_hi) << "), a factor of " << f.num("time_ratio", ratio)
      << " for " << f.num("k_ratio", k_hi / k_lo) << " times the cap";
    if (linear)
      f << ": roughly linear in the cap.";
    else
      f << ": time follows the iterations actually used ("
        << f.num("iterations_used", last(t, "iterations_mean"))
        << " per tick on average), not the cap, because the warm-started solver stops at eps.";
    out.push_back(f.done(linear ? "confirms" : "refutes",
                         "time per action grows linearly with the iterations"));
  }
  return out;
}

ExperimentResult lqr_iter(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics({"lqr_iter"});
  const std::vector<int> ks =
      s.int_list("lqr_iter", by_profile<std::vector<int>>(s, {1, 5, 100}, {1, 2, 3, 5, 10, 30, 100},
                                                          {1, 2, 3, 5, 7, 10, 15, 20, 30, 100}));
  for (std::size_t i = 0; i < ks.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.solver.iterations = ks[i];
    c.solver.eps = 1e-6;
    std::vector<double> row{double(ks[i])};
    const auto m = metric_columns(run_pendulum_mpc(c).metrics);
    row.insert(row.end(), m.begin(), m.end());
    t.rows.push_back(row);
    report(s, static_cast<int>(i + 1), static_cast<int>(ks.size()));
  }
  ExperimentResult e = make_result(
      "mpc-lqr-iter", "How does the number of LQR iterations affect the MPC?",
      "Closed-loop episode (T = 10, 200 steps from hanging down) per cap K on iterations per tick",
      t);
  e.findings = lqr_iter_findings(e.tables[0].table);
  return e;
}

// ----------------------------------------------------------------- horizon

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

std::vector<Finding> horizon_findings(const CsvTable& all, int restarts_count) {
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
    out.push_back(f.done(worse == 0 ? "confirms" : "partly", "longer horizons plan better"));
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
    const bool longest = t_best == restarts.rows.back()[T];
    out.push_back(f.done(longest ? "confirms" : "partly", "longer horizons plan better"));
  }
  {
    FindingBuilder f;
    const double t0 = t.rows.front()[t.column("step_us_median")];
    const double t1 = t.rows.back()[t.column("step_us_median")];
    const double ratio = t1 / t0, hratio = t.rows.back()[T] / t.rows.front()[T];
    f << "The median solve time per step rose from " << f.num("step_us_t_min", t0) << " us to "
      << f.num("step_us_t_max", t1) << " us (x" << f.num("time_ratio", ratio) << ") for "
      << f.num("horizon_ratio", hratio) << " times the horizon.";
    out.push_back(f.done(ratio > 1.5 ? "confirms" : "refutes", "longer horizons cost more"));
  }
  return out;
}

ExperimentResult horizon(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics({"horizon", "switch_restarts", "gap_to_optimum"});
  const double best = reference_swingup_cost(base_config().init, base_config().steps);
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
      std::vector<double> row{double(T), double(r), (-metrics.total_reward - best) / best};
      const auto m = metric_columns(metrics);
      row.insert(row.end(), m.begin(), m.end());
      t.rows.push_back(row);
      report(s, ++done, total);
    }
  ExperimentResult e = make_result(
      "mpc-horizon", "Do TIMESTEPS (the horizon) matter?",
      "Closed-loop episode per horizon T (10 iterations per tick), without (switch_restarts = 0) "
      "and with bang-bang restarts; gap_to_optimum is (cost - 295.30) / 295.30",
      t);
  e.findings = horizon_findings(e.tables[0].table, restarts);
  return e;
}

// ------------------------------------------------------------------- batch

ExperimentResult batch(const ExperimentSettings& s) {
  CsvTable t;
  t.header = {"batch", "threads", "problems_per_second", "batch_reward_mean", "wall_seconds"};
  const std::vector<int> bs =
      s.int_list("batch", by_profile<std::vector<int>>(s, {1, 4}, {1, 8, 32}, {1, 4, 16, 64}));
  std::vector<int> threads{1};
  if (s.threads > 1) threads.push_back(s.threads);
  const int total = static_cast<int>(bs.size() * threads.size());
  int done = 0;
  for (int b : bs)
    for (int th : threads) {
      PendulumMpcConfig c = base_config();
      c.solver.iterations = 5;
      c.solver.eps = 1e-2;
      c.batch = b;
      c.threads = th;
      const PendulumMpcRun r = run_pendulum_mpc(c);
      t.rows.push_back(
          {double(b), double(th), r.problems_per_second, r.batch_reward_mean, r.wall_seconds});
      report(s, ++done, total);
    }
  ExperimentResult e = make_result(
      "mpc-batch", "Does N_BATCH matter?",
      "Batches of closed-loop episodes (episode i > 0 from a random start): throughput per batch "
      "size and thread count",
      t);
  const double pps1 = t.rows.front()[2];
  double best = pps1, best_b = 1, best_th = 1;
  for (const auto& row : t.rows)
    if (row[2] > best) best = row[2], best_b = row[0], best_th = row[1];
  FindingBuilder f;
  f << "One problem at a time ran " << f.num("pps_batch1", pps1)
    << " control steps per second; the best was " << f.num("pps_best", best) << " with batch "
    << f.num("best_batch", best_b) << " on " << f.num("best_threads", best_th) << " thread(s), x"
    << f.num("speedup", best / pps1)
    << ". A batch changes what is solved (more start states), not how well each is solved: "
       "its use is throughput on parallel hardware.";
  e.findings.push_back(f.done(best / pps1 > 1.3 ? "confirms" : "refutes",
                              "larger batches use parallel hardware better"));
  return e;
}

// -------------------------------------------------------------------- init

ExperimentResult init(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics({"theta0", "thetadot0", "reward_per_step"});
  const std::vector<std::pair<double, double>> starts = {
      {kPi, 0.0}, {kPi, 1.0}, {kPi / 2, 0.0}, {0.3, 0.0}, {0.0, 0.0}};
  const int horizon = static_cast<int>(s.number("horizon", 10));
  const int iterations = static_cast<int>(s.number("lqr_iter", 10));
  for (std::size_t i = 0; i < starts.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.init = Vec{{starts[i].first, starts[i].second}};
    c.horizon = horizon;
    c.solver.iterations = iterations;
    const EpisodeMetrics m = run_pendulum_mpc(c).metrics;
    std::vector<double> row{starts[i].first, starts[i].second, m.total_reward / m.steps};
    const auto cols = metric_columns(m);
    row.insert(row.end(), cols.begin(), cols.end());
    t.rows.push_back(row);
    report(s, static_cast<int>(i + 1), static_cast<int>(starts.size()));
  }
  ExperimentResult e = make_result("mpc-init", "Why start the pendulum in the downward position?",
                                   "Closed-loop episode (T = " + std::to_string(horizon) + ", " +
                                       std::to_string(iterations) +
                                       " iterations per tick, 200 steps) per start state",
                                   t);
  const std::size_t R = t.column("total_reward"), S = t.column("swing_up_step");
  FindingBuilder f;
  f << "From hanging down the controller needed " << f.num("swing_up_step_down", t.rows[0][S])
    << " steps before it stayed upright and collected " << f.num("reward_down", t.rows[0][R])
    << "; from 0.3 rad it collected " << f.num("reward_near", t.rows[3][R]) << " and from upright "
    << f.num("reward_up", t.rows[4][R])
    << ". Only the hanging start exercises both phases: energy pumping (the torque limit of 2 "
       "cannot lift the pendulum directly) and then balancing.";
  const bool both = t.rows[0][S] > 0 && t.rows[0][t.column("held_upright")] > 0;
  e.findings.push_back(f.done(both ? "confirms" : "refutes", "it tests both swing-up and balance"));
  return e;
}

// ----------------------------------------------------------------- episode

ExperimentResult episode(const ExperimentSettings& s) {
  CsvTable t;
  t.header = {"step", "theta", "angle", "thetadot", "action", "reward"};
  PendulumMpcConfig c = base_config();
  c.horizon = static_cast<int>(s.number("horizon", 10));
  c.solver.iterations = static_cast<int>(s.number("lqr_iter", 5));
  c.solver.eps = 1e-2;
  const ClosedLoopResult r = run_pendulum_mpc(c).episodes.front();
  for (int k = 0; k < r.steps; ++k)
    t.rows.push_back({double(k), r.states[k](0), angle_normalize(r.states[k](0)), r.states[k](1),
                      r.actions[k](0), r.rewards[k]});
  report(s, 1, 1);
  ExperimentResult e =
      make_result("mpc-episode", "As time goes on, what happens to the actions and the rewards?",
                  "One closed-loop episode (T = " + std::to_string(c.horizon) + ", " +
                      std::to_string(*c.solver.iterations) +
                      " iterations per tick) from hanging down, per step",
                  t);
  // Early = the first 50 steps, late = the last 50; the swing = the steps
  // before the angle first comes within 0.5 rad of upright.
  const int n = static_cast<int>(t.rows.size()), w = std::min(50, n / 2);
  double u_early = 0, u_late = 0, r_early = 0, r_late = 0;
  int at_bound = 0, flips = 0, swing = n;
  for (int k = 0; k < n; ++k)
    if (std::fabs(t.rows[k][2]) < 0.5) {
      swing = k;
      break;
    }
  for (int k = 0; k < w; ++k) {
    u_early += std::fabs(t.rows[k][4]) / w;
    r_early += t.rows[k][5] / w;
    at_bound += std::fabs(t.rows[k][4]) > 1.99;
  }
  for (int k = 1; k < swing; ++k)
    if (t.rows[k][4] * t.rows[k - 1][4] < 0) ++flips;
  for (int k = n - w; k < n; ++k) {
    u_late += std::fabs(t.rows[k][4]) / w;
    r_late += t.rows[k][5] / w;
  }
  FindingBuilder f;
  f << "Over the first " << f.num("window", w) << " steps the mean |torque| was "
    << f.num("abs_u_early", u_early) << " N m (" << f.num("at_bound_early", at_bound)
    << " steps at the limit); the torque changed sign " << f.num("sign_changes_swing", flips)
    << " times in the " << f.num("swing_steps", swing)
    << " steps before the pendulum first came within 0.5 rad of upright. Over the last "
    << f.num("window", w) << " steps it was " << f.num("abs_u_late", u_late)
    << " N m, and the mean reward per step rose from " << f.num("reward_early", r_early) << " to "
    << f.num("reward_late", r_late) << ".";
  const bool alternating = flips >= 2;
  const bool confirms = alternating && u_early > 5 * u_late && r_late > r_early && r_late > -0.05;
  e.findings.push_back(
      f.done(confirms ? "confirms" : "partly",
             "large alternating torques early, small corrections later; rewards rise toward 0"));
  return e;
}

// ---------------------------------------------------------------- no-model

ExperimentResult no_model(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics({"needs_derivatives", "horizon", "gap_to_optimum"});
  const double best = reference_swingup_cost(base_config().init, base_config().steps);
  struct Entry {
    std::string solver;
    std::string model;
    bool derivatives;
    int iterations;
  };
  std::vector<Entry> entries = {{"ilqr", "true", true, 10},
                                {"ilqr", "cvode", true, 10},
                                {"cem", "true", false, 0},
                                {"mppi", "true", false, 0},
                                {"random", "true", false, 0},
                                {"nlopt:LN_BOBYQA", "true", false, 400},
                                {"nlopt:LD_LBFGS", "true", true, 50},
                                {"ceres", "true", true, 20}};
  if (s.profile == P::Tiny) entries = {entries[0], entries[3]};
  if (s.profile == P::Quick)
    entries = {entries[0], entries[1], entries[2], entries[3], entries[4], entries[5]};
  const int horizon = static_cast<int>(s.number("horizon", 20));
  const int bobyqa = static_cast<int>(s.number("bobyqa_evaluations", 400));
  const int samples = static_cast<int>(s.number("samples", 0));  // 0: each planner's own
  for (Entry& e : entries)
    if (e.solver == "nlopt:LN_BOBYQA") e.iterations = bobyqa;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.horizon = horizon;
    c.solver.name = entries[i].solver;
    c.model = entries[i].model;
    if (entries[i].iterations > 0) c.solver.iterations = entries[i].iterations;
    if (s.profile != P::Full && c.solver.name == "cem") c.solver.samples = 200;
    if (samples > 0 &&
        (c.solver.name == "cem" || c.solver.name == "mppi" || c.solver.name == "random"))
      c.solver.samples = samples;
    const EpisodeMetrics m = run_pendulum_mpc(c).metrics;
    t.labels.push_back(entries[i].model == "cvode" ? entries[i].solver + "+cvode-model"
                                                   : entries[i].solver);
    std::vector<double> row{entries[i].derivatives ? 1.0 : 0.0, double(c.horizon),
                            (-m.total_reward - best) / best};
    const auto cols = metric_columns(m);
    row.insert(row.end(), cols.begin(), cols.end());
    t.rows.push_back(row);
    report(s, static_cast<int>(i + 1), static_cast<int>(entries.size()));
  }
  ExperimentResult e = make_result(
      "mpc-no-model", "Without access to the model dynamics, can MPC still be used?",
      "Closed-loop episode (T = " + std::to_string(horizon) +
          ") per solver; needs_derivatives = 1 when the solver uses the model's Jacobians",
      t);
  const std::size_t D = t.column("needs_derivatives"), G = t.column("gap_to_optimum"),
                    H = t.column("held_upright"), U = t.column("step_us_median");
  // The best solver that never touches a derivative, against iLQR (row 0).
  std::size_t bf = t.rows.size();
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    if (t.rows[i][D] == 0 && (bf == t.rows.size() || t.rows[i][G] < t.rows[bf][G])) bf = i;
  if (bf < t.rows.size()) {
    FindingBuilder f;
    int held = 0, free = 0;
    for (const auto& row : t.rows)
      if (row[D] == 0) ++free, held += row[H] > 0;
    f << "The best derivative-free planner, " << t.labels[bf] << ", came within "
      << f.num("best_free_gap_percent", 100 * t.rows[bf][G])
      << "% of the optimal cost (iLQR: " << f.num("ilqr_gap_percent", 100 * t.rows[0][G])
      << "%) at " << f.num("best_free_step_us", t.rows[bf][U]) << " us per step against "
      << f.num("ilqr_step_us", t.rows[0][U]) << " us; " << f.num("held", held) << " of "
      << f.num("free", free) << " derivative-free planners swung up and held.";
    e.findings.push_back(f.done(held > 0 ? "confirms" : "refutes",
                                "MPC works without model derivatives (sampling-based planners)"));
  }
  return e;
}

// ----------------------------------------------------------------- learned

ExperimentResult learned(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics(
      {"episodes", "steps_per_episode", "noise", "samples", "one_step_rmse", "multi_step_rmse_20"});
  struct Data {
    int episodes, steps;
    double noise;
  };
  std::vector<Data> data = {
      {2, 20, 0.0}, {10, 200, 0.0}, {10, 200, 0.01}, {10, 200, 0.05}, {2, 20, 0.05}};
  if (s.profile == P::Tiny) data = {{2, 20, 0.0}};
  if (s.profile == P::Quick) data = {{2, 20, 0.0}, {10, 200, 0.05}};
  if (s.params.count("episodes") || s.params.count("noise")) {
    // A grid in place of the hand-picked data sets: every (episodes, noise)
    // pair at steps_per_episode steps.
    const std::vector<int> eps = s.int_sweep("mpc-learned", "episodes", {10});
    const std::vector<double> noise = s.sweep("mpc-learned", "noise", {0.0});
    data.clear();
    for (int n : eps)
      for (double sd : noise) data.push_back({n, 200, sd});
  }
  if (s.params.count("steps_per_episode"))
    for (Data& d : data) d.steps = static_cast<int>(s.number("steps_per_episode", 200));
  const std::vector<std::string> models = {"true", "learned-params", "learned-features"};
  const int total = static_cast<int>(1 + (models.size() - 1) * data.size());
  int done = 0;
  for (const auto& model : models)
    for (const Data& d : data) {
      PendulumMpcConfig c = base_config();
      c.horizon = static_cast<int>(s.number("horizon", 10));
      c.solver.iterations = static_cast<int>(s.number("lqr_iter", 10));
      c.model = model;
      c.learn_episodes = d.episodes;
      c.learn_steps = d.steps;
      c.learn_noise = d.noise;
      const PendulumMpcRun r = run_pendulum_mpc(c);
      t.labels.push_back(model);
      const bool fitted = model != "true";
      std::vector<double> row{fitted ? double(d.episodes) : 0.0,
                              fitted ? double(d.steps) : 0.0,
                              fitted ? d.noise : 0.0,
                              double(r.model.samples),
                              fitted ? r.model.one_step_rmse : 0.0,
                              fitted ? r.model.multi_step_rmse : 0.0};
      const auto cols = metric_columns(r.metrics);
      row.insert(row.end(), cols.begin(), cols.end());
      t.rows.push_back(row);
      report(s, ++done, total);
      if (model == "true") break;  // the reference needs one run
    }
  ExperimentResult e = make_result(
      "mpc-learned", "Without the model: fit one from the plant's data, then plan with it",
      "MPC (T = " + std::to_string(static_cast<int>(s.number("horizon", 10))) +
          ") on models fitted to random-torque data, per model, data size and state noise",
      t);
  const std::size_t R = t.column("total_reward"), H = t.column("held_upright"),
                    N = t.column("samples");
  // The fewest samples with which a learned model still swung up and held.
  std::size_t pick = t.rows.size();
  for (std::size_t i = 1; i < t.rows.size(); ++i)
    if (t.rows[i][H] > 0 && (pick == t.rows.size() || t.rows[i][N] < t.rows[pick][N])) pick = i;
  FindingBuilder f;
  if (pick < t.rows.size()) {
    f << "A " << t.labels[pick] << " model fitted to " << f.num("samples", t.rows[pick][N])
      << " transitions (state noise " << f.num("noise", t.rows[pick][t.column("noise")])
      << ") swung up and held with reward " << f.num("reward_learned", t.rows[pick][R])
      << ", against " << f.num("reward_true", t.rows[0][R]) << " with the true model.";
    e.findings.push_back(f.done("confirms", "MPC works on a learned model"));
  } else {
    f << "No learned model swung up and held; the true model's reward was "
      << f.num("reward_true", t.rows[0][R]) << ".";
    e.findings.push_back(f.done("refutes", "MPC works on a learned model"));
  }
  return e;
}

// ---------------------------------------------------------- terminal value

ExperimentResult terminal_value(const ExperimentSettings& s) {
  CsvTable t;
  t.header = {"horizon",        "with_value",   "cost_from_pi_0", "optimum_pi_0",
              "cost_from_pi_1", "optimum_pi_1", "step_us_median", "fit_cv_rmse"};
  // The value: 100-step solves from a grid of starts (every state along each
  // solution a sample), fitted by Ceres on periodic cubic B-splines.
  const int n_theta = by_profile(s, 6, 16, 24), n_speed = by_profile(s, 3, 9, 13);
  const std::vector<ValueSample> samples =
      pendulum_value_targets(pendulum_value_grid(n_theta, n_speed), 100, 1, std::max(1, s.threads));
  ValueBasis basis;
  basis.kind = "bspline";
  basis.theta_cells = by_profile(s, 8, 32, 32);
  basis.speed_cells = by_profile(s, 6, 24, 24);
  ValueFitReport fit_report;
  const auto value = std::make_shared<PeriodicValueFunction>(fit_value_function(
      samples, basis, pendulum_dynamics_tag(), 1e-5, s.profile == P::Tiny ? 0 : 5, &fit_report));
  const Vec hanging{{kPi, 0.0}}, pushed{{kPi, 1.0}};
  const double best0 = reference_swingup_cost(hanging, 200);
  const double best1 = reference_swingup_cost(pushed, 500);
  const std::vector<int> ts =
      s.int_list("horizon", by_profile<std::vector<int>>(s, {10}, {5, 10, 20}, {5, 10, 20, 30}));
  // Three iterations per tick: with V the solver rarely meets eps (V's
  // kinks make it oscillate), so a larger cap buys time, not cost.
  const int iterations = static_cast<int>(s.number("lqr_iter", 3));
  const int total = static_cast<int>(ts.size()) * 2;
  int done = 0;
  for (int T : ts)
    for (int with : {0, 1}) {
      PendulumMpcConfig c = base_config();
      c.horizon = T;
      c.solver.iterations = iterations;
      if (with) c.terminal_value = value;
      const EpisodeMetrics m0 = run_pendulum_mpc(c).metrics;
      c.init = pushed;
      c.steps = 500;
      const EpisodeMetrics m1 = run_pendulum_mpc(c).metrics;
      t.rows.push_back({double(T), double(with), -m0.total_reward, best0, -m1.total_reward, best1,
                        m0.step_us_median, fit_report.cv_rmse});
      report(s, ++done, total);
    }
  ExperimentResult e = make_result(
      "mpc-terminal-value",
      "Does a fitted terminal cost-to-go let a short horizon swing up near the optimum?",
      "Closed-loop cost per horizon (3 iLQR iterations per tick), without (with_value = 0) and "
      "with the fitted V, next to the reference optima",
      t);
  // The T = 10 pair, the homework's horizon, or the first horizon.
  const double T10 = std::find(ts.begin(), ts.end(), 10) != ts.end() ? 10.0 : double(ts.front());
  double without = 0, with = 0, without1 = 0, with1 = 0;
  for (const auto& row : t.rows)
    if (row[0] == T10)
      (row[1] > 0 ? with : without) = row[2], (row[1] > 0 ? with1 : without1) = row[4];
  FindingBuilder f;
  f << "At T = " << f.num("horizon", T10) << " the closed-loop cost from (pi, 0) was "
    << f.num("cost_without", without) << " without and " << f.num("cost_with", with)
    << " with the fitted cost-to-go (optimum " << f.num("optimum_0", best0) << "); from (pi, 1) "
    << f.num("cost_without_1", without1) << " and " << f.num("cost_with_1", with1) << " (optimum "
    << f.num("optimum_1", best1) << "). The fit's "
    << (fit_report.folds > 0 ? "cross-validated" : "training") << " RMSE was "
    << f.num("fit_rmse", fit_report.folds > 0 ? fit_report.cv_rmse : fit_report.train_rmse)
    << " over " << f.num("samples", fit_report.samples) << " cost-to-go samples.";
  e.findings.push_back(f.done());
  // The shortest horizon at which V brings both starts within 5% of the
  // optimum, and what V costs in solve time at T = 10.
  {
    FindingBuilder g;
    double t_ok = -1, c0 = 0, c1 = 0, us_with = 0, us_without = 0;
    for (const auto& row : t.rows) {
      if (row[0] == T10) (row[1] > 0 ? us_with : us_without) = row[6];
      if (row[1] > 0 && t_ok < 0 && row[2] <= 1.05 * best0 && row[4] <= 1.05 * best1)
        t_ok = row[0], c0 = row[2], c1 = row[4];
    }
    if (t_ok > 0)
      g << "With the fitted value, T = " << g.num("horizon_within_5_percent", t_ok)
        << " was the shortest horizon within 5% of both optima (" << g.num("cost_0_at", c0)
        << " and " << g.num("cost_1_at", c1) << ").";
    else
      g << "No horizon tried brought both starts within 5% of the optimum with the fitted value.";
    g << " At T = " << g.num("horizon", T10) << " the value raised the median solve time per step "
      << "from " << g.num("step_us_without", us_without) << " to " << g.num("step_us_with", us_with)
      << " us.";
    e.findings.push_back(g.done());
  }
  return e;
}

const std::vector<std::string>& names() {
  static const std::vector<std::string> n = {"mpc-lqr-iter", "mpc-horizon",       "mpc-batch",
                                             "mpc-init",     "mpc-episode",       "mpc-no-model",
                                             "mpc-learned",  "mpc-terminal-value"};
  return n;
}

}  // namespace

std::vector<std::string> mpc_experiment_names() {
  return names();
}

std::vector<ExperimentParam> mpc_experiment_params(const std::string& name) {
  if (name == "mpc-lqr-iter")
    return {{"lqr_iter", "caps on iLQR iterations per tick", 1, 1000, true, true}};
  if (name == "mpc-horizon")
    return {{"horizon", "planning horizons T [steps]", 1, 500, true, true},
            {"switch_restarts", "bang-bang restarts per tick of the second sweep", 1, 100, true,
             false}};
  if (name == "mpc-batch") return {{"batch", "batch sizes [episodes]", 1, 4096, true, true}};
  if (name == "mpc-init" || name == "mpc-episode")
    return {{"horizon", "planning horizon T [steps]", 1, 500, true, false},
            {"lqr_iter", "iLQR iterations per tick", 1, 1000, true, false}};
  if (name == "mpc-learned")
    return {{"horizon", "planning horizon T [steps]", 1, 500, true, false},
            {"lqr_iter", "iLQR iterations per tick", 1, 1000, true, false},
            {"episodes",
             "random-torque episodes of each data set; with noise, a grid in place "
             "of the profile's hand-picked sets",
             2, 10000, true, true},
            {"noise", "std of the state noise of each data set [rad, rad/s]", 0, 1, false, true},
            {"steps_per_episode", "steps of each random-torque episode", 20, 10000, true, false}};
  if (name == "mpc-no-model")
    return {{"horizon", "planning horizon T of every planner [steps]", 1, 500, true, false},
            {"samples",
             "control sequences per iteration of CEM, MPPI and random shooting "
             "(default: each planner's, CEM 200 below the full profile)",
             1, 1e6, true, false},
            {"bobyqa_evaluations", "cost evaluations per tick of NLopt LN_BOBYQA", 1, 1e6, true,
             false}};
  if (name == "mpc-terminal-value")
    return {{"horizon", "planning horizons T [steps]", 1, 500, true, true},
            {"lqr_iter", "iLQR iterations per tick", 1, 1000, true, false}};
  if (std::find(names().begin(), names().end(), name) == names().end())
    throw make_error("unknown experiment '", name, "' (valid: ", join(names()), ")");
  return {};
}

ExperimentResult run_mpc_experiment(const std::string& name, const ExperimentSettings& s) {
  s.validate();
  validate_params(name, s.params, mpc_experiment_params(name));
  if (name == "mpc-lqr-iter") return lqr_iter(s);
  if (name == "mpc-horizon") return horizon(s);
  if (name == "mpc-batch") return batch(s);
  if (name == "mpc-init") return init(s);
  if (name == "mpc-episode") return episode(s);
  if (name == "mpc-no-model") return no_model(s);
  if (name == "mpc-learned") return learned(s);
  return terminal_value(s);
}

}  // namespace lookahead
