// muzero-seeds: how reliably the default MuZero configuration solves
// CartPole-v1 — one training run per seed (full 20, quick 2, tiny 1), each
// to the profile's budget without stopping at the first solve, so that the
// last evaluation says whether a solved run stays solved. Per seed: env steps
// to the first greedy mean >= 475, the last and best evaluation, keep_best's
// held-out score (setting keep_best), wall time; over seeds: solved count,
// median and quartiles of the env steps to solve (a seed that never solves
// counts as never), how many end at >= 475. Settings reanalyse_search_rate
// and keep_best select the issue-20 mechanisms.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace muzero_common;

// Measured on the project's machine at the default 2 threads (two runs side
// by side): tiny one 200-step run, quick two of 2,000, full twenty of 10,000.
constexpr ExpectedSeconds kExpected{1, 40, 2500};
constexpr int kDefaultThreads = 2;
constexpr double kThreshold = 475.0;  // CartPole-v1's registered threshold

Budget seeds_budget(const ExperimentSettings& s) {
  ExperimentSettings t = s;
  if (t.seeds == 0)
    t.seeds = s.profile == ExperimentProfile::Full    ? 20
              : s.profile == ExperimentProfile::Quick ? 2
                                                      : 1;
  return budget_for(t, false, "muzero-seeds");
}

muzero::TrainerOptions trainer(const ExperimentSettings& s, const Budget& b) {
  muzero::TrainerOptions o = base_options(b);
  o.reanalyse_search_rate = s.number("reanalyse_search_rate", 0.0);
  o.keep_best = s.number("keep_best", 1.0) != 0.0;
  return o;
}

std::vector<Cell> cells(const ExperimentSettings& s) {
  const Budget b = seeds_budget(s);
  return training_cells({"default"}, b.seeds, kExpected.at(s.profile) * kDefaultThreads);
}

ExperimentResult run_cell(const ExperimentSettings& s, const Cell& cell) {
  const Budget b = seeds_budget(s);
  return run_training_cell({trainer(s, b)}, b.seeds, s, cell);
}

double count_at_least(const std::vector<double>& v, double level) {
  return static_cast<double>(
      std::count_if(v.begin(), v.end(), [&](double x) { return x >= level; }));
}

