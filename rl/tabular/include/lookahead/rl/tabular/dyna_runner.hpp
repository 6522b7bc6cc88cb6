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
#include <lookahead/dynamics/experiment.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/training.hpp>

namespace lookahead::rl {

struct DynaRunConfig {
  std::string map = "8x8";  ///< "4x4", "8x8" or a map file
  /// A Sutton & Barto maze by make_maze's name (dyna-maze, blocking-maze,
  /// shortcut-maze, dyna-maze-k<k>) instead of a lake when not empty: no time
  /// limit unless one is given, "optimal" = the shortest path of the first
  /// layout (a wall change is not seen by the oracle).
  std::string maze;
  bool slippery = false;
  /// q, dyna, dyna-stoch (sample updates), dyna-stoch-expected, dyna-plus, ps, ps-stoch.
  std::string agent = "dyna";
  int planning = 10;  ///< n >= 0 (ps: >= 1)
  /// Planning budget over time (dyna agents only); nullopt = n fixed.
  std::optional<Schedule> planning_schedule;
  /// Planning budget by model confidence (dyna agents only; exclusive with
  /// planning_schedule); nullopt = not used.
  std::optional<ConfidencePlanning> planning_confidence;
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
  double kappa = 1e-3;        ///< dyna-plus bonus
  double theta = 1e-4;        ///< ps threshold
  bool run_to_empty = false;  ///< ps: sweep until the queue is empty every real step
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

/// "dyna-planning", "dyna-maze", "dyna-ps-maze", "dyna-slippery",
/// "dyna-improvements", "dyna-changing-maze".
std::vector<std::string> dyna_experiment_names();
/// The settings each experiment lets a config override (ExperimentSettings::params):
/// dyna-planning: planning (the n sweep, 0..1000), episodes; dyna-slippery and
/// dyna-improvements: planning (one n, 1..1000), episodes. The maze
/// experiments have none. Error for an unknown name, listing the valid ones.
std::vector<ExperimentParam> dyna_experiment_params(const std::string& name);

/// Runs one experiment by name (Error listing the valid ones otherwise; Error
/// for invalid settings, naming "<experiment>.<key>" for a bad parameter). Sizes below are full /
/// quick / tiny; settings.seeds > 0 replaces the seed count, run i uses seed settings.seed + i.
/// Each result has captioned tables and 2 to 5 findings generated from the measured numbers, with
/// verdicts on the homework's claims (Task 2).
///
/// dyna-planning: Dyna-Q with n in {0, 5, 10, 50} (key planning) on the
/// non-slippery 8x8 (epsilon 0.1, Q0 = 0: the homework's setting), seeds x
/// episodes (key episodes) 20 x 1500 / 10 x 1200 / 5 x 1000. A sweep without
/// some of 0, 5, 10, 50 quotes its own smallest, second and largest n, and
/// the textbook's 80% claim only for the n it names that were run. Main table: per episode, the
/// fraction of seeds that reached the goal (moving average over 20 episodes) and the mean greedy
/// success for each n; table "n": N1, N2, first optimal episode, updates to
/// optimal (median and quartiles), episodes to 80% success, cost per step.
///
/// dyna-maze: Sutton & Barto Figure 8.2. Dyna-Q with n in {0, 5, 50} on the
/// 6x9 Dyna maze (alpha 0.1, gamma 0.95, epsilon 0.1, Q0 = 0, random ties),
/// 50 episodes, 30 / 30 / 5 runs. Main table: steps per episode (mean over
/// runs) and the fraction of runs whose greedy policy is the 14-step path;
/// table "n": per n, the first episode whose mean steps are within 25% of the
/// shortest path, the median first episode with a 14-step greedy policy, and
/// the mean steps of episodes 1, 2 and of the last 10 episodes.
///
/// dyna-ps-maze: Example 8.4. Dyna-Q and prioritized sweeping (both n = 5,
/// alpha 0.1, 0.5 and 1, gamma 0.95, epsilon 0.1, theta 1e-4) on the Dyna maze
/// scaled by k = 1..5 / 1..3 / 1..2, 10 / 5 / 2 seeds, each run (at most 1000
/// episodes) until its greedy policy reaches the goal within 20% of the
/// shortest path; main table per (alpha, k): value updates and real steps
/// until then, the Dyna-Q / prioritized sweeping ratio of the medians, and
/// the share of its budget prioritized sweeping used.
///
/// dyna-slippery: the slippery 8x8 (200-step limit, gamma 0.99, n = 10
/// (key planning), epsilon 0.1) with the deterministic model (dyna), the count model with
/// sample (dyna-stoch) and expected updates (dyna-stoch-expected),
/// stochastic prioritized sweeping (ps-stoch), n by model confidence
/// (dyna-confidence) and the tuned agent (expected updates, gamma 0.995, Q0
/// 0.5, n 50), episodes x seeds 2000 x 10 / 2000 x 5 / 300 x 2. Main table:
/// the median exact greedy success per episode; table "summary": per agent
/// the final success (median, quartiles), updates and wall time; table
/// "gamma": the exact optimal policy's success per discount.
///
/// dyna-improvements: each improvement against plain Dyna-Q (n = 10 (key
/// planning), epsilon 0.1, Q0 = 0) on the non-slippery 8x8, 1000 episodes x 20 / 1000 x 20 / 800
/// x 5: a Q baseline, epsilon schedules, Boltzmann, the count bonus, optimism,
/// n over time (by episode and by model confidence), shaping and prioritized
/// sweeping. One labelled row per variant: N1, N2, first optimal episode,
/// updates to optimal, optimal seeds.
///
/// dyna-changing-maze: Sutton & Barto Figures 8.4 and 8.5. Dyna-Q against
/// Dyna-Q+ (kappa 1e-3, alpha 1) on the blocking maze (3000 steps, n = 10)
/// and the shortcut maze (6000 steps, n = 50), 20 / 10 / 3 runs. Tables ""
/// (blocking) and "shortcut": mean cumulative reward every 20 steps; table
/// "summary": rewards before and after the change and the runs that took the
/// new shortest path.
ExperimentResult run_dyna_experiment(const std::string& name, const ExperimentSettings& s);

}  // namespace lookahead::rl
