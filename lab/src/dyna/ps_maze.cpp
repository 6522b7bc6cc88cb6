// dyna-ps-maze: Sutton & Barto Example 8.4. Dyna-Q and prioritized sweeping
// (both n = 5, alpha 0.1, 0.5 and 1, gamma 0.95, epsilon 0.1, theta 1e-4) on
// the Dyna maze scaled by k = 1..5 / 1..3 / 1..2 (full / quick / tiny; key
// max_k), 10 / 5 / 2 seeds, each run (at most 1000 episodes) until its greedy
// policy reaches the goal within 20% of the shortest path; main table per
// (alpha, k): value updates and real steps until then, the Dyna-Q /
// prioritized sweeping ratio of the medians, and the share of its budget
// prioritized sweeping used.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/prioritized_sweeping.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using dyna_common::nan_if_never;
using tabular::median_or_never;
using tabular::quantile_or_never;

std::vector<std::optional<double>> updates_to_optimal(
    const std::vector<tabular::TrainingResult>& rs) {
  std::vector<std::optional<double>> out;
  for (const auto& r : rs) out.push_back(dyna_common::as_double(r.updates_to_optimal));
  return out;
}

// Real steps until the first optimal episode (nullopt if never).
std::vector<std::optional<double>> steps_to_optimal(
    const std::vector<tabular::TrainingResult>& rs) {
  std::vector<std::optional<double>> out;
  for (const auto& r : rs) {
    if (!r.first_optimal_episode) {
      out.push_back(std::nullopt);
      continue;
    }
    double steps = 0.0;
    for (int ep = 0; ep < *r.first_optimal_episode; ++ep)
      steps += r.episodes[std::size_t(ep)].steps;
    out.push_back(steps);
  }
  return out;
}

// One finding per alpha: the range of the ratio of medians over k.
Finding finding_for(const CsvTable& t, double alpha, int max_k, int seeds) {
  const auto alpha_col = t.column_values("alpha");
  const auto ratio_col = t.column_values("ratio");
  const auto per_step_col = t.column_values("ps_updates_per_step");
  const auto dsteps = t.column_values("dyna_steps_median");
  const auto psteps = t.column_values("ps_steps_median");
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0, used = 0.0, steps_ratio = 0.0;
  int rows = 0, missing = 0;
  std::size_t lo_row = 0, hi_row = 0;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (alpha_col[r] != alpha) continue;
    if (std::isnan(ratio_col[r])) {
      ++missing;
      continue;
    }
    if (ratio_col[r] < lo) lo = ratio_col[r], lo_row = r;
    if (ratio_col[r] > hi) hi = ratio_col[r], hi_row = r;
    used += per_step_col[r];
    steps_ratio += dsteps[r] / psteps[r];
    ++rows;
  }
  FindingBuilder f;
  const std::string a = format_quoted(alpha);
  if (rows == 0) {
    f << "With alpha " << f.num("alpha", alpha)
      << " more than half the seeds never reached a near-shortest policy for one of the agents.";
    f.add({.name = "log_ratio_min_vs_5",
           .what = "ln(smallest ratio / 5)",
           .effect = std::nan(""),
           .n = seeds});
    return f.judged("ps-maze-fewer-updates");
  }
  f << "With alpha " << f.num("alpha", alpha) << " Dyna-Q needs " << f.num("ratio_min_a" + a, lo)
    << " to " << f.num("ratio_max_a" + a, hi)
    << " times the value updates of prioritized sweeping over k = 1.." << f.num("max_k", max_k);
  if (missing > 0) f << " (" << f.num("sizes_missing_a" + a, missing) << " sizes undecided)";
  f << "; prioritized sweeping uses " << f.num("ps_updates_per_step_a" + a, used / rows)
    << " of its 5 updates per real step, and Dyna-Q's real steps to get there are "
    << f.num("steps_ratio_a" + a, steps_ratio / rows) << " times its (mean over k).";
  if (steps_ratio / rows < 1.0) {
    f << " Each backup removes only " << f.num("removed_a" + a, alpha)
      << " of a pair's error, so the largest errors stay near the goal and the queue re-backs "
         "them, while the frontier pairs that would turn the greedy policy wait at small "
         "priorities; uniform Dyna-Q extends the frontier regardless.";
  }
  // The ratio of medians in logs, each median's error from its quartiles:
  // the smallest ratio against 5 (the claim's "far fewer"), the largest against 1.
  const auto log_se = [&](std::size_t r) {
    const auto rel = [&](const std::string& agent) {
      return median_standard_error(t.rows[r][t.column(agent + "_updates_q1")],
                                   t.rows[r][t.column(agent + "_updates_q3")], seeds) /
             t.rows[r][t.column(agent + "_updates_median")];
    };
    return std::hypot(rel("dyna"), rel("ps"));
  };
  f.add({.name = "log_ratio_min_vs_5_a" + a,
         .what = "ln(smallest ratio / 5)",
         .effect = std::log(lo / 5.0),
         .standard_error = log_se(lo_row),
         .n = seeds});
  f.add({.name = "log_ratio_max_a" + a,
         .what = "ln(largest ratio)",
         .effect = std::log(hi),
         .standard_error = log_se(hi_row),
         .n = seeds});
  return f.judged("ps-maze-fewer-updates");
}