ExperimentResult combine(const ExperimentSettings& s, const std::vector<ExperimentResult>& parts) {
  const Budget b = seeds_budget(s);
  const muzero::TrainerOptions o = trainer(s, b);
  const std::vector<Curve> runs = curves_of(parts);
  ExperimentTable per_seed{"",
                           "per seed: env steps to the first greedy mean >= 475 (NaN: never "
                           "within the budget), the last and the best evaluation, the kept "
                           "network's held-out evaluation (keep_best; NaN otherwise), wall time",
                           {}};
  per_seed.table.header = {"seed_index", "steps_to_solve",  "last_eval",
                           "best_eval",  "kept_final_eval", "wall_seconds"};
  std::vector<std::optional<double>> steps;
  std::vector<double> last, kept, walls;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Curve& c = runs[k];
    const double best = c.eval.empty() ? kNaN : *std::max_element(c.eval.begin(), c.eval.end());
    per_seed.table.labels.push_back("seed-" + std::to_string(k));
    per_seed.table.rows.push_back({static_cast<double>(k),
                                   c.steps_to_solve ? static_cast<double>(*c.steps_to_solve) : kNaN,
                                   c.final_eval, best, c.kept_final_eval, c.wall_seconds});
    steps.push_back(c.steps_to_solve ? std::optional<double>(static_cast<double>(*c.steps_to_solve))
                                     : std::nullopt);
    last.push_back(c.final_eval);
    kept.push_back(c.kept_final_eval);
    walls.push_back(c.wall_seconds);
  }
  const auto or_nan = [](const std::optional<double>& v) { return v.value_or(kNaN); };
  const double n = static_cast<double>(runs.size());
  const double solved = static_cast<double>(
      std::count_if(steps.begin(), steps.end(), [](const auto& v) { return v.has_value(); }));
  const auto med = quantile_or_never(steps, 0.5), q1 = quantile_or_never(steps, 0.25),
             q3 = quantile_or_never(steps, 0.75);
  ExperimentTable summary{"summary",
                          "over seeds: solved within the budget, env steps to solve (median, "
                          "quartiles; NaN where the quantile falls on a seed that never "
                          "solved), runs whose last evaluation is >= 475 (and the kept "
                          "network's held-out one), median wall time",
                          {}};
  summary.table.header = {"seeds",       "solved",        "steps_median",
                          "steps_q1",    "steps_q3",      "last_at_least",
                          "last_median", "kept_at_least", "wall_median_s"};
  summary.table.rows.push_back(
      {n, solved, or_nan(med), or_nan(q1), or_nan(q3), count_at_least(last, kThreshold),
       median(last), o.keep_best ? count_at_least(kept, kThreshold) : kNaN, median(walls)});

  FindingBuilder f;
  f << f.num("solved", solved) << " of " << f.num("seeds", n)
    << " seeds reach a greedy mean of at least 475 (" << f.num("eval_episodes", b.eval_episodes)
    << " episodes) within " << f.num("env_steps", static_cast<double>(b.env_steps))
    << " environment steps";
  if (med)
    f << "; the median run gets there in " << f.num("steps_median", *med) << " env steps";
  else
    f << "; the median run never does";
  if (q1 && q3)
    f << " (quartiles " << f.num("steps_q1", *q1) << " and " << f.num("steps_q3", *q3) << ")";
  else if (q1)
    f << " (first quartile " << f.num("steps_q1", *q1) << ", the third never)";
  f << ". At the end " << f.num("last_at_least", count_at_least(last, kThreshold))
    << " runs' last evaluation is at least 475 (median " << f.num("last_median", median(last))
    << ")";
  if (o.keep_best)
    f << "; the best-evaluated network, scored on held-out episodes, is at least 475 in "
      << f.num("kept_at_least", count_at_least(kept, kThreshold)) << " runs";
  f << (o.keep_best ? ". A run that solves early can fall back later; the kept network, not "
                      "the last, is what the run deploys."
                    : ". A run that solves early can fall back later: the last evaluation, not "
                      "the first solve, is what a user who deploys the final network gets.");
  ExperimentResult r;
  r.tables = {per_seed, summary};
  r.findings = {f.done()};
  return r;
}

// The last network's evaluation beside the deployed (kept) network's
// held-out one: with keep_best (the default) the second is what a user gets.
Panel evaluations_panel() {
  Panel p = labelled_panel("last_eval", "greedy mean return at the end");
  p.series.front().title = "last network";
  Series kept = p.series.front();
  kept.y = "kept_final_eval";
  kept.title = "kept network, held-out episodes";
  p.series.push_back(kept);
  return p;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "muzero-seeds";
  s.family = "muzero";
  s.title =
      "Task 1: how reliably does the default MuZero configuration solve CartPole-v1? One run per "
      "seed (20; quick 2, tiny 1) to the full budget: solved count, env steps to solve (median, "
      "quartiles), the last evaluation, wall time.";
  s.questions = {"1.x"};
  s.params = budget_params();
  s.params.push_back({"reanalyse_search_rate",
                      "full reanalyse: stored positions searched again per env step (0: off)", 0,
                      muzero::kMaxReanalyseRate, false, false});
  s.params.push_back({"keep_best",
                      "1 (the default configuration's): keep the best-evaluated network and score "
                      "it on held-out episodes; 0: deploy the last",
                      0, 1, true, false});
  s.figures = {{"",
                "MuZero on CartPole-v1, one run per seed",
                {labelled_panel("steps_to_solve", "env steps to the first mean >= 475"),
                 evaluations_panel()}}};
  s.default_threads = kDefaultThreads;
  s.expected_seconds = kExpected;
  s.cells = cells;
  s.run_cell = run_cell;
  s.combine = combine;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
