#pragma once
/// \file
/// Prioritized sweeping (Sutton & Barto, section 8.4): real transitions enter
/// a priority queue keyed by the size of their Bellman error, and planning
/// works backwards from changed states through an incrementally kept index
/// of predecessors.

#include <cstdint>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/learned_model.hpp>
#include <lookahead/rl/tabular/q_table.hpp>

namespace lookahead::tabular {

/// The learned model prioritized sweeping plans with.
enum class SweepModel {
  /// Last seen (r, s'); sample backups with step alpha.
  Deterministic,
  /// Counts N(s, a, s'); expected backups over the learned distribution.
  Stochastic,
};

struct PrioritizedSweepingOptions {
  double alpha = 0.1;   ///< step size in (0, 1] (deterministic model)
  double gamma = 0.95;  ///< discount in [0, 1]
  /// The behaviour policy (default: epsilon-greedy, constant 0.1, random ties).
  ExplorationOptions exploration;
  int planning_steps = 5;  ///< n >= 1 queue pops with a backup per real step
  double theta = 1e-4;     ///< priority threshold >= 0: smaller errors are not queued
  /// Plan until the queue is empty after every real step instead of at most
  /// planning_steps backups (needs theta > 0, which makes the sweep finite:
  /// every backup shrinks the error it leaves by (1 - alpha) or gamma).
  bool run_to_empty = false;
  double initial_q = 0.0;  ///< initial Q (finite)
  SweepModel model = SweepModel::Deterministic;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// Prioritized sweeping. As in the book the real transition updates Q only
/// through the queue, so n must be at least 1 (its own backup comes first
/// whenever its error is the largest).
class PrioritizedSweepingAgent final : public TabularAgent {
 public:
  PrioritizedSweepingAgent(int num_states, int num_actions,
                           const PrioritizedSweepingOptions& options, std::uint64_t seed);

  std::string name() const override;
  int act(int s) override;
  void observe(const Experience& e) override;
  const QTable& q() const override { return q_; }
  std::int64_t value_updates() const override { return updates_; }
  std::int64_t changing_updates() const override { return changing_; }

  const PrioritizedSweepingOptions& options() const { return options_; }
  void end_episode() override { explorer_.end_episode(); }
  /// Live entries in the queue (stale duplicates excluded).
  std::size_t queued() const { return live_; }
  /// The (s, a) pairs (as s * num_actions + a) whose model leads to s.
  const std::vector<int>& predecessors(int s) const {
    return predecessors_[static_cast<std::size_t>(s)];
  }

 private:
  double target(int s, int a) const;  // model backup of (s, a) with the current Q
  void push(int pair);
  void backup(int pair);

  PrioritizedSweepingOptions options_;
  QTable q_;
  DeterministicModel det_model_;
  StochasticModel stoch_model_;
  std::vector<std::vector<int>> predecessors_;
  // Max-heap of (priority, pair). A pair is re-pushed when its priority rises;
  // queued_priority_ holds the priority of its one live entry (0: not queued),
  // so older entries are recognised as stale when popped.
  std::priority_queue<std::pair<double, int>> queue_;
  std::vector<double> queued_priority_;
  std::size_t live_ = 0;
  Explorer explorer_;
  Rng acting_rng_;
  std::int64_t updates_ = 0;
  std::int64_t changing_ = 0;
};

}  // namespace lookahead::tabular
