#include <lookahead/rl/muzero/training.hpp>

#include <cmath>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/rl/nn/losses.hpp>

namespace lookahead::muzero {

namespace {

void check_weight(const char* field, double w) {
  if (!(w >= 0.0 && std::isfinite(w)))
    throw make_error("TrainingOptions: ", field, " = ", w, " must be finite and >= 0");
}

void check_batch(const MuZeroNetworks& net, const Batch& batch, bool consistency) {
  // The encoder reads the observations around each transition.
  const char* needs =
      consistency ? "consistency_loss_weight > 0 needs" : "stochastic networks need";
  consistency = consistency || net.stochastic();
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
  if (batch.weights.size() != 0) {
    if (batch.weights.rows() != 1 || batch.weights.cols() != b)
      throw make_error("unrolled_loss: weights are ", batch.weights.rows(), " x ",
                       batch.weights.cols(), ", expected 1 x ", b, " (or empty)");
    if (!batch.weights.allFinite() || (batch.weights.array() < 0.0).any())
      throw make_error("unrolled_loss: weights must be finite and >= 0");
  }
  if (!consistency) return;
  if (batch.next_observations.size() != static_cast<std::size_t>(k_steps) ||
      batch.next_mask.rows() != k_steps || batch.next_mask.cols() != b)
    throw make_error("unrolled_loss: ", needs, " the batch's ", k_steps,
                     " next observations and a ", k_steps, " x ", b, " mask (",
                     batch.next_observations.size(), " and ", batch.next_mask.rows(), " x ",
                     batch.next_mask.cols(), " given)");
  for (const Mat& o : batch.next_observations)
    if (o.rows() != net.observation_size() || o.cols() != b)
      throw make_error("unrolled_loss: a next observation block is ", o.rows(), " x ", o.cols(),
                       ", expected ", net.observation_size(), " x ", b);
}

using RowVec = Eigen::RowVectorXd;

// The mean over the batch of w_b * per_sample_b; `grad` (dmean/doutput of the
// unweighted loss) gets each column scaled by w_b to match.
double weighted_mean(const RowVec& per_sample, const RowVec& weights, Mat& grad) {
  grad.array().rowwise() *= weights.array();
  return (per_sample.array() * weights.array()).sum() / static_cast<double>(per_sample.size());
}

// Cross-entropy; `weights` null: the plain mean (no extra arithmetic), else
// the weighted mean of the per-sample terms (one log-softmax either way).
double cross_entropy_loss(const Eigen::Ref<const Mat>& logits, const Eigen::Ref<const Mat>& targets,
                          Mat& grad, const RowVec* weights) {
  if (!weights) return nn::softmax_cross_entropy(logits, targets, &grad);
  return weighted_mean(nn::softmax_cross_entropy_terms(logits, targets, &grad), *weights, grad);
}

// Loss of one scalar-or-categorical head against scalar targets; `grad` gets
// dloss/doutput; `weights` as in cross_entropy_loss.
double head_loss(const Mat& output, const Eigen::Ref<const Vec>& targets, int support,
                 double epsilon, Mat& grad, const RowVec* weights) {
  if (support == 0) {
    const double l = nn::mse(output, targets.transpose(), &grad);
    if (!weights) return l;
    const RowVec per_sample =
        (output.rowwise() - targets.transpose()).array().square().matrix().colwise().sum() /
        static_cast<double>(output.rows());
    return weighted_mean(per_sample, *weights, grad);
  }
  const nn::CategoricalSupport s{.support_size = support, .epsilon = epsilon};
  const Mat encoded = s.encode(targets);
  return cross_entropy_loss(output, encoded, grad, weights);
}

}  // namespace

void TrainingOptions::validate() const {
  check_weight("policy_loss_weight", policy_loss_weight);
  check_weight("value_loss_weight", value_loss_weight);
  check_weight("reward_loss_weight", reward_loss_weight);
  check_weight("consistency_loss_weight", consistency_loss_weight);
  check_weight("chance_loss_weight", chance_loss_weight);
  check_weight("commitment_loss_weight", commitment_loss_weight);
  if (!(dynamics_gradient_scale >= 0.0 && dynamics_gradient_scale <= 1.0))
    throw make_error("TrainingOptions: dynamics_gradient_scale = ", dynamics_gradient_scale,
                     " must be in [0, 1]");
  if (!(max_gradient_norm > 0.0))
    throw make_error("TrainingOptions: max_gradient_norm = ", max_gradient_norm, " must be > 0");
  adam.validate();
  if (schedule) schedule->validate();
  if (shards < 1 || shards > kMaxTrainingShards)
    throw make_error("TrainingOptions: shards = ", shards, " must be in [1, ", kMaxTrainingShards,
                     "]");
  if (threads < 1 || threads > kMaxTrainingShards)
    throw make_error("TrainingOptions: threads = ", threads, " must be in [1, ", kMaxTrainingShards,
                     "]");
}

LossParts unrolled_loss(MuZeroNetworks& net, const Batch& batch, const TrainingOptions& options,
                        bool compute_gradients) {
  const bool consistency = options.consistency_loss_weight > 0.0;
  check_batch(net, batch, consistency);
  const int k_steps = batch.unroll_steps();
  const auto steps = static_cast<std::size_t>(k_steps) + 1;
  const int latent = net.latent_size();
  const int actions = net.num_actions();
  const int reward_rows = net.reward_outputs();
  const int value_rows = net.value_outputs();
  const Eigen::Index b = batch.batch_size();
  const MuZeroNetworksOptions& no = net.options();

  // Forward. An MLP caches only its last forward, so each step's cache is
  // swapped out into its own slot and back in for that step's backward
  // (the numbers a recomputed forward would give, without the work).
  std::vector<Mat> raw(steps), scaled(steps), reward_out(steps), pred_out(steps);
  nn::Mlp::ForwardCache representation_cache;
  std::vector<nn::Mlp::ForwardCache> dynamics_cache(steps), prediction_cache(steps);
  raw[0] = net.representation().forward(batch.observations);
  net.representation().swap_cache(representation_cache);
  scaled[0] = min_max_scale(raw[0]);
  const bool stochastic = net.stochastic();
  const int outcomes = net.num_chance_outcomes();
  // Stochastic networks: the encoder over [o_{t+k-1}; o_{t+k}] for every
  // step at once (block k - 1), its softmax and the one-hot of its argmax.
  std::vector<Mat> as_raw(steps), as_scaled(steps), as_out(steps);
  std::vector<nn::Mlp::ForwardCache> as_dynamics_cache(steps), as_prediction_cache(steps);
  Mat code_probabilities, codes;
  if (stochastic) {
    const Eigen::Index obs = batch.observations.rows();
    Mat around(2 * obs, k_steps * b);
    for (int k = 0; k < k_steps; ++k) {
      around.block(0, k * b, obs, b) =
          k == 0 ? batch.observations : batch.next_observations[static_cast<std::size_t>(k - 1)];
      around.block(obs, k * b, obs, b) = batch.next_observations[static_cast<std::size_t>(k)];
    }
    code_probabilities = nn::softmax(net.encoder().forward(around));
    codes = Mat::Zero(outcomes, k_steps * b);
    for (Eigen::Index j = 0; j < codes.cols(); ++j) {
      Eigen::Index best = 0;
      code_probabilities.col(j).maxCoeff(&best);
      codes(best, j) = 1.0;
    }
  }
  for (std::size_t k = 1; k < steps; ++k) {
    const auto ki = static_cast<Eigen::Index>(k);
    Mat in;
    if (stochastic) {
      as_raw[k] = net.afterstate_dynamics().forward(
          net.dynamics_input(scaled[k - 1], batch.actions.row(ki - 1).transpose()));
      net.afterstate_dynamics().swap_cache(as_dynamics_cache[k]);
      as_scaled[k] = min_max_scale(as_raw[k]);
      as_out[k] = net.afterstate_prediction().forward(as_scaled[k]);
      net.afterstate_prediction().swap_cache(as_prediction_cache[k]);
      in = net.chance_input(as_scaled[k], codes.middleCols((ki - 1) * b, b));
    } else {
      in = net.dynamics_input(scaled[k - 1], batch.actions.row(ki - 1).transpose());
    }
    const Mat& out = net.dynamics_net().forward(in);
    raw[k] = out.topRows(latent);
    reward_out[k] = out.bottomRows(reward_rows);
    net.dynamics_net().swap_cache(dynamics_cache[k]);
    scaled[k] = min_max_scale(raw[k]);
  }

  // Importance weights all 1 (or none): the plain means, bit for bit.
  const bool weighted = batch.weights.size() != 0 && (batch.weights.array() != 1.0).any();
  const RowVec weights = weighted ? RowVec(batch.weights.row(0)) : RowVec();
  const RowVec* w_ptr = weighted ? &weights : nullptr;

  LossParts parts;
  std::vector<Mat> d_pred(steps), d_reward(steps);
  Mat grad_policy, grad_value, grad_reward;
  for (std::size_t k = 0; k < steps; ++k) {
    const double w = k == 0 ? 1.0 : 1.0 / static_cast<double>(k_steps);
    pred_out[k] = net.prediction().forward(scaled[k]);
    net.prediction().swap_cache(prediction_cache[k]);
    const auto ki = static_cast<Eigen::Index>(k);
    const double lp = cross_entropy_loss(pred_out[k].topRows(actions), batch.target_policies[k],
                                         grad_policy, w_ptr);
    const double lv =
        head_loss(pred_out[k].bottomRows(value_rows), batch.target_values.row(ki).transpose(),
                  no.value_support, no.support_epsilon, grad_value, w_ptr);
    if (k == 0)
      parts.value_errors = (net.decode_value(pred_out[0].bottomRows(value_rows)) -
                            batch.target_values.row(0).transpose())
                               .cwiseAbs();
    parts.policy += w * lp;
    parts.value += w * lv;
    d_pred[k].resize(actions + value_rows, b);
    d_pred[k].topRows(actions) = (w * options.policy_loss_weight) * grad_policy;
    d_pred[k].bottomRows(value_rows) = (w * options.value_loss_weight) * grad_value;
    if (k > 0) {
      const double lr = head_loss(reward_out[k], batch.target_rewards.row(ki).transpose(),
                                  no.reward_support, no.support_epsilon, grad_reward, w_ptr);
      parts.reward += w * lr;
      d_reward[k] = (w * options.reward_loss_weight) * grad_reward;
    }
  }
  // Stochastic networks: the afterstate's Q against z_{t+k-1}, σ against the
  // code and the commitment term, the outcome terms masked past the end.
  std::vector<Mat> d_afterstate(steps);
  Mat d_codes;
  if (stochastic) {
    d_codes = Mat::Zero(outcomes, k_steps * b);
    parts.code_counts = Vec::Zero(outcomes);
    for (int k = 0; k < k_steps; ++k)
      for (Eigen::Index j = 0; j < b; ++j)
        if (batch.next_mask(k, j) != 0.0) parts.code_counts += codes.col(k * b + j);
    const double w = 1.0 / static_cast<double>(k_steps);
    Mat grad_sigma;
    for (std::size_t k = 1; k < steps; ++k) {
      const auto ki = static_cast<Eigen::Index>(k);
      RowVec m = batch.next_mask.row(ki - 1);
      const Mat target = codes.middleCols((ki - 1) * b, b).array().rowwise() * m.array();
      const double lq =
          head_loss(as_out[k].bottomRows(value_rows), batch.target_values.row(ki - 1).transpose(),
                    no.value_support, no.support_epsilon, grad_value, w_ptr);
      const double ls = cross_entropy_loss(as_out[k].topRows(outcomes), target, grad_sigma, w_ptr);
      parts.afterstate_value += w * lq;
      parts.chance += w * ls;
      d_afterstate[k].resize(outcomes + value_rows, b);
      d_afterstate[k].topRows(outcomes) = (w * options.chance_loss_weight) * grad_sigma;
      d_afterstate[k].bottomRows(value_rows) = (w * options.value_loss_weight) * grad_value;
      if (weighted) m.array() *= weights.array();
      const Mat diff =
          code_probabilities.middleCols((ki - 1) * b, b) - codes.middleCols((ki - 1) * b, b);
      const RowVec per_sample = diff.array().square().colwise().sum();
      parts.commitment += w * (per_sample.array() * m.array()).sum() / static_cast<double>(b);
      if (compute_gradients)
        d_codes.middleCols((ki - 1) * b, b) =
            ((w * options.commitment_loss_weight * 2.0 / static_cast<double>(b)) *
             (diff.array().rowwise() * m.array()))
                .matrix();
    }
  }
  // Consistency: every step's target from one forward of the representation
  // over the K blocks side by side (its cache of o_t is swapped out above).
  std::vector<Mat> d_consistency(steps);
  if (consistency) {
    Mat next(batch.observations.rows(), k_steps * b);
    for (int k = 0; k < k_steps; ++k)
      next.middleCols(k * b, b) = batch.next_observations[static_cast<std::size_t>(k)];
    const Mat targets = net.represent(next);
    const double w = 1.0 / static_cast<double>(k_steps);
    for (std::size_t k = 1; k < steps; ++k) {
      const auto ki = static_cast<Eigen::Index>(k);
      const Mat diff = scaled[k] - targets.middleCols((ki - 1) * b, b);
      RowVec m = batch.next_mask.row(ki - 1);
      if (weighted) m.array() *= weights.array();
      const RowVec per_sample = diff.array().square().colwise().sum() / double(latent);
      parts.consistency += w * (per_sample.array() * m.array()).sum() / static_cast<double>(b);
      if (compute_gradients)
        d_consistency[k] =
            ((w * options.consistency_loss_weight * 2.0 / (double(latent) * double(b))) *
             (diff.array().rowwise() * m.array()))
                .matrix();
    }
  }
  parts.total =
      options.policy_loss_weight * parts.policy + options.value_loss_weight * parts.value +
      options.reward_loss_weight * parts.reward +
      options.consistency_loss_weight * parts.consistency +
      options.value_loss_weight * parts.afterstate_value +
      options.chance_loss_weight * parts.chance + options.commitment_loss_weight * parts.commitment;
  if (!compute_gradients) return parts;

  for (nn::Mlp* p : net.parts()) p->zero_grad();
  // Backward through time: ds is dL/d(scaled latent k) from the steps after k.
  Mat ds = Mat::Zero(latent, b);
  Mat d_out(latent + reward_rows, b);
  for (std::size_t k = steps; k-- > 0;) {
    net.prediction().swap_cache(prediction_cache[k]);
    ds += net.prediction().backward(d_pred[k]);
    if (k > 0 && consistency) ds += d_consistency[k];
    const Mat d_raw = min_max_scale_backward(raw[k], ds);
    if (k > 0) {
      net.dynamics_net().swap_cache(dynamics_cache[k]);
      d_out.topRows(latent) = d_raw;
      d_out.bottomRows(reward_rows) = d_reward[k];
      const Mat& d_in = net.dynamics_net().backward(d_out);
      if (stochastic) {
        // Straight through: the code's gradient is the softmax's.
        const auto ki = static_cast<Eigen::Index>(k);
        d_codes.middleCols((ki - 1) * b, b) += d_in.bottomRows(outcomes);
        Mat d_as = d_in.topRows(latent);
        net.afterstate_prediction().swap_cache(as_prediction_cache[k]);
        d_as += net.afterstate_prediction().backward(d_afterstate[k]);
        net.afterstate_dynamics().swap_cache(as_dynamics_cache[k]);
        ds =
            options.dynamics_gradient_scale * net.afterstate_dynamics()
                                                  .backward(min_max_scale_backward(as_raw[k], d_as))
                                                  .topRows(latent);
      } else {
        ds = options.dynamics_gradient_scale * d_in.topRows(latent);
      }
    } else {
      net.representation().swap_cache(representation_cache);
      net.representation().backward(d_raw);
    }
  }
  if (stochastic) {
    // Through the softmax: dL/dlogits = p ⊙ (dL/dp - <dL/dp, p>).
    const RowVec dot = (d_codes.array() * code_probabilities.array()).colwise().sum();
    const Mat d_logits =
        (code_probabilities.array() * (d_codes.array().rowwise() - dot.array())).matrix();
    net.encoder().backward(d_logits);
  }
  double squared = 0.0;
  for (const nn::Mlp* p : net.parts()) squared += p->gradients().squaredNorm();
  parts.gradient_norm = std::sqrt(squared);
  return parts;
}

int reanalyse_value_targets(Batch& batch, const ReplayBuffer& replay, MuZeroNetworks& networks,
                            int count) {
  const int b_size = batch.batch_size();
  if (count < 0 || count > b_size)
    throw make_error("reanalyse_value_targets: count = ", count, " outside [0, ", b_size, "]");
  if (batch.positions.size() != static_cast<std::size_t>(b_size))
    throw make_error("reanalyse_value_targets: ", batch.positions.size(), " positions for ", b_size,
                     " samples");
  const ReplayOptions& o = replay.options();
  const int k_steps = batch.unroll_steps();
  if (batch.target_values.rows() != k_steps + 1 || batch.target_values.cols() != b_size)
    throw make_error("reanalyse_value_targets: target_values are ", batch.target_values.rows(),
                     " x ", batch.target_values.cols(), ", expected ", k_steps + 1, " x ", b_size);
  struct Slot {
    Eigen::Index k, b;
    const Trajectory* trajectory;
    std::size_t t, at;
  };
  std::vector<Slot> slots;
  for (int b = 0; b < count; ++b) {
    const SamplePosition& p = batch.positions[static_cast<std::size_t>(b)];
    if (p.trajectory >= replay.num_trajectories())
      throw make_error("reanalyse_value_targets: trajectory ", p.trajectory, " of ",
                       replay.num_trajectories());
    const Trajectory& tr = replay.trajectory(p.trajectory);
    if (p.step >= tr.steps())
      throw make_error("reanalyse_value_targets: step ", p.step, " of a ", tr.steps(),
                       "-step trajectory");
    for (int k = 0; k <= k_steps; ++k) {
      const std::size_t t = p.step + static_cast<std::size_t>(k);
      if (const auto at = bootstrap_index(tr, t, o.td_steps)) slots.push_back({k, b, &tr, t, *at});
    }
  }
  if (slots.empty()) return 0;
  // One batched forward pass over every bootstrap position.
  Mat inputs(networks.observation_size(), static_cast<Eigen::Index>(slots.size()));
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const Vec x = stack_observations(*slots[i].trajectory, slots[i].at, o.stack_frames);
    if (x.size() != inputs.rows())
      throw make_error("reanalyse_value_targets: a stacked observation has ", x.size(),
                       " entries, the representation takes ", inputs.rows());
    inputs.col(static_cast<Eigen::Index>(i)) = x;
  }
  const Vec values = networks.decode_value(networks.predict(networks.represent(inputs)).value);
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const Slot& s = slots[i];
    batch.target_values(s.k, s.b) = n_step_value_target(*s.trajectory, s.t, o.td_steps, o.discount,
                                                        values(static_cast<Eigen::Index>(i)));
  }
  return static_cast<int>(slots.size());
}

