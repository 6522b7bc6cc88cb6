#pragma once
/// \file
/// The action-value table every tabular agent learns, and epsilon-greedy
/// action selection with the tie-breaking rule made explicit.

#include <cstddef>
#include <string>
#include <vector>

#include <lookahead/dynamics/random.hpp>

namespace lookahead::tabular {

/// Q(s, a) for num_states x num_actions, stored row by row.
class QTable {
 public:
  /// Every entry starts at `initial_value` (> 0 gives optimistic exploration).
  /// Throws Error for non-positive sizes or a non-finite initial value.
  QTable(int num_states, int num_actions, double initial_value = 0.0);

  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  double operator()(int s, int a) const { return q_[index(s, a)]; }
  double& operator()(int s, int a) { return q_[index(s, a)]; }
  /// max_a Q(s, a).
  double max(int s) const;
  /// The lowest action index among the maximisers: deterministic, for policy
  /// extraction and for the "first index" tie-breaking rule.
  int argmax_first(int s) const;
  /// A maximiser chosen uniformly among exact ties with `rng`.
  int argmax_random(int s, Rng& rng) const;
  /// argmax_first for every state.
  std::vector<int> greedy_policy() const;
  /// The entries row by row (Q(s, a) at s * num_actions + a), for views that
  /// do not copy (the Python package's numpy array).
  const double* data() const { return q_.data(); }

 private:
  std::size_t index(int s, int a) const {
    return static_cast<std::size_t>(s) * static_cast<std::size_t>(num_actions_) +
           static_cast<std::size_t>(a);
  }
  int num_states_;
  int num_actions_;
  std::vector<double> q_;
};

/// How argmax ties are broken when acting greedily.
enum class TieBreak {
  /// Uniformly among the maximisers. Needed with Q all equal: the first-index
  /// rule then repeats one action forever (LEFT on FrozenLake).
  Random,
  /// The lowest index (numpy's argmax), kept to show why it fails.
  First,
};

/// "random" or "first".
std::string to_string(TieBreak tie_break);
/// Parses "random" or "first"; throws Error naming the value otherwise.
TieBreak tie_break_from_string(const std::string& name);

/// With probability epsilon a uniform action, otherwise a greedy one with
/// `tie_break`; all draws come from `rng`.
int epsilon_greedy(const QTable& q, int s, double epsilon, TieBreak tie_break, Rng& rng);

}  // namespace lookahead::tabular
