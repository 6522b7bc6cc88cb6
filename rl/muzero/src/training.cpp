#include <lookahead/rl/muzero/training.hpp>

#include <cmath>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/losses.hpp>

namespace lookahead::muzero {

namespace {

void check_weight(const char* field, double w) {
  if (!(w >= 0.0 && std::isfinite(w)))
    throw make_error("TrainingOptions: ", field, " = ", w, " must be finite and >= 0");
}

void check_batch(const MuZeroNetworks& net, const Batch& batch) {
  const int k_steps = batch.unroll_steps();
  const Eigen::Index b = batch.observations.cols();
  if (b == 0) throw make_error("unrolled_loss: empty batch");
  if (k_steps < 1) throw make_error("unrolled_loss: batch has no unroll steps");
  if (batch.observations.rows() != net.observation_size())
    throw make_error("unrolled_loss: observations have ", batch.observations.rows(),
                     " rows, the representation takes ", net.observation_size());
  if (batch.actions.cols() != b || batch.target_values.rows() != k_steps + 1 ||
      batch.target_values.cols() != b || batch.target_rewards.rows() != k_steps + 1 ||
      batch.target_rewards.cols() != b ||
      batch.target_policies.size() != static_cast<std::size_t>(k_steps + 1))
    throw make_error("unrolled_loss: batch targets do not match ", k_steps, " steps x ", b,
                     " samples");
  for (const Mat& pi : batch.target_policies)
    if (pi.rows() != net.num_actions() || pi.cols() != b)
      throw make_error("unrolled_loss: a policy target is ", pi.rows(), " x ", pi.cols(),
                       ", expected ", net.num_actions(), " x ", b);
}

// Loss of one scalar-or-categorical head against scalar targets; `grad` gets dloss/doutput.
double head_loss(const Mat& output, const Eigen::Ref<const Vec>& targets, int support,
                 double epsilon, Mat& grad) {
  if (support == 0) return nn::mse(output, targets.transpose(), &grad);
  const nn::CategoricalSupport s{.support_size = support, .epsilon = epsilon};
  return nn::softmax_cross_entropy(output, s.encode(targets), &grad);
}

}  // namespace

void TrainingOptions::validate() const {
  check_weight("policy_loss_weight", policy_loss_weight);
  check_weight("value_loss_weight", value_loss_weight);
  check_weight("reward_loss_weight", reward_loss_weight);
  if (!(dynamics_gradient_scale >= 0.0 && dynamics_gradient_scale <= 1.0))
    throw make_error("TrainingOptions: dynamics_gradient_scale = ", dynamics_gradient_scale,
                     " must be in [0, 1]");
  if (!(max_gradient_norm > 0.0))
    throw make_error("TrainingOptions: max_gradient_norm = ", max_gradient_norm, " must be > 0");
  adam.validate();
  if (schedule) schedule->validate();
}

LossParts unrolled_loss(MuZeroNetworks& net, const Batch& batch, const TrainingOptions& options,
                        bool compute_gradients) {
  check_batch(net, batch);
  const int k_steps = batch.unroll_steps();
  const auto steps = static_cast<std::size_t>(k_steps) + 1;
  const int latent = net.latent_size();
  const int actions = net.num_actions();
  const int reward_rows = net.reward_outputs();
  const int value_rows = net.value_outputs();
  const Eigen::Index b = batch.batch_size();
  const MuZeroNetworksOptions& no = net.options();

  // Forward, keeping every step's inputs: the MLPs cache only their last
  // forward, so backward recomputes each step's forward from these.
  std::vector<Mat> raw(steps), scaled(steps), dyn_in(steps), reward_out(steps), pred_out(steps);
  raw[0] = net.representation().forward(batch.observations);
  scaled[0] = min_max_scale(raw[0]);
  for (std::size_t k = 1; k < steps; ++k) {
    dyn_in[k] =
        net.dynamics_input(scaled[k - 1], batch.actions.row(Eigen::Index(k) - 1).transpose());
    const Mat& out = net.dynamics_net().forward(dyn_in[k]);
    raw[k] = out.topRows(latent);
    reward_out[k] = out.bottomRows(reward_rows);
    scaled[k] = min_max_scale(raw[k]);
  }

  LossParts parts;
  std::vector<Mat> d_pred(steps), d_reward(steps);
  Mat grad_policy, grad_value, grad_reward;
  for (std::size_t k = 0; k < steps; ++k) {
    const double w = k == 0 ? 1.0 : 1.0 / static_cast<double>(k_steps);
    pred_out[k] = net.prediction().forward(scaled[k]);
    const auto ki = static_cast<Eigen::Index>(k);
    const double lp = nn::softmax_cross_entropy(pred_out[k].topRows(actions),
                                                batch.target_policies[k], &grad_policy);
    const double lv =
        head_loss(pred_out[k].bottomRows(value_rows), batch.target_values.row(ki).transpose(),
                  no.value_support, no.support_epsilon, grad_value);
    parts.policy += w * lp;
    parts.value += w * lv;
    d_pred[k].resize(actions + value_rows, b);
    d_pred[k].topRows(actions) = (w * options.policy_loss_weight) * grad_policy;
    d_pred[k].bottomRows(value_rows) = (w * options.value_loss_weight) * grad_value;
    if (k > 0) {
      const double lr = head_loss(reward_out[k], batch.target_rewards.row(ki).transpose(),
                                  no.reward_support, no.support_epsilon, grad_reward);
      parts.reward += w * lr;
      d_reward[k] = (w * options.reward_loss_weight) * grad_reward;
    }
  }
  parts.total = options.policy_loss_weight * parts.policy +
                options.value_loss_weight * parts.value + options.reward_loss_weight * parts.reward;
  if (!compute_gradients) return parts;

  net.representation().zero_grad();
  net.dynamics_net().zero_grad();
  net.prediction().zero_grad();
  // Backward through time: ds is dL/d(scaled latent k) from the steps after k.
  Mat ds = Mat::Zero(latent, b);
  Mat d_out(latent + reward_rows, b);
  for (std::size_t k = steps; k-- > 0;) {
    net.prediction().forward(scaled[k]);
    ds += net.prediction().backward(d_pred[k]);
    const Mat d_raw = min_max_scale_backward(raw[k], ds);
    if (k > 0) {
      net.dynamics_net().forward(dyn_in[k]);
      d_out.topRows(latent) = d_raw;
      d_out.bottomRows(reward_rows) = d_reward[k];
      ds = options.dynamics_gradient_scale * net.dynamics_net().backward(d_out).topRows(latent);
    } else {
      net.representation().forward(batch.observations);
      net.representation().backward(d_raw);
    }
  }
  parts.gradient_norm = std::sqrt(net.representation().gradients().squaredNorm() +
                                  net.dynamics_net().gradients().squaredNorm() +
                                  net.prediction().gradients().squaredNorm());
  return parts;
}

namespace {

AdamState zero_adam(Eigen::Index n) {
  AdamState a;
  a.m = Vec::Zero(n);
  a.v = Vec::Zero(n);
  return a;
}

// nn::Adam::step, on state the checkpoint can see.
void adam_step(AdamState& a, const nn::AdamOptions& o, double lr, Eigen::Ref<Vec> parameters,
               const Eigen::Ref<const Vec>& gradients) {
  ++a.t;
  a.beta1_power *= o.beta1;
  a.beta2_power *= o.beta2;
  a.m = o.beta1 * a.m + (1.0 - o.beta1) * gradients;
  a.v = o.beta2 * a.v + (1.0 - o.beta2) * gradients.cwiseAbs2();
  const double c1 = 1.0 - a.beta1_power;
  const double c2 = 1.0 - a.beta2_power;
  if (o.weight_decay > 0.0) parameters *= 1.0 - lr * o.weight_decay;
  parameters.array() -= lr * (a.m.array() / c1) / ((a.v.array() / c2).sqrt() + o.epsilon);
}

void check_adam(const char* which, const AdamState& a, Eigen::Index n) {
  if (a.m.size() != n || a.v.size() != n)
    throw make_error("Learner::set_state: ", which, " moments have ", a.m.size(), " and ",
                     a.v.size(), " entries, the network has ", n, " parameters");
  if (a.t < 0) throw make_error("Learner::set_state: ", which, " step count ", a.t, " < 0");
}

}  // namespace

Learner::Learner(MuZeroNetworks& networks, TrainingOptions options)
    : networks_(networks), options_((options.validate(), std::move(options))) {
  state_.representation = zero_adam(networks.representation().num_parameters());
  state_.dynamics = zero_adam(networks.dynamics_net().num_parameters());
  state_.prediction = zero_adam(networks.prediction().num_parameters());
}

void Learner::set_state(const LearnerState& state) {
  if (state.steps < 0) throw make_error("Learner::set_state: steps = ", state.steps, " < 0");
  check_adam("representation", state.representation, networks_.representation().num_parameters());
  check_adam("dynamics", state.dynamics, networks_.dynamics_net().num_parameters());
  check_adam("prediction", state.prediction, networks_.prediction().num_parameters());
  state_ = state;
}

LossParts Learner::train_step(const Batch& batch) {
  LossParts parts = unrolled_loss(networks_, batch, options_, true);
  if (!std::isfinite(parts.total) || !std::isfinite(parts.gradient_norm)) return parts;
  // One clip over all three networks, as if their parameters were one vector.
  const double scale = parts.gradient_norm > options_.max_gradient_norm
                           ? options_.max_gradient_norm / parts.gradient_norm
                           : 1.0;
  const double rate =
      options_.schedule ? options_.schedule->rate(state_.steps) : options_.adam.learning_rate;
  const auto update = [&](nn::Mlp& mlp, AdamState& adam) {
    mlp.gradients() *= scale;
    adam_step(adam, options_.adam, rate, mlp.parameters(), mlp.gradients());
  };
  update(networks_.representation(), state_.representation);
  update(networks_.dynamics_net(), state_.dynamics);
  update(networks_.prediction(), state_.prediction);
  ++state_.steps;
  parts.applied = true;
  return parts;
}

}  // namespace lookahead::muzero
