#pragma once
/// \file
/// First-order optimisers over a flat parameter vector (Mlp::parameters()),
/// gradient-norm clipping and learning-rate schedules. Option structs have
/// defaults and a validate() that throws Error naming the bad field.

#include <cstdint>

#include <Eigen/Core>

#include <lookahead/dynamics/types.hpp>

namespace lookahead::nn {

/// Adam with bias correction; weight_decay > 0 gives AdamW (decoupled:
/// p -= lr * wd * p, not added to the gradient).
struct AdamOptions {
  double learning_rate = 1e-3;
  double beta1 = 0.9;         ///< in [0, 1)
  double beta2 = 0.999;       ///< in [0, 1)
  double epsilon = 1e-8;      ///< > 0
  double weight_decay = 0.0;  ///< >= 0, decoupled
  void validate() const;
};

/// Everything Adam changes besides the parameters: what a checkpoint must keep
/// so that a resumed run takes exactly the steps an uninterrupted one would.
struct AdamState {
  Vec m;                     ///< first-moment estimate (num_parameters)
  Vec v;                     ///< second-moment estimate (num_parameters)
  std::int64_t t = 0;        ///< steps taken
  double beta1_power = 1.0;  ///< beta1^t
  double beta2_power = 1.0;  ///< beta2^t
};

class Adam {
 public:
  /// State for `num_parameters` parameters; Error if the options are invalid.
  Adam(Eigen::Index num_parameters, const AdamOptions& options = {});
  /// One update of `parameters` from `gradients` (both num_parameters long;
  /// Error otherwise) with the current learning rate.
  void step(Eigen::Ref<Vec> parameters, const Eigen::Ref<const Vec>& gradients);
  /// For schedules: the rate used by the next step(); Error if < 0 or not finite.
  void set_learning_rate(double learning_rate);
  double learning_rate() const { return options_.learning_rate; }
  std::int64_t steps() const { return state_.t; }
  Eigen::Index num_parameters() const { return state_.m.size(); }
  const AdamOptions& options() const { return options_; }
  /// The moments, step count and beta powers (for checkpoints).
  const AdamState& state() const { return state_; }
  /// Restores a state taken by state(). Error naming the field if m or v does
  /// not have num_parameters() entries or is not finite, t < 0, or a beta
  /// power is outside [0, 1]; the optimiser is unchanged then.
  void set_state(const AdamState& state);

 private:
  AdamOptions options_;
  // The beta powers are kept as products so they are not recomputed per step.
  AdamState state_;
};

/// SGD with (optionally Nesterov) momentum: v = mu v + g (+ wd p), p -= lr v.
/// Weight decay here is classic L2 added to the gradient.
struct SgdOptions {
  double learning_rate = 1e-2;
  double momentum = 0.9;      ///< in [0, 1)
  double weight_decay = 0.0;  ///< >= 0
  bool nesterov = false;
  void validate() const;
};

class Sgd {
 public:
  Sgd(Eigen::Index num_parameters, const SgdOptions& options = {});
  void step(Eigen::Ref<Vec> parameters, const Eigen::Ref<const Vec>& gradients);
  void set_learning_rate(double learning_rate);
  double learning_rate() const { return options_.learning_rate; }
  const SgdOptions& options() const { return options_; }

 private:
  SgdOptions options_;
  Vec velocity_;
};

/// Scales `gradients` so that its Euclidean norm is at most `max_norm`
/// (Error if max_norm <= 0) and returns the norm before clipping. A
/// non-finite norm is returned and the gradients are left untouched, so the
/// caller can see and skip the step.
double clip_grad_norm(Eigen::Ref<Vec> gradients, double max_norm);

/// Learning rate as a function of the step number t = 0, 1, ...: for
/// t < warmup_steps a linear warm-up base_rate (t + 1) / (warmup_steps + 1);
/// after it, with s = t - warmup_steps,
///   Constant: base_rate;
///   Step:     base_rate * gamma^floor(s / step_size);
///   Cosine:   min_rate + (base_rate - min_rate) (1 + cos(pi min(s, D) / D)) / 2,
///             D = decay_steps.
struct LrSchedule {
  enum class Kind { Constant, Step, Cosine };
  Kind kind = Kind::Constant;
  double base_rate = 1e-3;        ///< > 0
  std::int64_t warmup_steps = 0;  ///< >= 0
  std::int64_t step_size = 1000;  ///< Step: > 0
  double gamma = 0.1;             ///< Step: in (0, 1]
  std::int64_t decay_steps = 1;   ///< Cosine: > 0
  double min_rate = 0.0;          ///< Cosine: in [0, base_rate]
  void validate() const;
  /// The rate at step t (Error if t < 0).
  double rate(std::int64_t t) const;
};

}  // namespace lookahead::nn
