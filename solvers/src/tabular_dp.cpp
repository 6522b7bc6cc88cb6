#include <lookahead/solvers/tabular_dp.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

std::size_t idx(int i) {
  return static_cast<std::size_t>(i);
}

}  // namespace

TabularModel::TabularModel(int num_states, int num_actions,
                           std::vector<std::vector<TabularOutcome>> table)
    : num_states_(num_states), num_actions_(num_actions), table_(std::move(table)) {
  if (num_states_ <= 0) {
    throw make_error("TabularModel: num_states = ", num_states_, " must be > 0");
  }
  if (num_actions_ <= 0) {
    throw make_error("TabularModel: num_actions = ", num_actions_, " must be > 0");
  }
  const std::size_t expected = idx(num_states_) * idx(num_actions_);
  if (table_.size() != expected) {
    throw make_error("TabularModel: outcome table has ", table_.size(), " entries, expected ",
                     expected, " (num_states * num_actions)");
  }
  for (int s = 0; s < num_states_; ++s) {
    for (int a = 0; a < num_actions_; ++a) {
      const auto& list = outcomes(s, a);
      if (list.empty()) continue;  // an unknown pair
      double total = 0.0;
      for (const TabularOutcome& o : list) {
        if (!(o.prob >= 0.0 && o.prob <= 1.0)) {
          throw make_error("TabularModel: P[", s, "][", a, "] has prob = ", o.prob,
                           " outside [0, 1]");
        }
        if (o.next_state < 0 || o.next_state >= num_states_) {
          throw make_error("TabularModel: P[", s, "][", a, "] has next_state = ", o.next_state,
                           " outside [0, ", num_states_, ")");
        }
        if (!std::isfinite(o.reward)) {
          throw make_error("TabularModel: P[", s, "][", a, "] has reward = ", o.reward);
        }
        total += o.prob;
      }
      if (std::abs(total - 1.0) > 1e-9) {
        throw make_error("TabularModel: P[", s, "][", a, "] probabilities sum to ", total,
                         ", not 1");
      }
    }
  }
}

void TabularDpOptions::validate() const {
  if (horizon && *horizon < 0) {
    throw make_error("TabularDpOptions: horizon = ", *horizon, " must be >= 0");
  }
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw make_error("TabularDpOptions: gamma = ", gamma, " outside [0, 1]");
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    throw make_error("TabularDpOptions: tolerance = ", tolerance, " must be finite and > 0");
  }
  if (max_iterations <= 0) {
    throw make_error("TabularDpOptions: max_iterations = ", max_iterations, " must be > 0");
  }
  if (!std::isfinite(unknown_value)) {
    throw make_error("TabularDpOptions: unknown_value = ", unknown_value, " must be finite");
  }
}

std::string to_string(DpTieBreak tie_break) {
  return tie_break == DpTieBreak::LowestIndex ? "lowest-index" : "previous-stage";
}

double tabular_backup(const TabularModel& model, int s, int a, std::span<const double> later,
                      double gamma, double unknown_value) {
  const auto& list = model.outcomes(s, a);
  if (list.empty()) return unknown_value;
  double q = 0.0;
  for (const TabularOutcome& o : list) {
    q += o.prob * (o.reward + (o.terminated ? 0.0 : gamma * later[idx(o.next_state)]));
  }
  return q;
}

namespace {

const TabularDpOptions& validated(const TabularDpOptions& options) {
  options.validate();
  return options;
}

}  // namespace

TabularDp::TabularDp(TabularDpOptions options) : options_(validated(options)) {}

TabularDpResult TabularDp::solve(const TabularModel& model) const {
  return options_.horizon ? backward_induction(model, *options_.horizon) : value_iteration(model);
}

TabularDpResult TabularDp::value_iteration(const TabularModel& model) const {
  const int ns = model.num_states();
  const int na = model.num_actions();
  const double gamma = options_.gamma;
  const double unknown = options_.unknown_value;
  TabularDpResult result;
  result.value.assign(1, std::vector<double>(idx(ns), 0.0));
  result.policy.assign(1, std::vector<int>(idx(ns), 0));
  result.q.assign(idx(ns) * idx(na), 0.0);
  std::vector<double>& V = result.value[0];
  // In-place (Gauss-Seidel) sweeps: the same fixed point, reached in fewer sweeps.
  while (result.iterations < options_.max_iterations) {
    ++result.iterations;
    double change = 0.0;
    for (int s = 0; s < ns; ++s) {
      double best = tabular_backup(model, s, 0, V, gamma, unknown);
      for (int a = 1; a < na; ++a)
        best = std::max(best, tabular_backup(model, s, a, V, gamma, unknown));
      change = std::max(change, std::abs(best - V[idx(s)]));
      V[idx(s)] = best;
    }
    result.backups += static_cast<std::int64_t>(ns) * na;
    result.residual = change;
    if (change < options_.tolerance) {
      result.status = SolveStatus::Converged;
      break;
    }
  }
  std::vector<int>& policy = result.policy[0];
  for (int s = 0; s < ns; ++s) {
    for (int a = 0; a < na; ++a) {
      const double q = tabular_backup(model, s, a, V, gamma, unknown);
      result.q[idx(s * na + a)] = q;
      if (q > result.q[idx(s * na + policy[idx(s)])]) policy[idx(s)] = a;
    }
  }
  result.backups += static_cast<std::int64_t>(ns) * na;
  result.message = result.converged() ? "value iteration converged"
                                      : "value iteration stopped at max_iterations";
  return result;
}

