#include <lookahead/rl/tabular/q_table.hpp>

#include <cmath>
#include <cstdint>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::tabular {

QTable::QTable(int num_states, int num_actions, double initial_value)
    : num_states_(num_states), num_actions_(num_actions) {
  if (num_states <= 0) throw make_error("QTable: num_states = ", num_states, " must be > 0");
  if (num_actions <= 0) throw make_error("QTable: num_actions = ", num_actions, " must be > 0");
  if (!std::isfinite(initial_value)) {
    throw make_error("QTable: initial_value = ", initial_value, " must be finite");
  }
  q_.assign(static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions),
            initial_value);
}

double QTable::max(int s) const {
  double best = q_[index(s, 0)];
  for (int a = 1; a < num_actions_; ++a) {
    const double v = q_[index(s, a)];
    if (v > best) best = v;
  }
  return best;
}

int QTable::argmax_first(int s) const {
  int best = 0;
  for (int a = 1; a < num_actions_; ++a) {
    if (q_[index(s, a)] > q_[index(s, best)]) best = a;
  }
  return best;
}

int QTable::argmax_random(int s, Rng& rng) const {
  // One pass with reservoir sampling over the ties: uniform without a buffer.
  int best = 0;
  int ties = 1;
  double best_value = q_[index(s, 0)];
  for (int a = 1; a < num_actions_; ++a) {
    const double v = q_[index(s, a)];
    if (v > best_value) {
      best = a;
      best_value = v;
      ties = 1;
    } else if (v == best_value) {
      ++ties;
      if (rng.below(static_cast<std::uint64_t>(ties)) == 0) best = a;
    }
  }
  return best;
}

std::vector<int> QTable::greedy_policy() const {
  std::vector<int> policy(static_cast<std::size_t>(num_states_));
  for (int s = 0; s < num_states_; ++s) policy[static_cast<std::size_t>(s)] = argmax_first(s);
  return policy;
}

std::string to_string(TieBreak tie_break) {
  return tie_break == TieBreak::Random ? "random" : "first";
}

TieBreak tie_break_from_string(const std::string& name) {
  if (name == "random") return TieBreak::Random;
  if (name == "first") return TieBreak::First;
  throw make_error("unknown tie_break '", name, "' (valid: random, first)");
}

int epsilon_greedy(const QTable& q, int s, double epsilon, TieBreak tie_break, Rng& rng) {
  // Draw only when epsilon is inside (0, 1) so epsilon = 0 consumes no randomness
  // for exploration and a first-index greedy agent is fully deterministic.
  if (epsilon >= 1.0 || (epsilon > 0.0 && rng.uniform() < epsilon)) {
    return static_cast<int>(rng.below(static_cast<std::uint64_t>(q.num_actions())));
  }
  return tie_break == TieBreak::Random ? q.argmax_random(s, rng) : q.argmax_first(s);
}

}  // namespace lookahead::tabular
