#include <lookahead/rl/nn/optimizers.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::nn {

namespace {

void check_rate(const char* who, double rate) {
  if (!(rate >= 0.0) || !std::isfinite(rate))
    throw make_error(who, ": learning_rate = ", rate, " must be finite and >= 0");
}

void check_sizes(const char* who, Eigen::Index state, Eigen::Index params, Eigen::Index grads) {
  if (params != state || grads != state)
    throw make_error(who, "::step: ", params, " parameters and ", grads,
                     " gradients for an optimiser of ", state, " parameters");
}

}  // namespace

void AdamOptions::validate() const {
  check_rate("AdamOptions", learning_rate);
  if (!(beta1 >= 0.0 && beta1 < 1.0))
    throw make_error("AdamOptions: beta1 = ", beta1, " must be in [0, 1)");
  if (!(beta2 >= 0.0 && beta2 < 1.0))
    throw make_error("AdamOptions: beta2 = ", beta2, " must be in [0, 1)");
  if (!(epsilon > 0.0)) throw make_error("AdamOptions: epsilon = ", epsilon, " must be > 0");
  if (!(weight_decay >= 0.0) || !std::isfinite(weight_decay))
    throw make_error("AdamOptions: weight_decay = ", weight_decay, " must be finite and >= 0");
}

Adam::Adam(Eigen::Index num_parameters, const AdamOptions& options) : options_(options) {
  options_.validate();
  if (num_parameters < 0) throw make_error("Adam: num_parameters = ", num_parameters);
  state_.m = Vec::Zero(num_parameters);
  state_.v = Vec::Zero(num_parameters);
}

void Adam::set_learning_rate(double learning_rate) {
  check_rate("Adam", learning_rate);
  options_.learning_rate = learning_rate;
}

void Adam::set_state(const AdamState& state) {
  const Eigen::Index n = num_parameters();
  if (state.m.size() != n)
    throw make_error("Adam::set_state: m has ", state.m.size(), " entries, the optimiser has ", n,
                     " parameters");
  if (state.v.size() != n)
    throw make_error("Adam::set_state: v has ", state.v.size(), " entries, the optimiser has ", n,
                     " parameters");
  if (!state.m.allFinite()) throw make_error("Adam::set_state: m is not finite");
  if (!state.v.allFinite() || (state.v.array() < 0.0).any())
    throw make_error("Adam::set_state: v is not finite and >= 0");
  if (state.t < 0) throw make_error("Adam::set_state: t = ", state.t, " must be >= 0");
  if (!(state.beta1_power >= 0.0 && state.beta1_power <= 1.0))
    throw make_error("Adam::set_state: beta1_power = ", state.beta1_power, " must be in [0, 1]");
  if (!(state.beta2_power >= 0.0 && state.beta2_power <= 1.0))
    throw make_error("Adam::set_state: beta2_power = ", state.beta2_power, " must be in [0, 1]");
  state_ = state;
}

void Adam::step(Eigen::Ref<Vec> parameters, const Eigen::Ref<const Vec>& gradients) {
  AdamState& a = state_;
  check_sizes("Adam", a.m.size(), parameters.size(), gradients.size());
  ++a.t;
  a.beta1_power *= options_.beta1;
  a.beta2_power *= options_.beta2;
  const double b1 = options_.beta1;
  const double b2 = options_.beta2;
  a.m = b1 * a.m + (1.0 - b1) * gradients;
  a.v = b2 * a.v + (1.0 - b2) * gradients.cwiseAbs2();
  // Bias correction folded into the step size and epsilon, as in Kingma & Ba sec. 2.
  const double c1 = 1.0 - a.beta1_power;
  const double c2 = 1.0 - a.beta2_power;
  const double lr = options_.learning_rate;
  if (options_.weight_decay > 0.0) parameters *= 1.0 - lr * options_.weight_decay;
  parameters.array() -= lr * (a.m.array() / c1) / ((a.v.array() / c2).sqrt() + options_.epsilon);
}