TabularDpResult TabularDp::backward_induction(const TabularModel& model, int horizon) const {
  const int ns = model.num_states();
  const int na = model.num_actions();
  const double gamma = options_.gamma;
  const double unknown = options_.unknown_value;
  const bool previous = options_.tie_break == DpTieBreak::PreviousStage;
  TabularDpResult result;
  result.horizon = horizon;
  result.value.assign(idx(horizon) + 1, std::vector<double>(idx(ns), 0.0));
  result.policy.assign(idx(horizon) + 1, {});
  result.q.assign(idx(ns) * idx(na), 0.0);
  std::vector<double> q(idx(na));
  for (int h = 1; h <= horizon; ++h) {
    const std::vector<double>& later = result.value[idx(h - 1)];
    std::vector<double>& value = result.value[idx(h)];
    std::vector<int>& policy = result.policy[idx(h)];
    policy.assign(idx(ns), 0);
    for (int s = 0; s < ns; ++s) {
      double best = q[0] = tabular_backup(model, s, 0, later, gamma, unknown);
      for (int a = 1; a < na; ++a) {
        q[idx(a)] = tabular_backup(model, s, a, later, gamma, unknown);
        if (q[idx(a)] > best) {
          best = q[idx(a)];
          policy[idx(s)] = a;
        }
      }
      if (previous && h > 1) {
        const int before = result.policy[idx(h - 1)][idx(s)];
        if (q[idx(before)] == best) policy[idx(s)] = before;
      }
      value[idx(s)] = best;
      if (h == horizon) std::copy(q.begin(), q.end(), result.q.begin() + s * na);
    }
    result.backups += static_cast<std::int64_t>(ns) * na;
  }
  result.iterations = horizon;
  result.status = SolveStatus::Converged;
  result.message = "backward induction over " + std::to_string(horizon) + " steps";
  return result;
}

TabularDpResult TabularDp::evaluate(const TabularModel& model, const StepPolicy& policy) const {
  const int ns = model.num_states();
  const int na = model.num_actions();
  if (policy.empty()) throw make_error("TabularDp::evaluate: the policy has no steps");
  for (std::size_t t = 0; t < policy.size(); ++t) {
    if (policy[t].size() != idx(ns)) {
      throw make_error("TabularDp::evaluate: policy[", t, "] has ", policy[t].size(),
                       " entries, expected ", ns);
    }
    for (int s = 0; s < ns; ++s) {
      const int a = policy[t][idx(s)];
      if (a < 0 || a >= na) {
        // A stationary policy is named as the caller knows it: policy[s].
        if (policy.size() == 1) {
          throw make_error("TabularDp::evaluate: policy[", s, "] = ", a, " outside [0, ", na, ")");
        }
        throw make_error("TabularDp::evaluate: policy[", t, "][", s, "] = ", a, " outside [0, ", na,
                         ")");
      }
    }
  }
  const double gamma = options_.gamma;
  const double unknown = options_.unknown_value;
  const std::size_t last = policy.size() - 1;
  TabularDpResult result;  // one stage: horizon stays unset, value[0] is the answer
  std::vector<double> V(idx(ns), 0.0);
  std::vector<double> next(idx(ns), 0.0);
  // One synchronous sweep: V <- the value one step earlier under stage t.
  auto sweep = [&](const std::vector<int>& stage) {
    double change = 0.0;
    for (int s = 0; s < ns; ++s) {
      next[idx(s)] = tabular_backup(model, s, stage[idx(s)], V, gamma, unknown);
      change = std::max(change, std::abs(next[idx(s)] - V[idx(s)]));
    }
    V.swap(next);
    result.backups += ns;
    ++result.iterations;
    return change;
  };
  if (options_.horizon) {
    for (int k = *options_.horizon; k >= 1; --k) sweep(policy[std::min(idx(k - 1), last)]);
    result.status = SolveStatus::Converged;
    result.message = "policy evaluated over " + std::to_string(*options_.horizon) + " steps";
  } else {
    // The stationary tail first, then the earlier steps backwards.
    while (result.iterations < options_.max_iterations) {
      result.residual = sweep(policy[last]);
      if (result.residual < options_.tolerance) {
        result.status = SolveStatus::Converged;
        break;
      }
    }
    for (std::size_t t = last; t-- > 0;) sweep(policy[t]);
    result.message = result.converged() ? "policy evaluation converged"
                                        : "policy evaluation stopped at max_iterations";
  }
  result.value.push_back(std::move(V));
  return result;
}

}  // namespace lookahead
