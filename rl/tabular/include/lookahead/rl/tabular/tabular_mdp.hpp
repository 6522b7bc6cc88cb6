#pragma once
/// \file
/// A finite MDP held as a table, and the exact oracles the learning agents
/// are measured against: value iteration, finite-horizon dynamic programming
/// of the success probability, and exact evaluation of a deterministic policy,
/// stationary or time-dependent. The dynamic programming is solvers'
/// `TabularDp` (tabular_dp.hpp) on the MDP's `TabularModel`.

#include <cstdint>
#include <optional>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/solvers/tabular_dp.hpp>

namespace lookahead::tabular {

/// One outcome of taking an action: (prob, next, reward, terminated).
using MdpOutcome = TabularOutcome;

/// An immutable finite MDP: P[s][a] is a list of outcomes whose probabilities
/// sum to 1. "Success" means a terminating transition into a goal state.
class TabularMdp {
 public:
  /// `table` is indexed s * num_actions + a. Validated: sizes, states in
  /// range, probabilities in [0, 1] summing to 1 within 1e-9, finite rewards,
  /// start in range; throws Error naming the entry.
  TabularMdp(int num_states, int num_actions, std::vector<std::vector<MdpOutcome>> table,
             std::vector<bool> goal_states, int start_state);

  /// The P table of a FrozenLake environment; goals are its G cells.
  static TabularMdp from_frozen_lake(const FrozenLakeEnv& env);
  /// The MDP of a deterministic environment whose observation and set_state
  /// are a state index in [0, num_states) and whose actions are Discrete(n),
  /// enumerated by set_state and one step from every (s, a), each on its own
  /// clone (so the environment itself, and its clocks, are untouched: a maze
  /// gives the walls it has now). The start is the state after reset(0); goals
  /// are the states entered by a terminating step with positive reward.
  /// Throws Error for a non-discrete action space, a state out of range, or a
  /// step that differs under another reset seed (not deterministic).
  static TabularMdp from_environment(const Environment& env, int num_states);

  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  int start_state() const { return start_; }
  bool is_goal(int s) const { return goal_[static_cast<std::size_t>(s)]; }
  /// P[s][a]; s and a are not range-checked (hot path of every oracle).
  const std::vector<MdpOutcome>& outcomes(int s, int a) const { return model_.outcomes(s, a); }
  /// True for an outcome that ends the episode in a goal state.
  bool is_success(const MdpOutcome& o) const { return o.terminated && is_goal(o.next_state); }
  /// The P table with its rewards, as the planner sees it.
  const TabularModel& model() const { return model_; }
  /// The P table with reward 1 on a success and 0 otherwise: its undiscounted
  /// value is the success probability, whatever the reward schedule.
  const TabularModel& success_model() const { return success_; }

 private:
  int num_states_;
  int num_actions_;
  TabularModel model_;
  std::vector<bool> goal_;
  int start_;
  TabularModel success_;
};

/// Why an iterative oracle stopped (Converged or MaxIterations).
using OracleStatus = SolveStatus;

struct ValueIterationOptions {
  double gamma = 1.0;            ///< discount in [0, 1]
  double tolerance = 1e-12;      ///< stop when the largest change of V is below this (> 0)
  int max_iterations = 1000000;  ///< > 0
  /// Throws Error naming the bad field.
  void validate() const;
};

/// V*, Q* and the greedy policy (ties to the lowest action index).
struct ValueIterationResult {
  std::vector<double> V;  ///< per state
  std::vector<double> Q;  ///< s * num_actions + a
  std::vector<int> policy;
  int iterations = 0;
  OracleStatus status = OracleStatus::MaxIterations;
};

/// Value iteration on the MDP's rewards: Q(s,a) = sum p (r + gamma V(s') [not terminated]).
/// With gamma = 1 on FrozenLake's 0/1 rewards V is the optimal success
/// probability without a time limit (iteration from 0 converges upward).
ValueIterationResult value_iteration(const TabularMdp& mdp, const ValueIterationOptions& options);

/// Optimal success probability within a horizon and the time-dependent policy.
struct FiniteHorizonResult {
  int horizon = 0;
  /// value[h][s]: best probability of a success within h steps from s, h = 0..horizon.
  std::vector<std::vector<double>> value;
  /// policy[h][s] for h = 1..horizon (policy[0] is empty): the first action
  /// with h steps to go, ties to the lowest index.
  std::vector<std::vector<int>> policy;
  double start_value = 0.0;  ///< value[horizon][start state]
};

/// Undiscounted success-probability DP over h = 0..horizon steps (horizon >= 0,
/// else Error).
FiniteHorizonResult finite_horizon_success(const TabularMdp& mdp, int horizon);

/// The optimal success probability from the start state within `horizon`
/// steps, or without a limit when horizon is nullopt (value iteration, gamma 1).
double optimal_success_probability(const TabularMdp& mdp, std::optional<int> horizon);

/// Exact probability that the deterministic stationary `policy` (one action
/// per state) reaches a goal from the start state within `horizon` steps, or
/// without a limit when horizon is nullopt (iterated to a 1e-13 change).
/// Throws Error for a wrong size or an action out of range.
double policy_success_probability(const TabularMdp& mdp, const std::vector<int>& policy,
                                  std::optional<int> horizon);

/// The same for a time-dependent policy: step_policy[t][s] is the action at
/// step t of the episode, steps past the end use the last entry (see
/// StepPolicy). Without a limit the last entry is evaluated to a 1e-13 change
/// and the earlier steps backwards from it. Throws Error for an empty policy,
/// a stage of the wrong size or an action out of range.
double step_policy_success_probability(const TabularMdp& mdp, const StepPolicy& step_policy,
                                       std::optional<int> horizon);

/// The fewest steps with a positive success probability from the start state
/// (the shortest path on a non-slippery lake), or nullopt when no goal is
/// reachable within `max_steps`.
std::optional<int> shortest_success_steps(const TabularMdp& mdp, int max_steps);

}  // namespace lookahead::tabular
