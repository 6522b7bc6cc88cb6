#pragma once
/// \file
/// Runs of the Dyna-Q task as `lookahead dyna` and the experiments make them:
/// an agent chosen by name, trained on a FrozenLake over several seeds (in
/// parallel, with results independent of the thread count), summarised as
/// medians, plus the experiments built from such runs.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/training.hpp>

namespace lookahead::rl {

struct DynaRunConfig {
  std::string map = "8x8";  ///< "4x4", "8x8" or a map file
  bool slippery = false;
  /// q, dyna, dyna-stoch (sample updates), dyna-stoch-expected, dyna-plus, ps, ps-stoch.
  std::string agent = "dyna";
  int planning = 10;  ///< n >= 0 (ps: >= 1)
  /// Planning budget over time (dyna agents only); nullopt = n fixed.
  std::optional<Schedule> planning_schedule;
  int episodes = 500;  ///< >= 1
  int seeds = 10;      ///< >= 1; seed i uses seed + i
  std::uint64_t seed = 0;
  std::string explore = "epsilon";  ///< an exploration_names() entry
  std::optional<double> epsilon;    ///< overrides the preset's (start) epsilon
  std::optional<double> temperature;
  std::optional<double> bonus;
  std::optional<double> initial_q;  ///< the Q baseline; overrides the preset's
  std::string shaping = "none";     ///< a shaping_names() entry
  /// Steps per episode: 0 = the registered limit (100 on 4x4, 200 on 8x8 and
  /// other maps), nullopt = none.
  std::optional<int> time_limit = 0;
  double alpha = 0.1;
  double gamma = 0.95;
  double kappa = 1e-3;  ///< dyna-plus bonus
  double theta = 1e-4;  ///< ps threshold
  int threads = 1;
  /// Throws Error naming the bad field (unknown names list the valid ones).
  void validate() const;
};

/// The agent names DynaRunConfig::agent accepts.
std::vector<std::string> dyna_agent_names();

struct DynaSummary {
  std::string agent;
  std::string map;
  bool slippery = false;
  int episodes = 0;
  int seeds = 0;
  std::optional<int> time_limit;
  /// Medians over seeds; a seed that never got there counts as +infinity, so
  /// the median is nullopt when more than half never did.
  std::optional<double> n1_median, n2_median, first_optimal_episode_median,
      updates_to_optimal_median;
  int n1_reached = 0;       ///< seeds that reached the goal at all
  int optimal_reached = 0;  ///< seeds whose greedy policy became optimal
  /// Exact success probability of the final greedy policy within the time limit.
  double final_success_probability_median = 0.0;
  double optimal_success_probability = 0.0;  ///< the best possible within the limit
  std::optional<int> shortest_path;          ///< non-slippery lakes: the optimum's length
  std::int64_t total_updates = 0;
  double updates_per_second = 0.0;  ///< all seeds' updates / their learning time
  double wall_seconds = 0.0;
  bool shaping_changes_task = false;
  std::string exploration_description;
};

struct DynaRun {
  DynaRunConfig config;
  std::vector<TrainingResult> results;  ///< one per seed, in seed order
  DynaSummary summary;
};

/// Trains config.seeds agents and summarises them. Throws Error for a bad config or map.
DynaRun run_dyna(const DynaRunConfig& config);

/// seed, episode, steps, return, success, updates, greedy_success, greedy_optimal.
CsvTable episodes_table(const DynaRun& run);

/// Median of values where nullopt counts as +infinity (nullopt if the median is).
std::optional<double> median_or_never(std::vector<std::optional<double>> values);
/// The q-quantile (q in [0, 1], linear interpolation) with nullopt as
/// +infinity; nullopt when it falls on or next to an infinite value.
std::optional<double> quantile_or_never(std::vector<std::optional<double>> values, double q);

struct DynaExperimentSettings {
  bool quick = false;
  int threads = 1;
  std::function<void(int, int)> progress;  ///< (done, total) after each run; may be empty
};

/// One experiment's tables: the first is written as <name>.csv, the others as
/// <name>-<suffix>.csv.
struct DynaExperiment {
  std::string name;
  std::string question;
  struct Table {
    std::string suffix;  ///< "" for the main table
    CsvTable table;
  };
  std::vector<Table> tables;
};

/// "dyna-planning", "dyna-maze", "dyna-ps-maze", "dyna-slippery", "dyna-improvements".
std::vector<std::string> dyna_experiment_names();
/// Runs one experiment by name (Error listing the valid ones otherwise).
///
/// dyna-planning: Dyna-Q with n in {0, 5, 10, 50} on the non-slippery 8x8
/// (epsilon 0.1, Q0 = 0: the homework's setting), 20 seeds x 1500 episodes
/// (quick: 5 x 600). Main table: per episode, the fraction of seeds that
/// reached the goal (moving average over 20 episodes) and the median greedy
/// success for each n; table "n": N1, N2, first optimal episode and updates to
/// optimal (median and quartiles) against n.
///
/// dyna-maze: Sutton & Barto Figure 8.2. Dyna-Q with n in {0, 5, 50} on the
/// 6x9 Dyna maze (alpha 0.1, gamma 0.95, epsilon 0.1, Q0 = 0, random ties),
/// 50 episodes, 30 runs (quick: 10). Main table: steps per episode (mean over
/// runs) and the fraction of runs whose greedy policy is the 14-step path;
/// table "n": per n, the first episode whose mean steps are within 25% of the
/// shortest path, the median first episode with a 14-step greedy policy, and
/// the mean steps of episode 2 and of the last 10 episodes.
///
/// dyna-ps-maze: Example 8.4. Dyna-Q and prioritized sweeping (both n = 5,
/// alpha 0.1 and 1, gamma 0.95, epsilon 0.1, theta 1e-4) on the Dyna maze
/// scaled by k = 1..5 (quick 1..3), 10 seeds (quick 3), each run (at most
/// 1000 episodes) until its greedy policy reaches the goal within 20% of the
/// shortest path; main table per (alpha, k): value updates until then (median
/// and quartiles) and the Dyna-Q / prioritized sweeping ratio of the medians.
///
/// dyna-slippery: the slippery 8x8 (200-step limit, gamma 0.99, n = 10,
/// epsilon 0.1) with the deterministic model (dyna), the stochastic model with
/// sample (dyna-stoch) and expected updates (dyna-stoch-expected), and
/// stochastic prioritized sweeping (ps-stoch), 2000 episodes x 10 seeds
/// (quick 300 x 3). Main table: the median exact greedy success per episode;
/// table "summary": per agent the final success (median, quartiles), updates
/// and wall time.
///
/// dyna-improvements: each improvement against plain Dyna-Q (n = 10, epsilon
/// 0.1, Q0 = 0) on the non-slippery 8x8, 1000 episodes x 20 seeds (quick
/// 300 x 5): a Q baseline, epsilon schedules, Boltzmann, the count bonus,
/// optimism, n over time, shaping and prioritized sweeping. One labelled row
/// per variant: N1, N2, first optimal episode, updates to optimal, optimal seeds.
DynaExperiment run_dyna_experiment(const std::string& name, const DynaExperimentSettings& s);

}  // namespace lookahead::rl
