#include <lookahead/rl/tabular/exploration.hpp>

#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::tabular {

Schedule Schedule::constant(double value) {
  Schedule s;
  s.shape = ScheduleShape::Constant;
  s.start = value;
  s.end = value;
  return s;
}

double Schedule::value(double t) const {
  switch (shape) {
    case ScheduleShape::Constant:
      return start;
    case ScheduleShape::Linear:
      return t >= time ? end : start + (end - start) * (t / time);
    case ScheduleShape::Exponential:
      return end + (start - end) * std::exp(-t / time);
    case ScheduleShape::Inverse:
      return end + (start - end) / (1.0 + t / time);
  }
  return start;
}

void Schedule::validate(const std::string& who, double lo, double hi) const {
  if (!(std::isfinite(start) && start >= lo && start <= hi)) {
    throw make_error(who, ": start = ", start, " outside [", lo, ", ", hi, "]");
  }
  if (shape != ScheduleShape::Constant && !(std::isfinite(end) && end >= lo && end <= hi)) {
    throw make_error(who, ": end = ", end, " outside [", lo, ", ", hi, "]");
  }
  if (!(time > 0.0) || !std::isfinite(time)) {
    throw make_error(who, ": time = ", time, " must be finite and > 0");
  }
}

std::string to_string(ScheduleShape shape) {
  switch (shape) {
    case ScheduleShape::Constant:
      return "constant";
    case ScheduleShape::Linear:
      return "linear";
    case ScheduleShape::Exponential:
      return "exp";
    case ScheduleShape::Inverse:
      return "inverse";
  }
  return "unknown";
}

ScheduleShape schedule_shape_from_string(const std::string& name) {
  if (name == "constant") return ScheduleShape::Constant;
  if (name == "linear") return ScheduleShape::Linear;
  if (name == "exp") return ScheduleShape::Exponential;
  if (name == "inverse") return ScheduleShape::Inverse;
  throw make_error("unknown schedule '", name, "' (valid: constant, linear, exp, inverse)");
}

ExplorationOptions ExplorationOptions::epsilon_greedy(double epsilon, TieBreak tie_break) {
  ExplorationOptions o;
  o.epsilon = Schedule::constant(epsilon);
  o.tie_break = tie_break;
  return o;
}

void ExplorationOptions::validate() const {
  epsilon.validate("ExplorationOptions: epsilon", 0.0, 1.0);
  if (!(temperature > 0.0) || !std::isfinite(temperature)) {
    throw make_error("ExplorationOptions: temperature = ", temperature, " must be finite and > 0");
  }
  if (!(bonus >= 0.0) || !std::isfinite(bonus)) {
    throw make_error("ExplorationOptions: bonus = ", bonus, " must be finite and >= 0");
  }
}

std::vector<std::string> exploration_names() {
  return {"greedy",           "epsilon",
          "epsilon-linear",   "epsilon-exp",
          "epsilon-inverse",  "epsilon-linear-step",
          "epsilon-exp-step", "epsilon-inverse-step",
          "boltzmann",        "ucb",
          "optimistic"};
}

