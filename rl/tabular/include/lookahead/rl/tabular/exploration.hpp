#pragma once
/// \file
/// Behaviour policies of the tabular agents, each selectable by name:
/// epsilon-greedy with a schedule (constant, linear, exponential, inverse; over
/// episodes or steps), Boltzmann (softmax over Q / temperature) and a count
/// bonus (UCB). Optimistic initial values and the Q baseline are the agent's
/// initial_q; a named preset may set it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/q_table.hpp>

namespace lookahead::tabular {

/// How a scheduled quantity moves from `start` to `end`.
enum class ScheduleShape {
  Constant,     ///< start forever
  Linear,       ///< start + (end - start) min(1, t / time)
  Exponential,  ///< end + (start - end) exp(-t / time)
  Inverse,      ///< end + (start - end) / (1 + t / time)
};

/// What t counts.
enum class ScheduleClock {
  Episode,  ///< finished episodes (0 during the first)
  Step,     ///< real steps taken so far
};

/// A value that changes over training time (epsilon, the planning budget).
struct Schedule {
  ScheduleShape shape = ScheduleShape::Constant;
  double start = 0.1;
  double end = 0.0;
  double time = 100.0;  ///< > 0: the scale of t (episodes or steps)
  ScheduleClock clock = ScheduleClock::Episode;

  static Schedule constant(double value);
  /// The value at time t >= 0.
  double value(double t) const;
  /// Throws Error naming `who`, the bad field and its value (non-finite
  /// values, time <= 0); `lo`/`hi` bound start and end.
  void validate(const std::string& who, double lo, double hi) const;
};

/// "constant", "linear", "exp" or "inverse".
std::string to_string(ScheduleShape shape);
/// Parses the names of to_string; throws Error listing the valid ones.
ScheduleShape schedule_shape_from_string(const std::string& name);

enum class ExplorationKind {
  /// A uniform action with probability epsilon(t), else greedy.
  EpsilonGreedy,
  /// p(a) proportional to exp(Q(s, a) / temperature).
  Boltzmann,
  /// argmax Q(s, a) + c sqrt(ln N(s) / N(s, a)) over real visit counts;
  /// untried actions first.
  CountBonus,
};

struct ExplorationOptions {
  ExplorationKind kind = ExplorationKind::EpsilonGreedy;
  Schedule epsilon = Schedule::constant(0.1);  ///< EpsilonGreedy: values in [0, 1]
  double temperature = 0.1;                    ///< Boltzmann: > 0
  double bonus = 0.1;                          ///< CountBonus: c >= 0
  TieBreak tie_break = TieBreak::Random;       ///< greedy ties (EpsilonGreedy, CountBonus)

  /// Constant epsilon-greedy, the textbook behaviour.
  static ExplorationOptions epsilon_greedy(double epsilon, TieBreak tie_break = TieBreak::Random);
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// A named behaviour: its options and, for "optimistic", the initial Q it needs.
struct ExplorationPreset {
  std::string name;
  ExplorationOptions options;
  std::optional<double> initial_q;  ///< set by presets that rely on it
  std::string description;
};

/// The names exploration_preset accepts, in the order of the help text.
std::vector<std::string> exploration_names();
/// greedy, epsilon, epsilon-{linear,exp,inverse}[-step] (1 -> 0.01 over 100
/// episodes or 2000 steps), boltzmann, ucb, optimistic (greedy with Q0 = 1).
/// Unknown names throw Error listing the valid ones.
ExplorationPreset exploration_preset(const std::string& name);

/// The mutable side of a behaviour policy: visit counts and the clocks of the
/// schedules. One per agent; draws come from the caller's acting stream.
class Explorer {
 public:
  Explorer(int num_states, int num_actions, const ExplorationOptions& options);

  /// The behaviour action in s; counts it as a real visit of (s, a) and a step.
  int select(const QTable& q, int s, Rng& rng);
  void end_episode() { ++episodes_; }
  /// epsilon(t) now (EpsilonGreedy).
  double epsilon() const;
  std::int64_t steps() const { return steps_; }
  std::int64_t episodes() const { return episodes_; }
  /// Real visits of (s, a) so far.
  std::int64_t count(int s, int a) const {
    return counts_[static_cast<std::size_t>(s * num_actions_ + a)];
  }
  const ExplorationOptions& options() const { return options_; }

 private:
  int boltzmann(const QTable& q, int s, Rng& rng);
  int count_bonus(const QTable& q, int s, Rng& rng) const;

  ExplorationOptions options_;
  int num_actions_;
  std::vector<std::int64_t> counts_;
  std::vector<std::int64_t> state_counts_;
  std::vector<double> weights_;  // Boltzmann scratch, one per action
  std::int64_t steps_ = 0;
  std::int64_t episodes_ = 0;
};

}  // namespace lookahead::tabular
