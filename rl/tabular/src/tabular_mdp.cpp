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

// TabularMdp's own checks, before the TabularModel checks each outcome: the
// sizes, and no pair without outcomes (a true P table knows every pair).
std::vector<std::vector<MdpOutcome>> checked_table(int num_states, int num_actions,
                                                   std::vector<std::vector<MdpOutcome>> table,
                                                   const std::vector<bool>& goal_states,
                                                   int start_state) {
  if (num_states <= 0) throw make_error("TabularMdp: num_states = ", num_states, " must be > 0");
  if (num_actions <= 0) {
    throw make_error("TabularMdp: num_actions = ", num_actions, " must be > 0");
  }
  const std::size_t expected = idx(num_states) * idx(num_actions);
  if (table.size() != expected) {
    throw make_error("TabularMdp: outcome table has ", table.size(), " entries, expected ",
                     expected, " (num_states * num_actions)");
  }
  if (goal_states.size() != idx(num_states)) {
    throw make_error("TabularMdp: goal_states has ", goal_states.size(), " entries, expected ",
                     num_states);
  }
  if (start_state < 0 || start_state >= num_states) {
    throw make_error("TabularMdp: start_state = ", start_state, " outside [0, ", num_states, ")");
  }
  for (int s = 0; s < num_states; ++s) {
    for (int a = 0; a < num_actions; ++a) {
      if (table[idx(s * num_actions + a)].empty()) {
        throw make_error("TabularMdp: P[", s, "][", a, "] is empty");
      }
    }
  }
  return table;
}

// The success indicator as the reward (exactly 1 or 0): its undiscounted
// backups are the success probabilities, bit for bit.
TabularModel success_model_of(const TabularModel& m, const std::vector<bool>& goal) {
  std::vector<std::vector<MdpOutcome>> table(idx(m.num_states()) * idx(m.num_actions()));
  for (int s = 0; s < m.num_states(); ++s) {
    for (int a = 0; a < m.num_actions(); ++a) {
      auto& list = table[idx(s * m.num_actions() + a)];
      for (MdpOutcome o : m.outcomes(s, a)) {
        o.reward = o.terminated && goal[idx(o.next_state)] ? 1.0 : 0.0;
        list.push_back(o);
      }
    }
  }
  return TabularModel(m.num_states(), m.num_actions(), std::move(table));
}

double success_value(const TabularMdp& mdp, const TabularDpOptions& options) {
  const TabularDpResult r = TabularDp(options).solve(mdp.success_model());
  return r.value_at(options.horizon.value_or(0), mdp.start_state());
}

}  // namespace

TabularMdp::TabularMdp(int num_states, int num_actions, std::vector<std::vector<MdpOutcome>> table,
                       std::vector<bool> goal_states, int start_state)
    : num_states_(num_states),
      num_actions_(num_actions),
      model_(num_states, num_actions,
             checked_table(num_states, num_actions, std::move(table), goal_states, start_state)),
      goal_(std::move(goal_states)),
      start_(start_state),
      success_(success_model_of(model_, goal_)) {}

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
  TabularDpOptions dp;
  dp.gamma = options.gamma;
  dp.tolerance = options.tolerance;
  dp.max_iterations = options.max_iterations;
  TabularDpResult r = TabularDp(dp).solve(mdp.model());
  ValueIterationResult result;
  result.V = std::move(r.value[0]);
  result.Q = std::move(r.q);
  result.policy = std::move(r.policy[0]);
  result.iterations = r.iterations;
  result.status = r.status;
  return result;
}

FiniteHorizonResult finite_horizon_success(const TabularMdp& mdp, int horizon) {
  if (horizon < 0) throw make_error("finite_horizon_success: horizon = ", horizon, " must be >= 0");
  TabularDpOptions dp;
  dp.horizon = horizon;
  TabularDpResult r = TabularDp(dp).solve(mdp.success_model());
  FiniteHorizonResult result;
  result.horizon = horizon;
  result.value = std::move(r.value);
  result.policy = std::move(r.policy);
  result.start_value = result.value[idx(horizon)][idx(mdp.start_state())];
  return result;
}

double optimal_success_probability(const TabularMdp& mdp, std::optional<int> horizon) {
  if (horizon) return finite_horizon_success(mdp, *horizon).start_value;
  TabularDpOptions dp;
  dp.tolerance = 1e-14;
  return success_value(mdp, dp);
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
  return step_policy_success_probability(mdp, StepPolicy{policy}, horizon);
}

double step_policy_success_probability(const TabularMdp& mdp, const StepPolicy& step_policy,
                                       std::optional<int> horizon) {
  if (horizon && *horizon < 0) {
    throw make_error("step_policy_success_probability: horizon = ", *horizon, " must be >= 0");
  }
  TabularDpOptions dp;
  dp.horizon = horizon;
  dp.tolerance = 1e-13;
  dp.max_iterations = 10000000;
  const TabularDpResult r = TabularDp(dp).evaluate(mdp.success_model(), step_policy);
  return r.value[0][idx(mdp.start_state())];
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
        best = std::max(best, tabular_backup(mdp.success_model(), s, a, V, 1.0, 0.0));
      }
      next[idx(s)] = best;
    }
    V.swap(next);
    if (V[idx(mdp.start_state())] > 0.0) return h;
  }
  return std::nullopt;
}

}  // namespace lookahead::tabular