Learner::Learner(MuZeroNetworks& networks, TrainingOptions options)
    : networks_(networks),
      options_((options.validate(), std::move(options))),
      representation_adam_(networks.representation().num_parameters(), options_.adam),
      dynamics_adam_(networks.dynamics_net().num_parameters(), options_.adam),
      prediction_adam_(networks.prediction().num_parameters(), options_.adam) {
  const std::vector<nn::Mlp*> parts = networks.parts();
  for (std::size_t i = MuZeroNetworks::kCoreParts; i < parts.size(); ++i)
    chance_adam_.emplace_back(parts[i]->num_parameters(), options_.adam);
}

LearnerState Learner::state() const {
  return {.steps = steps_,
          .representation = representation_adam_.state(),
          .dynamics = dynamics_adam_.state(),
          .prediction = prediction_adam_.state(),
          .chance = chance_states()};
}

std::vector<nn::AdamState> Learner::chance_states() const {
  std::vector<nn::AdamState> s;
  for (const nn::Adam& a : chance_adam_) s.push_back(a.state());
  return s;
}

void Learner::set_state(const LearnerState& state) {
  if (state.steps < 0) throw make_error("Learner::set_state: steps = ", state.steps, " < 0");
  // Restore into copies first, so a bad state leaves this learner unchanged.
  nn::Adam h = representation_adam_;
  nn::Adam g = dynamics_adam_;
  nn::Adam f = prediction_adam_;
  const auto restore = [](const char* which, nn::Adam& adam, const nn::AdamState& s) {
    try {
      adam.set_state(s);
    } catch (const Error& e) {
      throw make_error("Learner::set_state: ", which, " network: ", e.what());
    }
  };
  restore("representation", h, state.representation);
  restore("dynamics", g, state.dynamics);
  restore("prediction", f, state.prediction);
  if (state.chance.size() != chance_adam_.size())
    throw make_error("Learner::set_state: ", state.chance.size(),
                     " optimiser states of the afterstate and encoder networks, expected ",
                     chance_adam_.size());
  std::vector<nn::Adam> chance = chance_adam_;
  for (std::size_t i = 0; i < chance.size(); ++i)
    restore(MuZeroNetworks::part_name(MuZeroNetworks::kCoreParts + i), chance[i], state.chance[i]);
  chance_adam_ = std::move(chance);
  representation_adam_ = std::move(h);
  dynamics_adam_ = std::move(g);
  prediction_adam_ = std::move(f);
  steps_ = state.steps;
}

