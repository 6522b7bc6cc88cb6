// dyna-slippery-planning: the homework's question 2.2 taken literally — the
// deterministic Dyna-Q (the model keeps the last outcome of each pair) on the
// slippery 8x8 (200-step limit, gamma 0.99, epsilon 0.1) with n planning
// steps per real step (key planning, default 0, 5, 10, 50; n = 0 is
// Q-learning), episodes (key episodes) x seeds 1000 x 10 / 1000 x 5 /
// 400 x 3 (full / quick / tiny). Main table: the median exact greedy success
// within 200 steps per episode and n; table "summary": per n the final
// success (median, quartiles), its mean over all episodes (how fast it
// learned) and the value updates. The finding tests the official answer's
// "more planning with a wrong model is worse": the largest n against the
// smallest and against the best n between them.
#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/error.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using dyna_common::nan_if_never;

ExperimentResult run(const ExperimentSettings& s) {
  tabular::DynaRunConfig base = dyna_common::lake_runs(
      s, static_cast<int>(s.number("episodes", by_profile(s, 400, 1000, 1000))),
      s.seeds_or(by_profile(s, 3, 5, 10)));
  base.slippery = true;
  base.gamma = 0.99;
  std::vector<int> ns = s.int_list("planning", {0, 5, 10, 50});
  std::sort(ns.begin(), ns.end());
  ns.erase(std::unique(ns.begin(), ns.end()), ns.end());
  if (ns.size() < 2)
    throw make_error("dyna-slippery-planning: planning needs at least two different n, got ",
                     ns.size());
  std::vector<dyna_common::Variant> variants;
  for (const int n : ns)
    variants.push_back({"n" + std::to_string(n), [n](tabular::DynaRunConfig& c) {
                          // n = 0 is plain Q-learning: no model at all.
                          c.agent =
                              n == 0 ? tabular::DynaAgent::QLearning : tabular::DynaAgent::Dyna;
                          c.planning = n;
                        }});
  const std::vector<tabular::DynaRun> runs = dyna_common::run_variants(s, base, variants);

  const std::size_t nv = variants.size();
  CsvTable curves = dyna_common::median_greedy_success_curves(variants, runs, base.episodes);
  // Per seed: the final exact greedy success and its mean over all episodes.
  std::vector<std::vector<double>> finals(nv), means(nv);
  for (std::size_t k = 0; k < nv; ++k)
    for (const auto& t : runs[k].results) {
      double sum = 0.0;
      for (const auto& ep : t.episodes) sum += ep.greedy_success;
      finals[k].push_back(t.episodes.back().greedy_success);
      means[k].push_back(sum / double(t.episodes.size()));
    }
  CsvTable sum;
  sum.header = {"planning",         "final_success_median",       "final_success_q1",
                "final_success_q3", "mean_success_over_episodes", "total_updates"};
  std::vector<double> med(nv), mean_over(nv);
  for (std::size_t k = 0; k < nv; ++k) {
    std::vector<std::optional<double>> f(finals[k].begin(), finals[k].end());
    med[k] = runs[k].summary.final_success_probability_median;
    double m = 0.0;
    for (double v : means[k]) m += v;
    mean_over[k] = m / double(means[k].size());
    sum.labels.push_back(variants[k].label);
    sum.rows.push_back({double(ns[k]), med[k], nan_if_never(tabular::quantile_or_never(f, 0.25)),
                        nan_if_never(tabular::quantile_or_never(f, 0.75)), mean_over[k],
                        double(runs[k].summary.total_updates)});
  }
  const std::size_t top = nv - 1;
  const std::string n_top = std::to_string(ns[top]), n_low = std::to_string(ns[0]);
  // The best of the n between the smallest and the largest (by median).
  std::size_t mid = 0;
  for (std::size_t k = 1; k < top; ++k)
    if (mid == 0 || med[k] > med[mid]) mid = k;
  ExperimentResult e;
  {
    FindingBuilder f;
    f << "With the deterministic model on the slippery lake the final greedy success was";
    for (std::size_t k = 0; k < nv; ++k)
      f << (k ? "; " : " ") << "n = " << std::to_string(ns[k]) << ": "
        << f.num("final_n" + std::to_string(ns[k]), med[k]);
    f << " (median of " << std::to_string(base.seeds) << " seeds; optimum within 200 steps "
      << f.num("optimum", runs[0].summary.optimal_success_probability) << "). \"More planning "
      << "with a wrong model is worse\" is tested against the smallest n"
      << (mid > 0 ? " and against the best n between" : "") << ".";
    const auto lower = [&](std::size_t k) {
      Evidence ev = mean_difference(
          "top_vs_n" + std::to_string(ns[k]),
          "final success, n = " + n_top + " minus n = " + std::to_string(ns[k]) + " (seed mean)",
          finals[top], finals[k]);
      ev.predicts = Evidence::Predicts::Lower;
      return ev;
    };
    f.add(lower(0));
    if (mid > 0) f.add(lower(mid));
    e.findings.push_back(f.judged("slippery-more-planning-worse"));
  }
  {
    FindingBuilder f;
    f << "Averaged over all " << std::to_string(base.episodes)
      << " episodes (how fast the policy got good), the greedy success was "
      << f.num("mean_n" + n_low, mean_over[0]) << " at n = " << n_low << " and "
      << f.num("mean_n" + n_top, mean_over[top]) << " at n = " << n_top << ", for "
      << f.num("update_ratio",
               double(runs[top].summary.total_updates) / double(runs[0].summary.total_updates))
      << " times the value updates: "
      << (mean_over[top] > mean_over[0]
              ? "planning on the last outcome still spreads the goal's value faster, but towards "
                "moves that happen a third of the time."
              : "the planning did not make the policy good sooner.");
    e.findings.push_back(f.note("2.2"));
  }
  const std::string setup =
      std::to_string(base.seeds) + " seeds x " + std::to_string(base.episodes) + " episodes";
  e.tables.push_back({"",
                      "per episode: median exact greedy success within 200 steps per n, "
                      "deterministic model (" +
                          setup + ")",
                      std::move(curves)});
  e.tables.push_back({"summary",
                      "per n: final greedy success (median, quartiles), its mean over the "
                      "episodes, value updates (" +
                          setup + ")",
                      std::move(sum)});
  return e;
}

