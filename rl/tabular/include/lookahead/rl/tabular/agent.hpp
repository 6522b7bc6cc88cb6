#pragma once
/// \file
/// The face every tabular agent shows to the training loop: act, observe a
/// real transition (learn and plan), and expose its Q table, its greedy
/// policy (stationary or per step) and update count.

#include <cstdint>
#include <string>
#include <vector>

#include <lookahead/rl/tabular/q_table.hpp>
#include <lookahead/solvers/tabular_dp.hpp>

namespace lookahead::tabular {

/// One real transition as the agent sees it. `terminated` is the task's end
/// (no bootstrap); a time-limit truncation is not a termination.
struct Experience {
  int state = 0;
  int action = 0;
  double reward = 0.0;
  int next_state = 0;
  bool terminated = false;
};

/// A learning agent on a finite state and action set.
class TabularAgent {
 public:
  virtual ~TabularAgent() = default;
  /// Short name for logs and summaries ("q", "dyna", "ps", ...).
  virtual std::string name() const = 0;
  /// The behaviour policy's action in state s (uses the agent's acting stream).
  virtual int act(int s) = 0;
  /// Learns from one real transition, then plans with the learned model.
  virtual void observe(const Experience& e) = 0;
  /// Called by the training loop after each episode (hook for schedules).
  virtual void end_episode() {}
  virtual const QTable& q() const = 0;
  /// Value updates so far, real and planned (each Q(s, a) backup counts one).
  virtual std::int64_t value_updates() const = 0;
  /// Of value_updates, the backups that changed the value they wrote: with
  /// Q = 0 and no reward seen yet, a backup of 0 onto 0 changes nothing.
  virtual std::int64_t changing_updates() const = 0;
  /// Greedy policy with ties to the lowest index (deterministic, for evaluation).
  std::vector<int> greedy_policy() const { return q().greedy_policy(); }
  /// The greedy policy per step of an episode (StepPolicy: entry t is the
  /// policy at step t, the last entry beyond), for agents that know the steps
  /// left; the default is the stationary greedy_policy() as a list of one.
  virtual StepPolicy greedy_step_policy() const { return {greedy_policy()}; }
};

}  // namespace lookahead::tabular
