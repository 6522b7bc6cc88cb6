#include <lookahead/rl/tabular/prioritized_sweeping.hpp>

#include <algorithm>
#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::tabular {

void PrioritizedSweepingOptions::validate() const {
  if (!(alpha > 0.0 && alpha <= 1.0)) {
    throw make_error("PrioritizedSweepingOptions: alpha = ", alpha, " outside (0, 1]");
  }
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw make_error("PrioritizedSweepingOptions: gamma = ", gamma, " outside [0, 1]");
  }
  exploration.validate();
  if (planning_steps < 1) {
    throw make_error("PrioritizedSweepingOptions: planning_steps = ", planning_steps,
                     " must be >= 1 (real transitions update Q only through the queue)");
  }
  if (!(theta >= 0.0) || !std::isfinite(theta)) {
    throw make_error("PrioritizedSweepingOptions: theta = ", theta, " must be finite and >= 0");
  }
  if (!std::isfinite(initial_q)) {
    throw make_error("PrioritizedSweepingOptions: initial_q = ", initial_q, " must be finite");
  }
  if (run_to_empty && !(theta > 0.0)) {
    throw make_error("PrioritizedSweepingOptions: theta = ", theta,
                     " must be > 0 with run_to_empty (else the sweep need not end)");
  }
}

namespace {

const PrioritizedSweepingOptions& validated(const PrioritizedSweepingOptions& options) {
  options.validate();
  return options;
}

}  // namespace

PrioritizedSweepingAgent::PrioritizedSweepingAgent(int num_states, int num_actions,
                                                   const PrioritizedSweepingOptions& options,
                                                   std::uint64_t seed)
    : options_(validated(options)),
      q_(num_states, num_actions, options.initial_q),
      det_model_(num_states, num_actions),
      stoch_model_(num_states, num_actions),
      predecessors_(static_cast<std::size_t>(num_states)),
      queued_priority_(static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions),
                       0.0),
      explorer_(num_states, num_actions, options.exploration),
      acting_rng_(seed) {}

std::string PrioritizedSweepingAgent::name() const {
  return options_.model == SweepModel::Deterministic ? "ps" : "ps-stoch";
}

int PrioritizedSweepingAgent::act(int s) {
  return explorer_.select(q_, s, acting_rng_);
}

double PrioritizedSweepingAgent::target(int s, int a) const {
  if (options_.model == SweepModel::Deterministic) {
    const auto& m = det_model_.at(s, a);
    return m.reward + (m.terminated ? 0.0 : options_.gamma * q_.max(m.next_state));
  }
  const double total = static_cast<double>(stoch_model_.count(s, a));
  double value = 0.0;
  for (const auto& succ : stoch_model_.successors(s, a)) {
    const double boot = succ.terminated ? 0.0 : options_.gamma * q_.max(succ.next_state);
    value += static_cast<double>(succ.count) / total * (succ.mean_reward + boot);
  }
  return value;
}

void PrioritizedSweepingAgent::push(int pair) {
  const int na = q_.num_actions();
  const int s = pair / na;
  const int a = pair % na;
  const double priority = std::abs(target(s, a) - q_(s, a));
  if (!(priority > options_.theta)) return;
  auto& queued = queued_priority_[static_cast<std::size_t>(pair)];
  // A lower priority than the live entry's is ignored: the pair will be backed
  // up at the higher one, and then its real error is recomputed.
  if (priority <= queued) return;
  if (queued == 0.0) ++live_;
  queued = priority;
  queue_.emplace(priority, pair);
}

void PrioritizedSweepingAgent::backup(int pair) {
  const int na = q_.num_actions();
  const int s = pair / na;
  const int a = pair % na;
  const double t = target(s, a);
  const double before = q_(s, a);
  if (options_.model == SweepModel::Deterministic) {
    q_(s, a) += options_.alpha * (t - before);
  } else {
    q_(s, a) = t;  // expected update: the model already averages the noise
  }
  ++updates_;
  if (q_(s, a) != before) ++changing_;
}

void PrioritizedSweepingAgent::observe(const Experience& e) {
  const int na = q_.num_actions();
  const int pair = e.state * na + e.action;
  // Keep the predecessor index in step with the model, without rescanning it.
  if (options_.model == SweepModel::Deterministic) {
    const int previous = det_model_.update(e);
    if (previous != e.next_state) {
      if (previous >= 0) {
        auto& list = predecessors_[static_cast<std::size_t>(previous)];
        list.erase(std::find(list.begin(), list.end(), pair));
      }
      predecessors_[static_cast<std::size_t>(e.next_state)].push_back(pair);
    }
  } else if (stoch_model_.update(e)) {
    predecessors_[static_cast<std::size_t>(e.next_state)].push_back(pair);
  }
  push(pair);

  int done = 0;
  while ((options_.run_to_empty || done < options_.planning_steps) && !queue_.empty()) {
    const auto [priority, top] = queue_.top();
    queue_.pop();
    auto& queued = queued_priority_[static_cast<std::size_t>(top)];
    if (priority != queued) continue;  // stale: a higher entry for this pair was pushed later
    queued = 0.0;
    --live_;
    backup(top);
    ++done;
    // With alpha < 1 a backup leaves (1 - alpha) of the error behind; the pair
    // goes back into the queue at that priority instead of waiting for a
    // successor to change (otherwise it can sit far from its target for good).
    push(top);
    const int s = top / na;
    for (const int pred : predecessors_[static_cast<std::size_t>(s)]) push(pred);
  }
}

}  // namespace lookahead::tabular