namespace {

// Columns [start, start + count) of a batch (what the loss reads).
void batch_columns(const Batch& b, Eigen::Index start, Eigen::Index count, Batch& out) {
  // An optional matrix (weights, mask) stays empty when it is.
  const auto columns = [&](const Mat& from, Mat& to) {
    if (from.size() != 0)
      to = from.middleCols(start, count);
    else
      to.resize(0, 0);
  };
  const auto each = [&](const std::vector<Mat>& from, std::vector<Mat>& to) {
    to.resize(from.size());
    for (std::size_t k = 0; k < from.size(); ++k) columns(from[k], to[k]);
  };
  out.observations = b.observations.middleCols(start, count);
  out.actions = b.actions.middleCols(start, count);
  out.target_values = b.target_values.middleCols(start, count);
  out.target_rewards = b.target_rewards.middleCols(start, count);
  each(b.target_policies, out.target_policies);
  columns(b.weights, out.weights);
  out.positions.clear();
  each(b.next_observations, out.next_observations);
  columns(b.next_mask, out.next_mask);
}

}  // namespace

LossParts Learner::sharded_loss(const Batch& batch, int shards) {
  check_batch(networks_, batch, options_.consistency_loss_weight > 0.0);
  const auto n = static_cast<std::size_t>(shards);
  while (shard_networks_.size() + 1 < n) shard_networks_.push_back(networks_);
  shard_batches_.resize(n);
  const Eigen::Index b = batch.batch_size();
  std::vector<Eigen::Index> start(n + 1, 0);
  for (std::size_t s = 0; s < n; ++s)
    start[s + 1] = start[s] + b / shards + (static_cast<Eigen::Index>(s) < b % shards ? 1 : 0);
  for (std::size_t s = 0; s < n; ++s)
    batch_columns(batch, start[s], start[s + 1] - start[s], shard_batches_[s]);
  const auto net = [&](std::size_t s) -> MuZeroNetworks& {
    return s == 0 ? networks_ : shard_networks_[s - 1];
  };
  const std::vector<nn::Mlp*> main = networks_.parts();
  for (std::size_t s = 1; s < n; ++s) {
    const std::vector<nn::Mlp*> copy = net(s).parts();
    for (std::size_t p = 0; p < main.size(); ++p) copy[p]->parameters() = main[p]->parameters();
  }
  std::vector<LossParts> part(n);
  parallel_for(shards, std::min(options_.threads, shards), [&](int i) {
    const auto s = static_cast<std::size_t>(i);
    part[s] = unrolled_loss(net(s), shard_batches_[s], options_, true);
  });
  // Each shard's loss and gradient are means over its columns: the batch's
  // are their sums weighted by size / b, in shard order.
  LossParts out;
  out.value_errors.resize(b);
  for (std::size_t s = 0; s < n; ++s) {
    const double f = static_cast<double>(start[s + 1] - start[s]) / static_cast<double>(b);
    out.total += f * part[s].total;
    out.policy += f * part[s].policy;
    out.value += f * part[s].value;
    out.reward += f * part[s].reward;
    out.consistency += f * part[s].consistency;
    out.afterstate_value += f * part[s].afterstate_value;
    out.chance += f * part[s].chance;
    out.commitment += f * part[s].commitment;
    if (s == 0)
      out.code_counts = part[s].code_counts;
    else if (part[s].code_counts.size() == out.code_counts.size())
      out.code_counts += part[s].code_counts;
    out.value_errors.segment(start[s], start[s + 1] - start[s]) = part[s].value_errors;
    const std::vector<nn::Mlp*> shard = net(s).parts();
    for (std::size_t p = 0; p < main.size(); ++p) {
      if (s == 0)
        main[p]->gradients() *= f;
      else
        main[p]->gradients() += f * shard[p]->gradients();
    }
  }
  double squared = 0.0;
  for (const nn::Mlp* p : main) squared += p->gradients().squaredNorm();
  out.gradient_norm = std::sqrt(squared);
  return out;
}

