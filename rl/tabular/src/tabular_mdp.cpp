#include <lookahead/rl/tabular/tabular_mdp.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <utility>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::tabular {

namespace {

std::size_t idx(int i) {
  return static_cast<std::size_t>(i);
}

// Q(s, a) of a backup where terminal outcomes stop and others continue with V.
double backup(const TabularMdp& mdp, int s, int a, const std::vector<double>& V, double gamma) {
  double q = 0.0;
  for (const MdpOutcome& o : mdp.outcomes(s, a)) {
    q += o.prob * (o.reward + (o.terminated ? 0.0 : gamma * V[idx(o.next_state)]));
  }
  return q;
}

// Probability of success on this step or within the remaining steps (`later`).
double success_backup(const TabularMdp& mdp, int s, int a, const std::vector<double>& later) {
  double p = 0.0;
  for (const MdpOutcome& o : mdp.outcomes(s, a)) {
    if (o.terminated) {
      if (mdp.is_goal(o.next_state)) p += o.prob;
    } else {
      p += o.prob * later[idx(o.next_state)];
    }
  }
  return p;
}

}  // namespace

TabularMdp::TabularMdp(int num_states, int num_actions, std::vector<std::vector<MdpOutcome>> table,
                       std::vector<bool> goal_states, int start_state)
    : num_states_(num_states),
      num_actions_(num_actions),
      P_(std::move(table)),
      goal_(std::move(goal_states)),
      start_(start_state) {
  if (num_states_ <= 0) throw make_error("TabularMdp: num_states = ", num_states_, " must be > 0");
  if (num_actions_ <= 0) {
    throw make_error("TabularMdp: num_actions = ", num_actions_, " must be > 0");
  }
  const std::size_t expected = idx(num_states_) * idx(num_actions_);
  if (P_.size() != expected) {
    throw make_error("TabularMdp: outcome table has ", P_.size(), " entries, expected ", expected,
                     " (num_states * num_actions)");
  }
  if (goal_.size() != idx(num_states_)) {
    throw make_error("TabularMdp: goal_states has ", goal_.size(), " entries, expected ",
                     num_states_);
  }
  if (start_ < 0 || start_ >= num_states_) {
    throw make_error("TabularMdp: start_state = ", start_, " outside [0, ", num_states_, ")");
  }
  for (int s = 0; s < num_states_; ++s) {
    for (int a = 0; a < num_actions_; ++a) {
      const auto& list = outcomes(s, a);
      if (list.empty()) throw make_error("TabularMdp: P[", s, "][", a, "] is empty");
      double total = 0.0;
      for (const MdpOutcome& o : list) {
        if (!(o.prob >= 0.0 && o.prob <= 1.0)) {
          throw make_error("TabularMdp: P[", s, "][", a, "] has prob = ", o.prob,
                           " outside [0, 1]");
        }
        if (o.next_state < 0 || o.next_state >= num_states_) {
          throw make_error("TabularMdp: P[", s, "][", a, "] has next_state = ", o.next_state,
                           " outside [0, ", num_states_, ")");
        }
        if (!std::isfinite(o.reward)) {
          throw make_error("TabularMdp: P[", s, "][", a, "] has reward = ", o.reward);
        }
        total += o.prob;
      }
      if (std::abs(total - 1.0) > 1e-9) {
        throw make_error("TabularMdp: P[", s, "][", a, "] probabilities sum to ", total, ", not 1");
      }
    }
  }
}

TabularMdp TabularMdp::from_frozen_lake(const FrozenLakeEnv& env) {
  const int ns = env.num_states();
  const int na = env.num_actions();
  std::vector<std::vector<MdpOutcome>> P(idx(ns) * idx(na));
  std::vector<bool> goal(idx(ns), false);
  for (int s = 0; s < ns; ++s) {
    goal[idx(s)] = env.map().at_state(s) == 'G';
    for (int a = 0; a < na; ++a) {
      auto& list = P[idx(s * na + a)];
      for (const FrozenLakeTransition& t : env.transitions(s, a)) {
        list.push_back({t.prob, t.next_state, t.reward, t.terminated});
      }
    }
  }
  return TabularMdp(ns, na, std::move(P), std::move(goal), env.map().start_state());
}