ExperimentResult run(const ExperimentSettings& s) {
  const int max_k = static_cast<int>(s.number("max_k", by_profile(s, 2, 3, 5)));
  const int seeds = s.seeds_or(by_profile(s, 2, 5, 10));
  const int n = 5;
  CsvTable t;
  t.header = {"alpha",
              "k",
              "states",
              "shortest_path",
              "dyna_updates_median",
              "dyna_updates_q1",
              "dyna_updates_q3",
              "ps_updates_median",
              "ps_updates_q1",
              "ps_updates_q3",
              "ratio",
              "dyna_optimal_seeds",
              "ps_optimal_seeds",
              "dyna_steps_median",
              "ps_steps_median",
              "ps_updates_per_step"};
  // alpha 0.1 is the chapter's, 0.5 a well-known reimplementation's, 1 is
  // exact on a deterministic maze.
  const std::vector<double> alphas{0.1, 0.5, 1.0};
  int done = 0;
  for (const double alpha : alphas)
    for (int k = 1; k <= max_k; ++k) {
      const dyna_common::Maze maze = dyna_common::load_maze("dyna-maze-k" + std::to_string(k));
      const int episodes = 1000;
      std::vector<tabular::TrainingResult> dyna(static_cast<std::size_t>(seeds));
      std::vector<tabular::TrainingResult> ps(static_cast<std::size_t>(seeds));
      parallel_for(seeds, s.threads, [&](int i) {
        const auto seed = s.seed + static_cast<std::uint64_t>(i);
        tabular::DynaQAgent d(maze.mdp.num_states(), maze.mdp.num_actions(),
                              dyna_common::textbook_dyna(n, alpha), seed);
        dyna[std::size_t(i)] = dyna_common::train_on_maze(maze, d, episodes, seed, true, 1.2);
        tabular::PrioritizedSweepingOptions o;
        o.alpha = alpha;
        o.gamma = 0.95;
        o.exploration = tabular::ExplorationOptions::epsilon_greedy(0.1);
        o.planning_steps = n;
        o.theta = 1e-4;
        tabular::PrioritizedSweepingAgent p(maze.mdp.num_states(), maze.mdp.num_actions(), o, seed);
        ps[std::size_t(i)] = dyna_common::train_on_maze(maze, p, episodes, seed, true, 1.2);
      });
      s.report_progress(++done, max_k * static_cast<int>(alphas.size()));
      const auto du = updates_to_optimal(dyna);
      const auto pu = updates_to_optimal(ps);
      const auto ds = steps_to_optimal(dyna);
      const auto pst = steps_to_optimal(ps);
      const auto dm = median_or_never(du);
      const auto pm = median_or_never(pu);
      // Planning budget used: PS's updates per real step over the whole run.
      std::vector<std::optional<double>> per_step;
      for (const auto& r : ps) {
        double steps = 0.0;
        for (const auto& ep : r.episodes) steps += ep.steps;
        per_step.push_back(double(r.episodes.back().cumulative_updates) / std::max(steps, 1.0));
      }
      int d_ok = 0;
      int p_ok = 0;
      for (const auto& v : du) d_ok += v ? 1 : 0;
      for (const auto& v : pu) p_ok += v ? 1 : 0;
      t.rows.push_back(
          {alpha, double(k), double(maze.mdp.num_states()), double(maze.shortest), nan_if_never(dm),
           nan_if_never(quantile_or_never(du, 0.25)), nan_if_never(quantile_or_never(du, 0.75)),
           nan_if_never(pm), nan_if_never(quantile_or_never(pu, 0.25)),
           nan_if_never(quantile_or_never(pu, 0.75)), dm && pm ? *dm / *pm : std::nan(""),
           double(d_ok), double(p_ok), nan_if_never(median_or_never(ds)),
           nan_if_never(median_or_never(pst)), nan_if_never(median_or_never(per_step))});
    }
  ExperimentResult e;
  for (const double alpha : alphas) e.findings.push_back(finding_for(t, alpha, max_k, seeds));
  e.tables.push_back({"",
                      "per (alpha, k): value updates and real steps to a near-shortest policy, "
                      "and the ratio (median over " +
                          std::to_string(seeds) + " seeds)",
                      std::move(t)});
  return e;
}

// Per alpha: the rows of that alpha only.
Series of_alpha(const std::string& y, const std::string& title, double alpha,
                Series::Style style = Series::Style::LinesPoints) {
  Series s = dyna_common::series("states", y, title + dyna_common::label_of(alpha), style);
  s.where = "alpha";
  s.value = alpha;
  return s;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "dyna-ps-maze";
  s.family = "dyna";
  s.title =
      "Sutton & Barto Example 8.4: value updates until the greedy policy reaches the goal within "
      "20% of the shortest path, Dyna-Q against prioritized sweeping (both n = 5, alpha 0.1, 0.5 "
      "and 1, gamma 0.95, epsilon 0.1, theta 1e-4), on the Dyna maze with each cell replaced by "
      "k x k cells; median over 10 seeds (quick 5, tiny 2). The book: prioritized sweeping needs "
      "5 to 10 times fewer.";
  s.questions = {"2.5"};
  s.params = {{"max_k", "largest maze scale k (the maze with each cell replaced by k x k cells)", 1,
               8, true, false}};
  Panel updates{"states", "value updates", {}, true, true};
  Panel ratio{"states", "Dyna-Q / prioritized sweeping (ratio of medians)", {}, true, true};
  for (const double alpha : {0.1, 0.5, 1.0}) {
    updates.series.push_back(of_alpha("dyna_updates_median", "Dyna-Q, alpha ", alpha));
    updates.series.push_back(of_alpha("ps_updates_median", "prioritized sweeping, alpha ", alpha,
                                      Series::Style::DashedLines));
    ratio.series.push_back(of_alpha("ratio", "alpha ", alpha));
  }
  s.figures = {{"",
                "Example 8.4: value updates until the greedy policy is within 20% of the shortest "
                "path (median over seeds, n = 5)",
                {updates, ratio}}};
  s.expected_seconds = {1, 1, 20};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