LossParts Learner::train_step(const Batch& batch) {
  const int shards = std::min(options_.shards, std::max(1, batch.batch_size()));
  LossParts parts =
      shards == 1 ? unrolled_loss(networks_, batch, options_, true) : sharded_loss(batch, shards);
  if (!std::isfinite(parts.total) || !std::isfinite(parts.gradient_norm)) return parts;
  // One clip over all three networks, as if their parameters were one vector.
  const double scale = parts.gradient_norm > options_.max_gradient_norm
                           ? options_.max_gradient_norm / parts.gradient_norm
                           : 1.0;
  const double rate =
      options_.schedule ? options_.schedule->rate(steps_) : options_.adam.learning_rate;
  const auto update = [&](nn::Mlp& mlp, nn::Adam& adam) {
    mlp.gradients() *= scale;
    adam.set_learning_rate(rate);
    adam.step(mlp.parameters(), mlp.gradients());
  };
  update(networks_.representation(), representation_adam_);
  update(networks_.dynamics_net(), dynamics_adam_);
  update(networks_.prediction(), prediction_adam_);
  const std::vector<nn::Mlp*> nets = networks_.parts();
  for (std::size_t i = 0; i < chance_adam_.size(); ++i)
    update(*nets[MuZeroNetworks::kCoreParts + i], chance_adam_[i]);
  ++steps_;
  parts.applied = true;
  return parts;
}

}  // namespace lookahead::muzero
