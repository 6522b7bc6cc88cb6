// dyna-maze: Sutton & Barto Figure 8.2. Dyna-Q with n in {0, 5, 50} on the
// 6x9 Dyna maze (alpha 0.1, gamma 0.95, epsilon 0.1, Q0 = 0, random ties),
// 50 episodes (key episodes), 30 / 30 / 5 runs (full / quick / tiny). Main
// table: steps per episode (mean over runs) and the fraction of runs whose
// greedy policy is the 14-step path; table "n": per n, the first episode
// whose mean steps are within 25% of the shortest path, the median first
// episode with a 14-step greedy policy, and the mean steps of episodes 1, 2
// and of the last 10 episodes.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using dyna_common::nan_if_never;
using dyna_common::num_or_never;
using dyna_common::optional_of;

ExperimentResult run(const ExperimentSettings& s) {
  const std::vector<int> budgets{0, 5, 50};
  const std::vector<double> book{25, 5, 3};  // read off Figure 8.2
  const int runs = s.seeds_or(by_profile(s, 5, 30, 30));
  const int episodes = static_cast<int>(s.number("episodes", 50));
  const dyna_common::Maze maze = dyna_common::load_maze("dyna-maze");
  // "Near-optimal" as a number: mean steps within 25% of the shortest path
  // (epsilon 0.1 keeps even the optimal policy's mean near 16, not 14).
  const double near = 1.25 * maze.shortest;

  std::vector<std::vector<tabular::TrainingResult>> results(budgets.size());
  for (std::size_t k = 0; k < budgets.size(); ++k) {
    results[k].resize(static_cast<std::size_t>(runs));
    parallel_for(runs, s.threads, [&](int i) {
      const auto seed = s.seed + static_cast<std::uint64_t>(i);
      tabular::DynaQAgent agent(maze.mdp.num_states(), maze.mdp.num_actions(),
                                dyna_common::textbook_dyna(budgets[k], 0.1), seed);
      results[k][static_cast<std::size_t>(i)] =
          dyna_common::train_on_maze(maze, agent, episodes, seed, false);
    });
    s.report_progress(static_cast<int>(k + 1), static_cast<int>(budgets.size()));
  }

  CsvTable curves;
  curves.header = {"episode"};
  for (const int n : budgets) curves.header.push_back("steps_n" + std::to_string(n));
  for (const int n : budgets) curves.header.push_back("optimal_fraction_n" + std::to_string(n));
  std::vector<std::vector<double>> mean_steps(budgets.size());
  for (int ep = 0; ep < episodes; ++ep) {
    std::vector<double> row{double(ep + 1)};
    std::vector<double> optimal;
    for (std::size_t k = 0; k < budgets.size(); ++k) {
      double steps = 0.0;
      double opt = 0.0;
      for (const auto& r : results[k]) {
        steps += r.episodes[std::size_t(ep)].steps;
        opt += r.episodes[std::size_t(ep)].greedy_optimal ? 1.0 : 0.0;
      }
      mean_steps[k].push_back(steps / runs);
      row.push_back(steps / runs);
      optimal.push_back(opt / runs);
    }
    row.insert(row.end(), optimal.begin(), optimal.end());
    curves.rows.push_back(std::move(row));
  }
  CsvTable per_n;
  per_n.header = {"n",
                  "near_optimal_episode",
                  "book_near_optimal_episode",
                  "first_optimal_median",
                  "first_optimal_q1",
                  "first_optimal_q3",
                  "steps_episode_1",
                  "steps_episode_2",
                  "steps_last_10_mean"};
  std::vector<double> near_ep(budgets.size());
  for (std::size_t k = 0; k < budgets.size(); ++k) {
    // The first episode whose mean steps are near-optimal.
    int first_near = -1;
    for (int ep = 0; ep < episodes && first_near < 0; ++ep)
      if (mean_steps[k][std::size_t(ep)] <= near) first_near = ep + 1;
    near_ep[k] = first_near > 0 ? double(first_near) : std::nan("");
    std::vector<std::optional<double>> opt;
    for (const auto& r : results[k]) opt.push_back(dyna_common::as_double(r.first_optimal_episode));
    double tail = 0.0;
    for (int ep = episodes - 10; ep < episodes; ++ep) tail += mean_steps[k][std::size_t(ep)];
    per_n.rows.push_back({double(budgets[k]), near_ep[k], book[k],
                          nan_if_never(tabular::median_or_never(opt)),
                          nan_if_never(tabular::quantile_or_never(opt, 0.25)),
                          nan_if_never(tabular::quantile_or_never(opt, 0.75)), mean_steps[k][0],
                          mean_steps[k][1], tail / 10.0});
  }

  ExperimentResult e;
  {
    FindingBuilder f;
    f << "Mean steps per episode are within 25% of the 14-step path from episode "
      << num_or_never(f, "near_optimal_n0", optional_of(near_ep[0])) << " (n = 0), "
      << num_or_never(f, "near_optimal_n5", optional_of(near_ep[1])) << " (n = 5) and "
      << num_or_never(f, "near_optimal_n50", optional_of(near_ep[2]))
      << " (n = 50); the book reads about 25, 5 and 3 off Figure 8.2.";
    // Read off a figure: a tie within a factor 2 (plus 2 episodes), on
    // ln((episode + 2) / (book + 2)). The first episode of a mean curve has
    // no per-run spread here: the tolerance is the whole uncertainty.
    for (std::size_t k = 0; k < budgets.size(); ++k) {
      const std::string n = std::to_string(budgets[k]);
      f.add({.name = "log_ratio_near_n" + n,
             .what = (k == 0 ? "ln((episode + 2) / (book's + 2)) at n = " : "at n = ") + n,
             .effect = std::log((near_ep[k] + 2) / (book[k] + 2)),
             .tolerance = std::log(2.0),
             .n = runs,
             .predicts = Evidence::Predicts::Same});
    }
    e.findings.push_back(f.judged("maze-figure-8-2"));
  }
  {
    FindingBuilder f;
    f << "The first episode takes " << f.num("steps_ep1_n0", mean_steps[0][0])
      << " steps for n = 0 and " << f.num("steps_ep1_n50", mean_steps[2][0])
      << " for n = 50 (Q is 0 until the first goal and acting has its own random stream); the "
      << "second takes " << f.num("steps_ep2_n0", mean_steps[0][1]) << " against "
      << f.num("steps_ep2_n50", mean_steps[2][1]) << ", a factor "
      << f.num("episode2_ratio", mean_steps[0][1] / mean_steps[2][1]) << " where n + 1 = 51.";
    // ln(ratio) against ln 51, a tie within a factor 2; the error of each
    // mean from the runs' spread of episode 2.
    const auto rel_se = [&](std::size_t k) {
      std::vector<double> v;
      for (const auto& r : results[k]) v.push_back(r.episodes[1].steps);
      return standard_error(v) / mean_steps[k][1];
    };
    f.add({.name = "log_ratio_vs_51",
           .what = "ln(episode-2 ratio / 51)",
           .effect = std::log(mean_steps[0][1] / mean_steps[2][1] / 51.0),
           .standard_error = std::hypot(rel_se(0), rel_se(2)),
           .tolerance = std::log(2.0),
           .n = runs,
           .predicts = Evidence::Predicts::Same});
    e.findings.push_back(f.judged("dyna-n-plus-1"));
  }
  e.tables.push_back({"",
                      "per episode: mean steps and the fraction of runs with a 14-step policy "
                      "(mean over " +
                          std::to_string(runs) + " runs)",
                      std::move(curves)});
  e.tables.push_back(
      {"n", "per n: first near-optimal episode (ours and the book's), steps", std::move(per_n)});
  return e;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "dyna-maze";
  s.family = "dyna";
  s.title =
      "Sutton & Barto Figure 8.2: steps per episode of Dyna-Q with n = 0, 5, 50 planning steps on "
      "the 6x9 Dyna maze (alpha 0.1, gamma 0.95, epsilon 0.1, Q0 = 0), mean over 30 runs (tiny "
      "5). The book: near-optimal (14 steps) after about 25 episodes for n = 0, 5 for n = 5 and 3 "
      "for n = 50.";
  s.questions = {"2.1"};
  s.params = {{"episodes", "episodes per run (Figure 8.2 shows 50)", 12, 100000, true, false}};
  using dyna_common::series;
  s.figures = {
      {"",
       "Dyna maze (Sutton & Barto Figure 8.2): Dyna-Q, mean over runs",
       {{"episode", "steps per episode", {series("episode", "steps_n*", "n = {}")}, false, true},
        {"episode",
         "runs with a 14-step greedy policy",
         {series("episode", "optimal_fraction_n*", "n = {}", Series::Style::Lines)}}}},
      {"n",
       "Dyna maze: first near-optimal episode against n (ours and the book's)",
       {{"planning steps n",
         "episode",
         {series("n", "near_optimal_episode", "mean steps within 25% of 14 (ours)"),
          series("n", "book_near_optimal_episode", "near-optimal (book)"),
          series("n", "first_optimal_median", "first 14-step greedy policy (median)")}}}}};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
