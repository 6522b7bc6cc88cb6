#include <lookahead/rl/tabular/dyna_q.hpp>

#include <algorithm>
#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::tabular {

std::string to_string(PlanningModel model) {
  switch (model) {
    case PlanningModel::Deterministic:
      return "deterministic";
    case PlanningModel::StochasticSample:
      return "stochastic-sample";
    case PlanningModel::StochasticExpected:
      return "stochastic-expected";
  }
  return "unknown";
}

PlanningModel planning_model_from_string(const std::string& name) {
  if (name == "deterministic") return PlanningModel::Deterministic;
  if (name == "stochastic-sample") return PlanningModel::StochasticSample;
  if (name == "stochastic-expected") return PlanningModel::StochasticExpected;
  throw make_error("unknown planning model '", name,
                   "' (valid: deterministic, stochastic-sample, stochastic-expected)");
}

void ConfidencePlanning::validate(const std::string& field) const {
  if (min_steps < 0) throw make_error(field, ".min_steps = ", min_steps, " must be >= 0");
  if (max_steps < min_steps) {
    throw make_error(field, ".max_steps = ", max_steps, " must be >= min_steps = ", min_steps);
  }
  if (confirmations < 1) {
    throw make_error(field, ".confirmations = ", confirmations, " must be >= 1");
  }
}

void DynaQOptions::validate() const {
  if (!(alpha > 0.0 && alpha <= 1.0)) {
    throw make_error("DynaQOptions: alpha = ", alpha, " outside (0, 1]");
  }
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw make_error("DynaQOptions: gamma = ", gamma, " outside [0, 1]");
  }
  exploration.validate();
  if (planning_steps < 0) {
    throw make_error("DynaQOptions: planning_steps = ", planning_steps, " must be >= 0");
  }
  if (planning_schedule) {
    planning_schedule->validate("DynaQOptions: planning_schedule", 0.0, 1e9);
  }
  if (planning_confidence) {
    planning_confidence->validate("DynaQOptions: planning_confidence");
    if (planning_schedule) {
      throw make_error("DynaQOptions: planning_confidence and planning_schedule are exclusive");
    }
  }
  if (!(kappa >= 0.0) || !std::isfinite(kappa)) {
    throw make_error("DynaQOptions: kappa = ", kappa, " must be finite and >= 0");
  }
  if (kappa > 0.0 && model != PlanningModel::Deterministic) {
    throw make_error("DynaQOptions: kappa = ", kappa,
                     " (Dyna-Q+) needs model = deterministic, not ", to_string(model));
  }
  if (!std::isfinite(initial_q)) {
    throw make_error("DynaQOptions: initial_q = ", initial_q, " must be finite");
  }
}

std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream) {
  // A SplitMix64 finaliser of (seed, stream): nearby seeds give unrelated streams.
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

namespace {

const DynaQOptions& validated(const DynaQOptions& options) {
  options.validate();
  return options;
}

}  // namespace

DynaQAgent::DynaQAgent(int num_states, int num_actions, const DynaQOptions& options,
                       std::uint64_t seed)
    : options_(validated(options)),
      q_(num_states, num_actions, options.initial_q),
      det_model_(num_states, num_actions),
      stoch_model_(num_states, num_actions),
      explorer_(num_states, num_actions, options.exploration),
      acting_rng_(seed),
      planning_rng_(derived_seed(seed, 1)),
      last_tried_(static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions), 0),
      visited_(static_cast<std::size_t>(num_states), false),
      streak_(options.planning_confidence
                  ? static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions)
                  : 0,
              0) {}

double DynaQAgent::model_confidence() const {
  if (observed_pairs_ == 0) return 0.0;
  return static_cast<double>(confident_pairs_) / static_cast<double>(observed_pairs_);
}

bool DynaQAgent::keeps_model() const {
  return options_.planning_steps > 0 || options_.planning_schedule || options_.planning_confidence;
}

void DynaQAgent::update_confidence(const Experience& e) {
  // Called before the model records e.
  const int k = options_.planning_confidence->confirmations;
  int& streak = streak_[static_cast<std::size_t>(e.state * q_.num_actions() + e.action)];
  const bool was = streak >= k;
  if (streak == 0) ++observed_pairs_;
  if (options_.model == PlanningModel::Deterministic) {
    bool agrees = false;
    if (det_model_.known(e.state, e.action)) {
      const auto& m = det_model_.at(e.state, e.action);
      agrees = m.next_state == e.next_state && m.reward == e.reward && m.terminated == e.terminated;
    }
    streak = agrees ? streak + 1 : 1;
  } else {
    ++streak;  // the count of observations: a count model only sharpens
  }
  const bool now = streak >= k;
  confident_pairs_ += static_cast<int>(now) - static_cast<int>(was);
}