ExplorationPreset exploration_preset(const std::string& name) {
  ExplorationPreset p;
  p.name = name;
  if (name == "greedy") {
    p.options = ExplorationOptions::epsilon_greedy(0.0);
    p.description = "greedy, random tie-breaking (epsilon 0)";
    return p;
  }
  if (name == "epsilon") {
    p.options = ExplorationOptions::epsilon_greedy(0.1);
    p.description = "epsilon-greedy, constant epsilon 0.1";
    return p;
  }
  if (name == "optimistic") {
    p.options = ExplorationOptions::epsilon_greedy(0.0);
    p.initial_q = 1.0;  // the largest return on FrozenLake: every untried action looks best
    p.description = "greedy with optimistic initial values Q0 = 1";
    return p;
  }
  if (name == "boltzmann") {
    p.options.kind = ExplorationKind::Boltzmann;
    p.options.temperature = 0.05;
    p.description = "Boltzmann (softmax) with temperature 0.05";
    return p;
  }
  if (name == "ucb") {
    p.options.kind = ExplorationKind::CountBonus;
    p.options.bonus = 0.1;
    p.description = "count bonus Q + 0.1 sqrt(ln N(s) / N(s, a)), untried actions first";
    return p;
  }
  const std::string prefix = "epsilon-";
  if (name.rfind(prefix, 0) == 0) {
    std::string rest = name.substr(prefix.size());
    const bool per_step = rest.size() > 5 && rest.compare(rest.size() - 5, 5, "-step") == 0;
    if (per_step) rest.resize(rest.size() - 5);
    if (rest == "linear" || rest == "exp" || rest == "inverse") {
      Schedule s;
      s.shape = schedule_shape_from_string(rest);
      s.start = 1.0;
      s.end = 0.01;
      s.clock = per_step ? ScheduleClock::Step : ScheduleClock::Episode;
      s.time = per_step ? 2000.0 : 100.0;
      p.options.epsilon = s;
      p.description = "epsilon-greedy, epsilon 1 -> 0.01 (" + rest + ", time " +
                      (per_step ? "2000 steps" : "100 episodes") + ")";
      return p;
    }
  }
  const std::string valid = join(exploration_names());
  throw make_error("unknown exploration '", name, "' (valid: ", valid, ")");
}

Explorer::Explorer(int num_states, int num_actions, const ExplorationOptions& options)
    : options_(options), num_actions_(num_actions) {
  options_.validate();
  if (num_states <= 0) throw make_error("Explorer: num_states = ", num_states, " must be > 0");
  if (num_actions <= 0) throw make_error("Explorer: num_actions = ", num_actions, " must be > 0");
  counts_.assign(static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions), 0);
  state_counts_.assign(static_cast<std::size_t>(num_states), 0);
  weights_.assign(static_cast<std::size_t>(num_actions), 0.0);
}

double Explorer::epsilon() const {
  const auto t = options_.epsilon.clock == ScheduleClock::Episode ? episodes_ : steps_;
  return options_.epsilon.value(static_cast<double>(t));
}

int Explorer::boltzmann(const QTable& q, int s, Rng& rng) {
  // Shifted by the maximum so exp never overflows, whatever the temperature.
  const double top = q.max(s);
  const int na = q.num_actions();
  double total = 0.0;
  for (int a = 0; a < na; ++a) {
    weights_[std::size_t(a)] = std::exp((q(s, a) - top) / options_.temperature);
    total += weights_[std::size_t(a)];
  }
  double u = rng.uniform() * total;
  for (int a = 0; a < na; ++a) {
    if (u < weights_[std::size_t(a)]) return a;
    u -= weights_[std::size_t(a)];
  }
  return na - 1;  // rounding left u at the very end
}

int Explorer::count_bonus(const QTable& q, int s, Rng& rng) const {
  const int na = q.num_actions();
  const double log_n =
      std::log(static_cast<double>(std::max<std::int64_t>(1, state_counts_[std::size_t(s)])));
  int best = 0;
  int ties = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < na; ++a) {
    const std::int64_t n = count(s, a);
    const double score = n == 0 ? std::numeric_limits<double>::infinity()
                                : q(s, a) + options_.bonus * std::sqrt(log_n / double(n));
    if (score > best_score) {
      best = a;
      best_score = score;
      ties = 1;
    } else if (score == best_score) {
      ++ties;
      if (options_.tie_break == TieBreak::Random &&
          rng.below(static_cast<std::uint64_t>(ties)) == 0)
        best = a;
    }
  }
  return best;
}

int Explorer::select(const QTable& q, int s, Rng& rng) {
  int a = 0;
  switch (options_.kind) {
    case ExplorationKind::EpsilonGreedy:
      a = epsilon_greedy(q, s, epsilon(), options_.tie_break, rng);
      break;
    case ExplorationKind::Boltzmann:
      a = boltzmann(q, s, rng);
      break;
    case ExplorationKind::CountBonus:
      a = count_bonus(q, s, rng);
      break;
  }
  ++counts_[static_cast<std::size_t>(s * num_actions_ + a)];
  ++state_counts_[static_cast<std::size_t>(s)];
  ++steps_;
  return a;
}

}  // namespace lookahead::tabular