TabularMdp TabularMdp::from_environment(const Environment& env, int num_states) {
  const ActionSpace space = env.action_space();
  if (!space.is_discrete()) {
    throw make_error("TabularMdp::from_environment: ", env.name(), " has action space ",
                     space.describe(), ", expected Discrete");
  }
  if (num_states <= 0) {
    throw make_error("TabularMdp::from_environment: num_states = ", num_states, " must be > 0");
  }
  const int na = space.n;
  auto state_of = [&](const Vec& obs) {
    const double v = obs.size() == 1 ? obs(0) : -1.0;
    if (!(v >= 0.0 && v < num_states) || v != std::floor(v)) {
      throw make_error("TabularMdp::from_environment: ", env.name(),
                       " gave an observation that is not a state index in [0, ", num_states, ")");
    }
    return static_cast<int>(v);
  };
  // One outcome of (s, a) after a reset with `seed`: a fresh clone each time,
  // so no step moves the original's clocks (a maze's wall change).
  Vec action(1);
  auto outcome = [&](int s, int a, std::uint64_t seed) {
    std::unique_ptr<Environment> e = env.clone();
    e->reset(seed);
    Vec state(1);
    state(0) = s;
    e->set_state(state);
    action(0) = a;
    const Step step = e->step(action);
    return MdpOutcome{1.0, state_of(step.observation), step.reward, step.terminated};
  };
  std::vector<std::vector<MdpOutcome>> P(idx(num_states) * idx(na));
  std::vector<bool> goal(idx(num_states), false);
  for (int s = 0; s < num_states; ++s) {
    for (int a = 0; a < na; ++a) {
      const MdpOutcome o = outcome(s, a, 0);
      const MdpOutcome again = outcome(s, a, 0x5eed);
      if (again.next_state != o.next_state || again.reward != o.reward ||
          again.terminated != o.terminated) {
        throw make_error("TabularMdp::from_environment: ", env.name(), " is not deterministic: (",
                         s, ", ", a, ") led to ", o.next_state, " and to ", again.next_state);
      }
      if (o.terminated && o.reward > 0.0) goal[idx(o.next_state)] = true;
      P[idx(s * na + a)].push_back(o);
    }
  }
  std::unique_ptr<Environment> e = env.clone();
  const int start = state_of(e->reset(0));
  return TabularMdp(num_states, na, std::move(P), std::move(goal), start);
}

void ValueIterationOptions::validate() const {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw make_error("ValueIterationOptions: gamma = ", gamma, " outside [0, 1]");
  }
  if (!(tolerance > 0.0)) {
    throw make_error("ValueIterationOptions: tolerance = ", tolerance, " must be > 0");
  }
  if (max_iterations <= 0) {
    throw make_error("ValueIterationOptions: max_iterations = ", max_iterations, " must be > 0");
  }
}

ValueIterationResult value_iteration(const TabularMdp& mdp, const ValueIterationOptions& options) {
  options.validate();
  const int ns = mdp.num_states();
  const int na = mdp.num_actions();
  ValueIterationResult result;
  result.V.assign(idx(ns), 0.0);
  result.Q.assign(idx(ns) * idx(na), 0.0);
  result.policy.assign(idx(ns), 0);
  // In-place (Gauss-Seidel) sweeps: the same fixed point, reached in fewer sweeps.
  while (result.iterations < options.max_iterations) {
    ++result.iterations;
    double change = 0.0;
    for (int s = 0; s < ns; ++s) {
      double best = backup(mdp, s, 0, result.V, options.gamma);
      for (int a = 1; a < na; ++a)
        best = std::max(best, backup(mdp, s, a, result.V, options.gamma));
      change = std::max(change, std::abs(best - result.V[idx(s)]));
      result.V[idx(s)] = best;
    }
    if (change < options.tolerance) {
      result.status = OracleStatus::Converged;
      break;
    }
  }
  for (int s = 0; s < ns; ++s) {
    for (int a = 0; a < na; ++a) {
      const double q = backup(mdp, s, a, result.V, options.gamma);
      result.Q[idx(s * na + a)] = q;
      if (q > result.Q[idx(s * na + result.policy[idx(s)])]) result.policy[idx(s)] = a;
    }
  }
  return result;
}

