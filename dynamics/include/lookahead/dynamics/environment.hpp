#pragma once
/// \file
/// The Environment interface: Gymnasium's reset/step semantics in C++.
///
/// `reset(seed)` must come before the first `step`. A step returns the new
/// observation, the reward, and the two separate end flags: `terminated` (the
/// task's own end, e.g. the pole fell) and `truncated` (a time limit, added
/// by the TimeLimit wrapper). Discrete actions are passed as a one-element
/// vector holding the action index.

#include <cstdint>
#include <memory>
#include <string>

#include <lookahead/dynamics/types.hpp>

namespace lookahead {

/// What `Environment::step` returns.
struct Step {
  Vec observation;
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
};

/// Discrete{n} (actions 0..n-1, passed as a one-element vector) or Box{low, high}.
struct ActionSpace {
  enum class Kind { Discrete, Box };
  Kind kind = Kind::Discrete;
  int n = 0;  ///< number of actions (Discrete)
  Vec low;    ///< lower bounds (Box)
  Vec high;   ///< upper bounds (Box)

  static ActionSpace discrete(int n);
  static ActionSpace box(Vec low, Vec high);
  bool is_discrete() const { return kind == Kind::Discrete; }
  /// Length of an action vector: 1 for Discrete, low.size() for Box.
  int dim() const { return is_discrete() ? 1 : static_cast<int>(low.size()); }
  /// "Discrete(4)" or "Box([-2], [2])".
  std::string describe() const;
  /// Throws Error naming `who` when the action has the wrong size, is not
  /// finite, or (Discrete) is not an integer in [0, n). Box actions outside the
  /// bounds are accepted: environments clip them as Gymnasium does.
  void validate(const Vec& action, const std::string& who) const;
};

/// A world with Gymnasium semantics. Implementations are copyable through
/// `clone()`, which copies the full state including the random generator, so a
/// search can branch from any point.
class Environment {
 public:
  virtual ~Environment() = default;

  /// Starts an episode; the seed fixes every random draw of the episode.
  virtual Vec reset(std::uint64_t seed) = 0;
  /// Advances one step. Throws Error on a malformed action or before `reset`.
  virtual Step step(const Vec& action) = 0;
  virtual ActionSpace action_space() const = 0;
  /// Length of an observation vector.
  virtual int observation_dim() const = 0;
  /// The observation of the current state (what reset/step would return).
  virtual Vec observation() const = 0;
  /// The underlying simulator state (e.g. (theta, thetadot) for Pendulum).
  virtual Vec state() const = 0;
  /// Overwrites the simulator state (validated: size, finiteness, range).
  virtual void set_state(const Vec& state) = 0;
  virtual std::unique_ptr<Environment> clone() const = 0;
  /// Gymnasium-style id, e.g. "Pendulum-v1".
  virtual std::string name() const = 0;
  /// Steps taken since reset (counted by every environment, used by TimeLimit).
  virtual int elapsed_steps() const = 0;
};

/// Gymnasium's TimeLimit wrapper: sets `truncated` on the step that reaches
/// `max_steps` since reset. Termination is passed through unchanged.
class TimeLimit final : public Environment {
 public:
  TimeLimit(std::unique_ptr<Environment> inner, int max_steps);

  Vec reset(std::uint64_t seed) override;
  Step step(const Vec& action) override;
  ActionSpace action_space() const override { return inner_->action_space(); }
  int observation_dim() const override { return inner_->observation_dim(); }
  Vec observation() const override { return inner_->observation(); }
  Vec state() const override { return inner_->state(); }
  void set_state(const Vec& state) override { inner_->set_state(state); }
  std::unique_ptr<Environment> clone() const override;
  std::string name() const override { return inner_->name(); }
  int elapsed_steps() const override { return elapsed_; }

  int max_steps() const { return max_steps_; }
  Environment& inner() { return *inner_; }
  const Environment& inner() const { return *inner_; }

 private:
  std::unique_ptr<Environment> inner_;
  int max_steps_;
  int elapsed_ = 0;
};

/// Turns a discrete observation (one element holding an index in
/// [0, num_values), as FrozenLake gives) into a one-hot vector of num_values,
/// the input a network wants. Everything else, state() included, passes through.
class OneHotObservation final : public Environment {
 public:
  /// Error if `inner` is null, its observation has more than one element, or
  /// num_values < 1.
  OneHotObservation(std::unique_ptr<Environment> inner, int num_values);

  Vec reset(std::uint64_t seed) override;
  Step step(const Vec& action) override;
  ActionSpace action_space() const override { return inner_->action_space(); }
  int observation_dim() const override { return num_values_; }
  Vec observation() const override;
  Vec state() const override { return inner_->state(); }
  void set_state(const Vec& state) override { inner_->set_state(state); }
  std::unique_ptr<Environment> clone() const override;
  std::string name() const override { return inner_->name(); }
  int elapsed_steps() const override { return inner_->elapsed_steps(); }

  int num_values() const { return num_values_; }
  /// The one-hot vector of an inner observation; Error naming the value when
  /// it is not a whole number in [0, num_values).
  Vec encode(const Vec& inner_observation) const;

 private:
  std::unique_ptr<Environment> inner_;
  int num_values_;
};

}  // namespace lookahead
