#pragma once
// What the search experiments share: run seeds, statistics over seeds, tables
// and figure series, the CartPole and FrozenLake episodes several of them
// run, and the exact values of the non-slippery lake. In a namespace of the
// family's own, so that no helper meets another family's at link time.

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/lab/experiment.hpp>
#include <lookahead/rl/search/episode.hpp>

namespace lookahead::lab::search_common {

/// Run i's seed: distinct for every (base seed, i).
std::uint64_t run_seed(const ExperimentSettings& s, int i);

/// A sweep value as labels and findings print it ("0.25", "50").
std::string label_of(double v);

/// The setting `key` as a whole number, else `fallback`.
int int_number(const ExperimentSettings& s, const std::string& key, int fallback);

/// The index of `value` in `v` (within `tol`), or v.size().
std::size_t find_value(const std::vector<double>& v, double value, double tol = 1e-9);

/// NaN for no values.
double mean(const std::vector<double>& v);
/// The sample standard deviation; 0 for fewer than two values.
double stddev(const std::vector<double>& v);

/// A registered environment: "cartpole", or "frozenlake" with its map.
std::unique_ptr<Environment> make_env(const std::string& name, const std::string& map = "",
                                      bool slippery = false);

ExperimentTable make_table(std::string suffix, std::string caption,
                           std::vector<std::string> header);

/// Figure series: lines with points, points alone, and points per labelled
/// row (x is the row, ticks the table's labels).
Series lp(const std::string& x, const std::string& y, const std::string& title);
Series pts(const std::string& x, const std::string& y, const std::string& title);
Series labelled(const std::string& y, const std::string& title);

/// Closed-loop episodes over seeds.
struct EpisodeStats {
  double mean_return = 0.0;
  double std_return = 0.0;
  double mean_steps = 0.0;
  double success = 0.0;  ///< fraction of episodes with a positive return (FrozenLake)
  double mean_max_depth = 0.0;
  double std_steps = 0.0;
  int n = 0;  ///< episodes (seeds)
};

/// Evidence that row `candidate` of `values` (one mean per row, over `n`
/// seeds, standard errors `se`) is the best: its value minus the best other
/// row's (Predicts::Higher; Lower when `lower_is_better`), flagged at the
/// ceiling when both sit at `ceiling` (NaN: no ceiling). Rows holding NaN
/// take no part; with no other row the effect is NaN.
Evidence best_row_evidence(std::string name, std::string what, const std::vector<double>& values,
                           const std::vector<double>& se, std::size_t candidate, int n,
                           bool lower_is_better = false, double ceiling = std::nan(""));

/// The standard error of a success rate p over n episodes, √(p(1-p)/n).
double proportion_se(double p, int n);

using EpisodeRunner = std::function<search::EpisodeResult(std::uint64_t seed)>;

/// `seeds` episodes, episode i run by run(run_seed(s, offset + i)) with a
/// fresh search and model, in parallel over s.threads (written by index, so
/// the numbers do not depend on the thread count).
EpisodeStats episodes(const ExperimentSettings& s, int seeds, const EpisodeRunner& run, int offset);

/// UCT and pUCT on CartPole-v1 with random rollouts.
struct CartPoleSearch {
  int simulations = 100;
  double c = 20.0;
  int rollout_depth = 50;
  int rollouts_per_leaf = 1;
  int max_steps = 500;
};

search::EpisodeResult uct_cartpole(const CartPoleSearch& c, std::uint64_t seed);
/// pUCT with c1, no root noise, moves sampled at `temperature` (0: the most visited).
search::EpisodeResult puct_cartpole(const CartPoleSearch& c, double c1, double temperature,
                                    std::uint64_t seed);
/// UCT on the non-slippery lake `map` (rollouts of 30, γ = 0.95).
search::EpisodeResult uct_lake(const std::string& map, int simulations, double c,
                               std::uint64_t seed, int max_steps);

/// Exact values of a non-slippery FrozenLake: V* (value iteration), Q* per
/// action, and the uniform random policy's d-step value (what a depth-d
/// rollout estimates).
struct LakeTruth {
  std::vector<double> optimal;
  std::vector<double> random_rollout;
  std::vector<std::array<double, 4>> q;
};

LakeTruth lake_truth(const std::string& map, double gamma, int depth);

}  // namespace lookahead::lab::search_common