// The raw per-episode medians jump from episode to episode: 20-episode means.
Series smoothed(Series s) {
  s.smooth = 20;
  return s;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "dyna-slippery-planning";
  s.family = "dyna";
  s.title =
      "Slippery FrozenLake8x8 (200-step limit) with the deterministic Dyna-Q unchanged: does more "
      "planning on a wrong model hurt? n = 0 (Q-learning), 5, 10, 50, gamma 0.99, epsilon 0.1, 10 "
      "seeds x 1000 episodes (quick 5 x 1000, tiny 3 x 400); exact success probability of the "
      "greedy policy within 200 steps.";
  s.questions = {"2.2"};
  s.params = {{"planning", "planning steps n (0: Q-learning)", 0, 1000, true, true},
              {"episodes", "episodes per seed", 1, 100000, true, false}};
  using dyna_common::series;
  s.figures = {
      {"",
       "Slippery 8x8, deterministic model: exact greedy success within 200 steps "
       "(median over seeds, 20-episode moving average) per n",
       {{"episode",
         "greedy success probability",
         {smoothed(series("episode", "greedy_success_n*", "n = {}", Series::Style::Lines))}}}},
      {"summary",
       "Slippery 8x8, deterministic model: final greedy success per n",
       {{"planning steps n",
         "greedy success probability",
         {series("planning", "final_success_median", "final (median)"),
          series("planning", "mean_success_over_episodes", "mean over episodes")}}}}};
  s.expected_seconds = {1, 6, 12};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
