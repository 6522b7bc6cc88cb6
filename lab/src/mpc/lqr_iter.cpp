// mpc-lqr-iter: iterations per tick K (T = 10, eps = 1e-6 so K binds) against
// total reward, solve time per step and the iterations actually used.
#include <cmath>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace mpc_common;

std::vector<Finding> findings(const CsvTable& t, int steps) {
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
    // Deterministic episodes: few iterations cost reward (beyond 0.5%),
    // and the reward stops changing by K = 10 (whole numbers: 10.5 - K > 0).
    f.add({.name = "gap_k_min",
           .what = "the relative gap at the fewest iterations",
           .effect = gap,
           .tolerance = 0.005,
           .deterministic = true});
    f.add({.name = "k_enough_margin",
           .what = "10.5 minus the K from which the reward holds",
           .effect = 10.5 - k_enough,
           .deterministic = true});
    out.push_back(f.judged("lqr-iter-balance"));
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
    f.add({.name = "iterations_margin",
           .what = "10.5 minus the most iterations a tick used",
           .effect = 10.5 - used_max,
           .deterministic = true});
    out.push_back(f.judged("lqr-converges-5-10"));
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
    // Linear within a factor 2: the time ratio above half the cap's ratio.
    f.add(step_time_evidence(
        "log_time_ratio_vs_half_k", "ln(time ratio) minus ln(half the cap's ratio)", t_lo,
        first(t, "step_us_p90"), t_hi, last(t, "step_us_p90"), steps, 0.5 * k_hi / k_lo));
    out.push_back(f.judged("lqr-time-linear"));
  }
  return out;
}

ExperimentResult run(const ExperimentSettings& s) {
  const MachineLoad load = machine_load();
  CsvTable t;
  t.header = with_metrics({"lqr_iter"});
  const std::vector<int> ks =
      s.int_list("lqr_iter", by_profile<std::vector<int>>(s, {1, 5, 100}, {1, 2, 3, 5, 10, 30, 100},
                                                          {1, 2, 3, 5, 7, 10, 15, 20, 30, 100}));
  for (std::size_t i = 0; i < ks.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.solver.iterations = ks[i];
    c.solver.eps = 1e-6;
    t.rows.push_back(with_metrics({double(ks[i])}, run_pendulum_mpc(c).metrics));
    s.report_progress(static_cast<int>(i + 1), static_cast<int>(ks.size()));
  }
  ExperimentResult e = single_table(
      "Closed-loop episode (T = 10, 200 steps from hanging down) per cap K on iterations per tick",
      t);
  e.findings = findings(e.tables[0].table, base_config().steps);
  for (Finding& f : e.findings)
    if (f.claim == "lqr-time-linear") add_load_note(f, load);
  return e;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "mpc-lqr-iter";
  s.family = "mpc";
  s.title = "How does the number of LQR iterations affect the MPC?";
  s.questions = {"3.1"};
  s.params = {{"lqr_iter", "caps on iLQR iterations per tick", 1, 1000, true, true}};
  const std::string k = "LQR iterations per tick";
  Panel reward{k, "total reward", {line("lqr_iter", "total_reward", "reward")}, true};
  Panel time{k,
             "solve time per step [us]",
             {line("lqr_iter", "step_us_median", "median"), line("lqr_iter", "step_us_p90", "p90")},
             true};
  Panel used{
      k,
      "iterations used",
      {line("lqr_iter", "iterations_mean", "mean"), line("lqr_iter", "iterations_max", "max")},
      true};
  s.figures = {{"",
                "MPC: iterations per tick (T = 10, Pendulum-v1 from hanging down)",
                {reward, time, used}}};
  // The third finding's verdict compares solve times per step.
  s.measures_time = true;
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