int DynaQAgent::current_planning_steps() const {
  if (options_.planning_confidence) {
    const ConfidencePlanning& c = *options_.planning_confidence;
    return static_cast<int>(
        std::lround(c.min_steps + (c.max_steps - c.min_steps) * model_confidence()));
  }
  if (!options_.planning_schedule) return options_.planning_steps;
  const Schedule& sc = *options_.planning_schedule;
  const auto t = sc.clock == ScheduleClock::Episode ? explorer_.episodes() : steps_;
  return static_cast<int>(std::lround(std::max(0.0, sc.value(static_cast<double>(t)))));
}

std::string DynaQAgent::name() const {
  switch (options_.model) {
    case PlanningModel::Deterministic:
      if (options_.kappa > 0.0) return "dyna-plus";
      return keeps_model() ? "dyna" : "q";
    case PlanningModel::StochasticSample:
      return "dyna-stoch";
    case PlanningModel::StochasticExpected:
      return "dyna-stoch-expected";
  }
  return "dyna";
}

int DynaQAgent::act(int s) {
  return explorer_.select(q_, s, acting_rng_);
}

void DynaQAgent::q_update(int s, int a, double reward, int next, bool terminated) {
  const double target = reward + (terminated ? 0.0 : options_.gamma * q_.max(next));
  const double before = q_(s, a);
  q_(s, a) += options_.alpha * (target - before);
  ++updates_;
  if (q_(s, a) != before) ++changing_;
}

void DynaQAgent::observe(const Experience& e) {
  q_update(e.state, e.action, e.reward, e.next_state, e.terminated);
  const int scheduled = current_planning_steps();  // a step clock reads the step before this one
  ++steps_;
  if (!keeps_model()) return;  // Q-learning keeps no model
  if (options_.planning_confidence) update_confidence(e);
  if (options_.model == PlanningModel::Deterministic) {
    det_model_.update(e);
  } else {
    stoch_model_.update(e);
  }
  // The confidence budget counts this observation.
  const int n = options_.planning_confidence ? current_planning_steps() : scheduled;
  if (options_.kappa > 0.0) {
    last_tried_[static_cast<std::size_t>(e.state * q_.num_actions() + e.action)] = steps_;
    if (!visited_[static_cast<std::size_t>(e.state)]) {
      visited_[static_cast<std::size_t>(e.state)] = true;
      visited_list_.push_back(e.state);
    }
    for (int k = 0; k < n; ++k) plan_once_plus();
    return;
  }
  for (int k = 0; k < n; ++k) plan_once();
}

void DynaQAgent::plan_once_plus() {
  // Any action of a visited state, tried or not: untried ones are modelled as
  // self-loops with reward 0, so their growing bonus draws the agent back.
  const int s = visited_list_[planning_rng_.below(visited_list_.size())];
  const int a = static_cast<int>(planning_rng_.below(static_cast<std::uint64_t>(q_.num_actions())));
  const double bonus = options_.kappa * std::sqrt(static_cast<double>(steps_since_tried(s, a)));
  if (det_model_.known(s, a)) {
    const auto& m = det_model_.at(s, a);
    q_update(s, a, m.reward + bonus, m.next_state, m.terminated);
  } else {
    q_update(s, a, bonus, s, false);
  }
}

void DynaQAgent::plan_once() {
  const int na = q_.num_actions();
  switch (options_.model) {
    case PlanningModel::Deterministic: {
      const int pair = det_model_.sample_pair(planning_rng_);
      const int s = pair / na;
      const int a = pair % na;
      const auto& m = det_model_.at(s, a);
      q_update(s, a, m.reward, m.next_state, m.terminated);
      return;
    }
    case PlanningModel::StochasticSample: {
      const int pair = stoch_model_.sample_pair(planning_rng_);
      const int s = pair / na;
      const int a = pair % na;
      const auto& succ = stoch_model_.sample_successor(s, a, planning_rng_);
      q_update(s, a, succ.mean_reward, succ.next_state, succ.terminated);
      return;
    }
    case PlanningModel::StochasticExpected: {
      const int pair = stoch_model_.sample_pair(planning_rng_);
      const int s = pair / na;
      const int a = pair % na;
      const double total = static_cast<double>(stoch_model_.count(s, a));
      double value = 0.0;
      for (const auto& succ : stoch_model_.successors(s, a)) {
        const double boot = succ.terminated ? 0.0 : options_.gamma * q_.max(succ.next_state);
        value += static_cast<double>(succ.count) / total * (succ.mean_reward + boot);
      }
      // The model already averages the noise, so the backup replaces Q (no alpha).
      if (q_(s, a) != value) ++changing_;
      q_(s, a) = value;
      ++updates_;
      return;
    }
  }
}

}  // namespace lookahead::tabular
