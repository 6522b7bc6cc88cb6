#pragma once
/// \file
/// The face every tabular agent shows to the training loop: act, observe a
/// real transition (learn and plan), and expose its Q table and update count.

#include <cstdint>
#include <string>
#include <vector>

#include <lookahead/rl/tabular/q_table.hpp>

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
  /// Greedy policy with ties to the lowest index (deterministic, for evaluation).
  std::vector<int> greedy_policy() const { return q().greedy_policy(); }
};

}  // namespace lookahead::tabular
