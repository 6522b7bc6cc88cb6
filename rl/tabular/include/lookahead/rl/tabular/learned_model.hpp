#pragma once
/// \file
/// Models an agent learns from its own transitions: the deterministic
/// last-seen model of tabular Dyna-Q, and a count-based stochastic model.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/solvers/tabular_dp.hpp>

namespace lookahead::tabular {

/// Model(s, a) = the last observed (r, s', terminated). Also keeps the list of
/// observed pairs so planning can sample them uniformly in O(1).
class DeterministicModel {
 public:
  struct Entry {
    double reward = 0.0;
    int next_state = 0;
    bool terminated = false;
  };

  DeterministicModel(int num_states, int num_actions);

  /// Records e; returns the previous next state of (s, a), or -1 if (s, a) was new.
  int update(const Experience& e);
  bool known(int s, int a) const { return known_[index(s, a)]; }
  /// The entry of a known pair (unchecked).
  const Entry& at(int s, int a) const { return entries_[index(s, a)]; }
  /// Number of distinct observed (s, a).
  std::size_t size() const { return observed_.size(); }
  /// A uniformly chosen observed pair as s * num_actions + a (size() > 0).
  int sample_pair(Rng& rng) const;
  int num_actions() const { return num_actions_; }

 private:
  std::size_t index(int s, int a) const { return static_cast<std::size_t>(s * num_actions_ + a); }
  int num_actions_;
  std::vector<Entry> entries_;
  std::vector<bool> known_;
  std::vector<int> observed_;
};

/// Counts N(s, a, s') and the mean reward of each (s, a, s'), from which a
/// maximum-likelihood distribution p(s' | s, a) = N(s, a, s') / N(s, a).
class StochasticModel {
 public:
  struct Successor {
    int next_state = 0;
    std::int64_t count = 0;
    double mean_reward = 0.0;
    /// Whether the last transition into next_state terminated (on FrozenLake
    /// termination is a function of s', so it never changes).
    bool terminated = false;
  };

  StochasticModel(int num_states, int num_actions);

  /// Records e; returns true when (s, a, s') was seen for the first time.
  bool update(const Experience& e);
  std::int64_t count(int s, int a) const { return totals_[index(s, a)]; }
  bool known(int s, int a) const { return count(s, a) > 0; }
  /// The successors of (s, a) seen so far, in order of first appearance.
  const std::vector<Successor>& successors(int s, int a) const { return succ_[index(s, a)]; }
  std::size_t size() const { return observed_.size(); }
  /// A uniformly chosen observed pair as s * num_actions + a (size() > 0).
  int sample_pair(Rng& rng) const;
  /// A successor of a known (s, a) drawn with probability N(s,a,s') / N(s,a).
  const Successor& sample_successor(int s, int a, Rng& rng) const;
  int num_actions() const { return num_actions_; }
  int num_states() const { return num_states_; }
  /// The maximum-likelihood model for the planner: p = N(s, a, s') / N(s, a)
  /// with the mean rewards, successors in order of first appearance; a pair
  /// seen fewer than `min_visits` (>= 1, else Error) times has no outcomes
  /// (unknown).
  TabularModel to_tabular_model(std::int64_t min_visits = 1) const;

 private:
  std::size_t index(int s, int a) const { return static_cast<std::size_t>(s * num_actions_ + a); }
  int num_states_;
  int num_actions_;
  std::vector<std::vector<Successor>> succ_;
  std::vector<std::int64_t> totals_;
  std::vector<int> observed_;
};

}  // namespace lookahead::tabular
