#pragma once
/// \file
/// Runs of the Dyna-Q task as `lookahead dyna` makes them: an agent chosen
/// by name, trained on a FrozenLake over several seeds (in parallel, with
/// results independent of the thread count), summarised as medians.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/statistics.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/shaping.hpp>
#include <lookahead/rl/tabular/training.hpp>

namespace lookahead::tabular {

/// The agents run_dyna trains.
enum class DynaAgent {
  QLearning,                      ///< "q": no planning
  Dyna,                           ///< "dyna": Dyna-Q, deterministic model
  DynaStochastic,                 ///< "dyna-stoch": a count model, sample updates
  DynaStochasticExpected,         ///< "dyna-stoch-expected": a count model, expected updates
  DynaPlus,                       ///< "dyna-plus": Dyna-Q+ with bonus kappa
  PrioritizedSweeping,            ///< "ps": prioritized sweeping, deterministic model
  PrioritizedSweepingStochastic,  ///< "ps-stoch": prioritized sweeping, count model
  /// "time-aware": a count model planned over (state, steps left) after each
  /// episode (time_aware.hpp); needs a time limit, ignores n, alpha, gamma.
  TimeAware,
};
/// "q", "dyna", "dyna-stoch", "dyna-stoch-expected", "dyna-plus", "ps", "ps-stoch" or
/// "time-aware".
std::string to_string(DynaAgent agent);
/// The names of to_string (dyna_agent_names()); otherwise throws Error
/// "unknown <field> '<text>' (valid: q, dyna, ...)".
DynaAgent parse_dyna_agent(const std::string& text, const std::string& field);
/// The names parse_dyna_agent accepts, in the order of the help text.
std::vector<std::string> dyna_agent_names();

struct DynaRunConfig {
  std::string map = "8x8";  ///< "4x4", "8x8" or a map file
  /// A Sutton & Barto maze by make_maze's name (dyna-maze, blocking-maze,
  /// shortcut-maze, dyna-maze-k<k>) instead of a lake when not empty: no time
  /// limit unless one is given, "optimal" = the shortest path of the first
  /// layout (a wall change is not seen by the oracle).
  std::string maze;
  bool slippery = false;
  DynaAgent agent = DynaAgent::Dyna;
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
  ShapingKind shaping = ShapingKind::None;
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

struct DynaSummary {
  DynaAgent agent = DynaAgent::Dyna;
  std::string map;
  bool slippery = false;
  int episodes = 0;
  int seeds = 0;
  std::optional<int> time_limit;
  /// Medians over seeds; a seed that never got there counts as +infinity, so
  /// the median is nullopt when more than half never did.
  std::optional<double> n1_median, n2_median, first_optimal_episode_median,
      updates_to_optimal_median;
  /// Of the updates to optimal, those that changed a value; and both counted
  /// from the end of the first goal's episode (before it a backup can only
  /// spread Q0), so that agents that plan differently compare fairly.
  std::optional<double> changing_updates_to_optimal_median, updates_after_first_goal_median,
      changing_updates_after_first_goal_median;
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
  /// The trained agents (their Q tables, greedy policies), one per seed in
  /// seed order, as they were after the last episode.
  std::vector<std::shared_ptr<const TabularAgent>> agents;
  DynaSummary summary;
};

/// Trains config.seeds agents and summarises them. Throws Error for a bad config or map.
DynaRun run_dyna(const DynaRunConfig& config);

/// One number of a summary, by the name `lookahead dyna --json` and the
/// Python package give it: nullopt for "never" or "none", `whole` for a count.
struct SummaryNumber {
  std::string name;
  std::optional<double> value;
  bool whole = false;
};
/// Every number of `s` (the medians, the oracle's optimum, the counts, the
/// speed): what the program's JSON and the Python dict report alike.
std::vector<SummaryNumber> summary_numbers(const DynaSummary& s);

/// seed, episode, steps, return, success, updates, greedy_success, greedy_optimal.
CsvTable episodes_table(const DynaRun& run);

/// The order statistics with "never" (nullopt) as +infinity live in
/// dynamics/statistics.hpp.
using lookahead::median_or_never;
using lookahead::quantile_or_never;

}  // namespace lookahead::tabular