void SgdOptions::validate() const {
  check_rate("SgdOptions", learning_rate);
  if (!(momentum >= 0.0 && momentum < 1.0))
    throw make_error("SgdOptions: momentum = ", momentum, " must be in [0, 1)");
  if (!(weight_decay >= 0.0) || !std::isfinite(weight_decay))
    throw make_error("SgdOptions: weight_decay = ", weight_decay, " must be finite and >= 0");
}

Sgd::Sgd(Eigen::Index num_parameters, const SgdOptions& options) : options_(options) {
  options_.validate();
  if (num_parameters < 0) throw make_error("Sgd: num_parameters = ", num_parameters);
  velocity_ = Vec::Zero(num_parameters);
}

void Sgd::set_learning_rate(double learning_rate) {
  check_rate("Sgd", learning_rate);
  options_.learning_rate = learning_rate;
}

void Sgd::step(Eigen::Ref<Vec> parameters, const Eigen::Ref<const Vec>& gradients) {
  check_sizes("Sgd", velocity_.size(), parameters.size(), gradients.size());
  const double mu = options_.momentum;
  const double lr = options_.learning_rate;
  const double wd = options_.weight_decay;
  velocity_ = mu * velocity_ + gradients + wd * parameters;
  if (options_.nesterov) {
    parameters -= lr * (gradients + wd * parameters + mu * velocity_);
  } else {
    parameters -= lr * velocity_;
  }
}

double clip_grad_norm(Eigen::Ref<Vec> gradients, double max_norm) {
  if (!(max_norm > 0.0)) throw make_error("clip_grad_norm: max_norm = ", max_norm, " must be > 0");
  const double norm = gradients.norm();
  if (std::isfinite(norm) && norm > max_norm) gradients *= max_norm / norm;
  return norm;
}

void LrSchedule::validate() const {
  if (!(base_rate > 0.0) || !std::isfinite(base_rate))
    throw make_error("LrSchedule: base_rate = ", base_rate, " must be finite and > 0");
  if (warmup_steps < 0)
    throw make_error("LrSchedule: warmup_steps = ", warmup_steps, " must be >= 0");
  if (kind == Kind::Step) {
    if (step_size <= 0) throw make_error("LrSchedule: step_size = ", step_size, " must be > 0");
    if (!(gamma > 0.0 && gamma <= 1.0))
      throw make_error("LrSchedule: gamma = ", gamma, " must be in (0, 1]");
  }
  if (kind == Kind::Cosine) {
    if (decay_steps <= 0)
      throw make_error("LrSchedule: decay_steps = ", decay_steps, " must be > 0");
    if (!(min_rate >= 0.0 && min_rate <= base_rate))
      throw make_error("LrSchedule: min_rate = ", min_rate,
                       " must be in [0, base_rate = ", base_rate, "]");
  }
}

double LrSchedule::rate(std::int64_t t) const {
  validate();
  if (t < 0) throw make_error("LrSchedule::rate: step ", t, " must be >= 0");
  // Warm-up reaches base_rate at t = warmup_steps, never 0 at t = 0 (a wasted step).
  if (t < warmup_steps)
    return base_rate * static_cast<double>(t + 1) / static_cast<double>(warmup_steps + 1);
  const std::int64_t s = t - warmup_steps;
  switch (kind) {
    case Kind::Constant:
      return base_rate;
    case Kind::Step:
      return base_rate * std::pow(gamma, static_cast<double>(s / step_size));
    case Kind::Cosine: {
      const double frac =
          static_cast<double>(std::min(s, decay_steps)) / static_cast<double>(decay_steps);
      return min_rate + (base_rate - min_rate) * 0.5 * (1.0 + std::cos(std::numbers::pi * frac));
    }
  }
  return base_rate;
}

}  // namespace lookahead::nn