FiniteHorizonResult finite_horizon_success(const TabularMdp& mdp, int horizon) {
  if (horizon < 0) throw make_error("finite_horizon_success: horizon = ", horizon, " must be >= 0");
  const int ns = mdp.num_states();
  const int na = mdp.num_actions();
  FiniteHorizonResult result;
  result.horizon = horizon;
  result.value.assign(idx(horizon) + 1, std::vector<double>(idx(ns), 0.0));
  result.policy.assign(idx(horizon) + 1, {});
  for (int h = 1; h <= horizon; ++h) {
    const auto& later = result.value[idx(h - 1)];
    auto& value = result.value[idx(h)];
    auto& policy = result.policy[idx(h)];
    policy.assign(idx(ns), 0);
    for (int s = 0; s < ns; ++s) {
      double best = success_backup(mdp, s, 0, later);
      for (int a = 1; a < na; ++a) {
        const double p = success_backup(mdp, s, a, later);
        if (p > best) {
          best = p;
          policy[idx(s)] = a;
        }
      }
      value[idx(s)] = best;
    }
  }
  result.start_value = result.value[idx(horizon)][idx(mdp.start_state())];
  return result;
}

double optimal_success_probability(const TabularMdp& mdp, std::optional<int> horizon) {
  if (horizon) return finite_horizon_success(mdp, *horizon).start_value;
  // Rewards are replaced by the success indicator so any reward schedule works.
  const int ns = mdp.num_states();
  const int na = mdp.num_actions();
  std::vector<double> V(idx(ns), 0.0);
  for (int it = 0; it < 1000000; ++it) {
    double change = 0.0;
    for (int s = 0; s < ns; ++s) {
      double best = 0.0;
      for (int a = 0; a < na; ++a) best = std::max(best, success_backup(mdp, s, a, V));
      change = std::max(change, std::abs(best - V[idx(s)]));
      V[idx(s)] = best;
    }
    if (change < 1e-14) break;
  }
  return V[idx(mdp.start_state())];
}

double policy_success_probability(const TabularMdp& mdp, const std::vector<int>& policy,
                                  std::optional<int> horizon) {
  const int ns = mdp.num_states();
  if (policy.size() != idx(ns)) {
    throw make_error("policy_success_probability: policy has ", policy.size(),
                     " entries, expected ", ns);
  }
  for (int s = 0; s < ns; ++s) {
    if (policy[idx(s)] < 0 || policy[idx(s)] >= mdp.num_actions()) {
      throw make_error("policy_success_probability: policy[", s, "] = ", policy[idx(s)],
                       " outside [0, ", mdp.num_actions(), ")");
    }
  }
  if (horizon && *horizon < 0) {
    throw make_error("policy_success_probability: horizon = ", *horizon, " must be >= 0");
  }
  std::vector<double> V(idx(ns), 0.0);
  std::vector<double> next(idx(ns), 0.0);
  const int limit = horizon ? *horizon : 10000000;
  for (int h = 1; h <= limit; ++h) {
    double change = 0.0;
    for (int s = 0; s < ns; ++s) {
      next[idx(s)] = success_backup(mdp, s, policy[idx(s)], V);
      change = std::max(change, std::abs(next[idx(s)] - V[idx(s)]));
    }
    V.swap(next);
    if (!horizon && change < 1e-13) break;
  }
  return V[idx(mdp.start_state())];
}

std::optional<int> shortest_success_steps(const TabularMdp& mdp, int max_steps) {
  // Reachability DP: the first h with a positive success probability.
  const int ns = mdp.num_states();
  std::vector<double> V(idx(ns), 0.0);
  std::vector<double> next(idx(ns), 0.0);
  for (int h = 1; h <= max_steps; ++h) {
    for (int s = 0; s < ns; ++s) {
      double best = 0.0;
      for (int a = 0; a < mdp.num_actions(); ++a) {
        best = std::max(best, success_backup(mdp, s, a, V));
      }
      next[idx(s)] = best;
    }
    V.swap(next);
    if (V[idx(mdp.start_state())] > 0.0) return h;
  }
  return std::nullopt;
}

}  // namespace lookahead::tabular
