#include <lookahead/rl/tabular/time_aware.hpp>

#include <cmath>
#include <cstddef>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::tabular {

void TimeAwareOptions::validate() const {
  if (horizon < 1) throw make_error("TimeAwareOptions: horizon = ", horizon, " must be >= 1");
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw make_error("TimeAwareOptions: gamma = ", gamma, " outside [0, 1]");
  }
  exploration.validate();
  if (!std::isfinite(initial_q)) {
    throw make_error("TimeAwareOptions: initial_q = ", initial_q, " must be finite");
  }
  if (min_visits < 1) {
    throw make_error("TimeAwareOptions: min_visits = ", min_visits, " must be >= 1");
  }
  if (replan_every < 1) {
    throw make_error("TimeAwareOptions: replan_every = ", replan_every, " must be >= 1");
  }
}

namespace {

const TimeAwareOptions& validated(const TimeAwareOptions& options) {
  options.validate();
  return options;
}

TabularDpOptions planner_options(const TimeAwareOptions& o) {
  TabularDpOptions dp;
  dp.horizon = o.horizon;
  dp.gamma = o.gamma;
  dp.unknown_value = o.initial_q;
  // The policy changes with the steps left only where that pays: no waiting
  // on a deterministic lake when any path within the limit is as good.
  dp.tie_break = DpTieBreak::PreviousStage;
  return dp;
}

}  // namespace

TimeAwareAgent::TimeAwareAgent(int num_states, int num_actions, const TimeAwareOptions& options,
                               std::uint64_t seed)
    : options_(validated(options)),
      model_(num_states, num_actions),
      planned_model_(model_.to_tabular_model()),
      planner_(planner_options(options_)),
      q_(num_states, num_actions, options_.initial_q),
      acting_q_(num_states, num_actions, options_.initial_q),
      explorer_(num_states, num_actions, options_.exploration),
      acting_rng_(seed) {
  replan();
}

int TimeAwareAgent::steps_left() const {
  return step_ < options_.horizon ? options_.horizon - step_ : options_.horizon;
}

int TimeAwareAgent::act(int s) {
  const int h = steps_left();
  const std::vector<double>& later = plan_.value[static_cast<std::size_t>(h - 1)];
  for (int a = 0; a < q_.num_actions(); ++a) {
    acting_q_(s, a) =
        tabular_backup(planned_model_, s, a, later, options_.gamma, options_.initial_q);
  }
  return explorer_.select(acting_q_, s, acting_rng_);
}

void TimeAwareAgent::observe(const Experience& e) {
  model_.update(e);
  ++step_;
}

void TimeAwareAgent::end_episode() {
  explorer_.end_episode();
  step_ = 0;
  ++episodes_;
  if (episodes_ % options_.replan_every == 0) replan();
}

void TimeAwareAgent::replan() {
  planned_model_ = model_.to_tabular_model(options_.min_visits);
  plan_ = planner_.solve(planned_model_);
  updates_ += plan_.backups;
  for (int s = 0; s < q_.num_states(); ++s) {
    for (int a = 0; a < q_.num_actions(); ++a) {
      q_(s, a) = plan_.q[static_cast<std::size_t>(s * q_.num_actions() + a)];
    }
  }
}

StepPolicy TimeAwareAgent::greedy_step_policy() const {
  const int H = options_.horizon;
  StepPolicy policy;
  policy.reserve(static_cast<std::size_t>(H) + 1);
  for (int t = 0; t < H; ++t) policy.push_back(plan_.policy[static_cast<std::size_t>(H - t)]);
  policy.push_back(plan_.policy[static_cast<std::size_t>(H)]);
  return policy;
}

}  // namespace lookahead::tabular
