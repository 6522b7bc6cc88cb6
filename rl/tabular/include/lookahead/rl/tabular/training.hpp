#pragma once
/// \file
/// The episode loop that trains a tabular agent on a discrete environment,
/// and the metrics of the Dyna-Q task: N1, N2, and the first episode whose
/// greedy policy is optimal, checked exactly against an oracle.

#include <cstdint>
#include <optional>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/rl/tabular/shaping.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>

namespace lookahead::tabular {

/// What one episode did. Episodes are numbered from 1.
struct EpisodeRecord {
  int episode = 0;
  int steps = 0;
  double episode_return = 0.0;  ///< sum of the environment's (true) rewards
  bool reached_goal = false;
  bool truncated = false;
  std::int64_t cumulative_updates = 0;           ///< agent.value_updates() after the episode
  std::int64_t cumulative_changing_updates = 0;  ///< agent.changing_updates() after it
  /// Exact success probability of the greedy policy (the agent's
  /// greedy_step_policy: stationary or per step) within the evaluation
  /// horizon after this episode (only with an oracle, else NaN).
  double greedy_success = 0.0;
  bool greedy_optimal = false;  ///< greedy_success within tolerance of the oracle's optimum
};

struct TrainOptions {
  int episodes = 100;      ///< >= 0
  std::uint64_t seed = 0;  ///< episode i is reset with a seed derived from (seed, i)
  /// Not owned; when set it must outlive the call. Gives the goal states and
  /// the exact optimality check after every episode.
  const TabularMdp* oracle = nullptr;
  /// Horizon of greedy_success: nullopt = no limit. On a deterministic lake a
  /// horizon equal to the shortest path makes "optimal" mean shortest.
  std::optional<int> eval_horizon;
  /// When set, greedy_optimal is checked within this horizon instead of
  /// eval_horizon (greedy_success stays within the time limit, "optimal" can
  /// mean shortest). The inner optional: nullopt = no limit.
  std::optional<std::optional<int>> optimality_horizon;
  /// Not owned: the reward the agent learns from. Records keep the true reward.
  const RewardShaping* shaping = nullptr;
  double optimality_tolerance = 1e-9;  ///< >= 0
  /// Stop after the first episode whose greedy policy is optimal (needs oracle).
  bool stop_when_optimal = false;
  /// Throws Error naming the bad field.
  void validate() const;
};

struct TrainingResult {
  std::vector<EpisodeRecord> episodes;
  std::optional<int> n1;  ///< episode of the first goal
  std::optional<int> n2;  ///< episodes after n1 until the second goal
  std::optional<int> first_optimal_episode;
  std::optional<std::int64_t> updates_to_optimal;           ///< cumulative updates at that episode
  std::optional<std::int64_t> changing_updates_to_optimal;  ///< of them, those that changed Q
  /// Cumulative updates (all, and changing) after the episode of the first
  /// goal: what came before it could only spread nothing but Q0.
  std::optional<std::int64_t> updates_at_first_goal, changing_updates_at_first_goal;
  double optimal_value = 0.0;  ///< the oracle's optimum (with an oracle)
  /// Wall time of the run without the oracle's evaluations (acting + learning
  /// + planning + the environment), for updates per second.
  double learning_seconds = 0.0;
};

/// Trains on `env`, whose observation(0) is the state index and whose actions
/// are 0..n-1 (FrozenLake, possibly inside TimeLimit). Without an oracle a goal
/// is a terminating step with positive reward. Throws Error for bad options.
TrainingResult train(TabularAgent& agent, Environment& env, const TrainOptions& options);

/// train() with only episodes and seed set.
TrainingResult train(TabularAgent& agent, Environment& env, int episodes, std::uint64_t seed);

}  // namespace lookahead::tabular
