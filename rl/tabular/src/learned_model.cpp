#include <lookahead/rl/tabular/learned_model.hpp>

#include <utility>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::tabular {

namespace {

void check_sizes(const char* who, int num_states, int num_actions) {
  if (num_states <= 0) throw make_error(who, ": num_states = ", num_states, " must be > 0");
  if (num_actions <= 0) throw make_error(who, ": num_actions = ", num_actions, " must be > 0");
}

}  // namespace

DeterministicModel::DeterministicModel(int num_states, int num_actions)
    : num_actions_(num_actions) {
  check_sizes("DeterministicModel", num_states, num_actions);
  const auto n = static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions);
  entries_.resize(n);
  known_.assign(n, false);
}

int DeterministicModel::update(const Experience& e) {
  const std::size_t i = index(e.state, e.action);
  int previous = -1;
  if (known_[i]) {
    previous = entries_[i].next_state;
  } else {
    known_[i] = true;
    observed_.push_back(static_cast<int>(i));
  }
  entries_[i] = {e.reward, e.next_state, e.terminated};
  return previous;
}

int DeterministicModel::sample_pair(Rng& rng) const {
  return observed_[rng.below(observed_.size())];
}

StochasticModel::StochasticModel(int num_states, int num_actions)
    : num_states_(num_states), num_actions_(num_actions) {
  check_sizes("StochasticModel", num_states, num_actions);
  const auto n = static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions);
  succ_.resize(n);
  totals_.assign(n, 0);
}

bool StochasticModel::update(const Experience& e) {
  const std::size_t i = index(e.state, e.action);
  if (totals_[i] == 0) observed_.push_back(static_cast<int>(i));
  ++totals_[i];
  for (Successor& succ : succ_[i]) {
    if (succ.next_state == e.next_state) {
      ++succ.count;
      // Running mean: exact for equal rewards, no drift from a growing sum.
      succ.mean_reward += (e.reward - succ.mean_reward) / static_cast<double>(succ.count);
      succ.terminated = e.terminated;
      return false;
    }
  }
  succ_[i].push_back({e.next_state, 1, e.reward, e.terminated});
  return true;
}

int StochasticModel::sample_pair(Rng& rng) const {
  return observed_[rng.below(observed_.size())];
}

const StochasticModel::Successor& StochasticModel::sample_successor(int s, int a, Rng& rng) const {
  const std::size_t i = index(s, a);
  // An integer draw keeps the sample exact: count k is chosen with probability k / N.
  auto r = static_cast<std::int64_t>(rng.below(static_cast<std::uint64_t>(totals_[i])));
  for (const Successor& succ : succ_[i]) {
    if (r < succ.count) return succ;
    r -= succ.count;
  }
  return succ_[i].back();  // unreachable: the counts sum to the total
}

TabularModel StochasticModel::to_tabular_model(std::int64_t min_visits) const {
  if (min_visits < 1) {
    throw make_error("StochasticModel::to_tabular_model: min_visits = ", min_visits,
                     " must be >= 1");
  }
  std::vector<std::vector<TabularOutcome>> table(succ_.size());
  for (std::size_t i = 0; i < succ_.size(); ++i) {
    if (totals_[i] < min_visits) continue;
    const auto total = static_cast<double>(totals_[i]);
    table[i].reserve(succ_[i].size());
    for (const Successor& succ : succ_[i]) {
      table[i].push_back({static_cast<double>(succ.count) / total, succ.next_state,
                          succ.mean_reward, succ.terminated});
    }
  }
  return TabularModel(num_states_, num_actions_, std::move(table));
}

}  // namespace lookahead::tabular
