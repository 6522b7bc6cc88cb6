#include <lookahead/rl/muzero/replay_buffer.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::muzero {

void Trajectory::validate(int observation_size, int num_actions) const {
  const std::size_t t = actions.size();
  if (t == 0) throw make_error("Trajectory: no steps");
  if (observations.size() != t + 1)
    throw make_error("Trajectory: ", observations.size(), " observations for ", t,
                     " actions (expected ", t + 1, ", the last where it stopped)");
  if (rewards.size() != t)
    throw make_error("Trajectory: ", rewards.size(), " rewards for ", t, " actions");
  if (root_values.size() != t)
    throw make_error("Trajectory: ", root_values.size(), " root values for ", t, " actions");
  if (policies.size() != t)
    throw make_error("Trajectory: ", policies.size(), " policies for ", t, " actions");
  for (std::size_t i = 0; i <= t; ++i) {
    if (observations[i].size() != observation_size)
      throw make_error("Trajectory: observation ", i, " has ", observations[i].size(),
                       " entries, expected ", observation_size);
    if (!observations[i].allFinite())
      throw make_error("Trajectory: observation ", i, " is not finite");
  }
  for (std::size_t i = 0; i < t; ++i) {
    if (actions[i] < 0 || actions[i] >= num_actions)
      throw make_error("Trajectory: action ", i, " = ", actions[i], " outside [0, ", num_actions,
                       ")");
    if (!std::isfinite(rewards[i]))
      throw make_error("Trajectory: reward ", i, " = ", rewards[i], " is not finite");
    if (!std::isfinite(root_values[i]))
      throw make_error("Trajectory: root value ", i, " = ", root_values[i], " is not finite");
    if (policies[i].size() != num_actions)
      throw make_error("Trajectory: policy ", i, " has ", policies[i].size(), " entries, expected ",
                       num_actions);
    if (!policies[i].allFinite() || (policies[i].array() < 0.0).any())
      throw make_error("Trajectory: policy ", i, " is not a distribution");
  }
  if (!std::isfinite(final_value))
    throw make_error("Trajectory: final_value = ", final_value, " is not finite");
}

double n_step_value_target(const Trajectory& trajectory, std::size_t t, int td_steps,
                           double discount) {
  const std::size_t end = trajectory.steps();
  if (t >= end) return 0.0;
  const std::size_t n = static_cast<std::size_t>(td_steps);
  const std::size_t stop = std::min(t + n, end);
  double z = 0.0;
  double g = 1.0;
  for (std::size_t i = t; i < stop; ++i) {
    z += g * trajectory.rewards[i];
    g *= discount;
  }
  // g is now gamma^(stop - t).
  if (t + n < end)
    z += g * trajectory.root_values[t + n];
  else if (!trajectory.terminated)
    z += g * trajectory.final_value;
  return z;
}

Vec stack_observations(const Trajectory& trajectory, std::size_t t, int frames) {
  if (t >= trajectory.observations.size())
    throw make_error("stack_observations: step ", t, " outside ", trajectory.observations.size(),
                     " observations");
  if (frames < 1) throw make_error("stack_observations: frames = ", frames, " must be >= 1");
  const Eigen::Index d = trajectory.observations[t].size();
  Vec out(d * frames);
  for (int f = 0; f < frames; ++f) {
    const std::ptrdiff_t back = frames - 1 - f;
    const std::size_t i =
        static_cast<std::ptrdiff_t>(t) >= back ? t - static_cast<std::size_t>(back) : 0;
    out.segment(d * f, d) = trajectory.observations[i];
  }
  return out;
}

void ReplayOptions::validate() const {
  if (unroll_steps < 1)
    throw make_error("ReplayOptions: unroll_steps = ", unroll_steps, " must be >= 1");
  if (td_steps < 1) throw make_error("ReplayOptions: td_steps = ", td_steps, " must be >= 1");
  if (!(discount >= 0.0 && discount <= 1.0))
    throw make_error("ReplayOptions: discount = ", discount, " must be in [0, 1]");
  if (stack_frames < 1)
    throw make_error("ReplayOptions: stack_frames = ", stack_frames, " must be >= 1");
  if (capacity_steps < 1)
    throw make_error("ReplayOptions: capacity_steps = ", capacity_steps, " must be >= 1");
}

ReplayBuffer::ReplayBuffer(int observation_size, int num_actions, ReplayOptions options,
                           std::uint64_t seed)
    : observation_size_(observation_size),
      num_actions_(num_actions),
      options_(options),
      rng_(seed) {
  options_.validate();
  if (observation_size_ <= 0)
    throw make_error("ReplayBuffer: observation_size = ", observation_size_, " must be > 0");
  if (num_actions_ < 1)
    throw make_error("ReplayBuffer: num_actions = ", num_actions_, " must be >= 1");
}

void ReplayBuffer::add(Trajectory trajectory) {
  trajectory.validate(observation_size_, num_actions_);
  num_steps_ += static_cast<std::int64_t>(trajectory.steps());
  trajectories_.push_back(std::move(trajectory));
  while (trajectories_.size() > 1 && num_steps_ > options_.capacity_steps) {
    num_steps_ -= static_cast<std::int64_t>(trajectories_.front().steps());
    trajectories_.pop_front();
  }
}

Batch ReplayBuffer::sample(int batch_size) {
  if (batch_size < 1) throw make_error("ReplayBuffer::sample: batch_size = ", batch_size);
  if (num_steps_ == 0) throw make_error("ReplayBuffer::sample: the buffer is empty");
  // Cumulative step counts: a uniform step index maps to its trajectory by
  // binary search, so every stored position is equally likely.
  std::vector<std::int64_t> ends(trajectories_.size());
  std::int64_t total = 0;
  for (std::size_t i = 0; i < trajectories_.size(); ++i) {
    total += static_cast<std::int64_t>(trajectories_[i].steps());
    ends[i] = total;
  }
  std::vector<SamplePosition> positions(static_cast<std::size_t>(batch_size));
  for (SamplePosition& p : positions) {
    const auto u = static_cast<std::int64_t>(rng_.below(static_cast<std::uint64_t>(total)));
    const auto it = std::upper_bound(ends.begin(), ends.end(), u);
    p.trajectory = static_cast<std::size_t>(it - ends.begin());
    const std::int64_t start = p.trajectory == 0 ? 0 : ends[p.trajectory - 1];
    p.step = static_cast<std::size_t>(u - start);
  }
  return make_batch(positions, rng_);
}

Batch ReplayBuffer::make_batch(const std::vector<SamplePosition>& positions,
                               Rng& padding_rng) const {
  const int k_steps = options_.unroll_steps;
  const auto b_size = static_cast<Eigen::Index>(positions.size());
  if (b_size == 0) throw make_error("ReplayBuffer::make_batch: no positions");
  Batch batch;
  batch.observations.resize(observation_size_ * options_.stack_frames, b_size);
  batch.actions.resize(k_steps, b_size);
  batch.target_values.resize(k_steps + 1, b_size);
  batch.target_rewards.resize(k_steps + 1, b_size);
  batch.target_policies.assign(static_cast<std::size_t>(k_steps + 1), Mat(num_actions_, b_size));
  const double uniform = 1.0 / static_cast<double>(num_actions_);
  for (Eigen::Index b = 0; b < b_size; ++b) {
    const SamplePosition& p = positions[static_cast<std::size_t>(b)];
    if (p.trajectory >= trajectories_.size())
      throw make_error("ReplayBuffer::make_batch: trajectory ", p.trajectory, " of ",
                       trajectories_.size());
    const Trajectory& tr = trajectories_[p.trajectory];
    const std::size_t end = tr.steps();
    if (p.step >= end)
      throw make_error("ReplayBuffer::make_batch: step ", p.step, " of a ", end,
                       "-step trajectory");
    batch.observations.col(b) = stack_observations(tr, p.step, options_.stack_frames);
    for (int k = 0; k <= k_steps; ++k) {
      const std::size_t t = p.step + static_cast<std::size_t>(k);
      batch.target_values(k, b) = n_step_value_target(tr, t, options_.td_steps, options_.discount);
      batch.target_rewards(k, b) = (k > 0 && t - 1 < end) ? tr.rewards[t - 1] : 0.0;
      Mat& pi = batch.target_policies[static_cast<std::size_t>(k)];
      if (t < end)
        pi.col(b) = tr.policies[t];
      else
        pi.col(b).setConstant(uniform);
      if (k < k_steps)
        batch.actions(k, b) =
            t < end ? tr.actions[t]
                    : static_cast<int>(padding_rng.below(static_cast<std::uint64_t>(num_actions_)));
    }
  }
  return batch;
}

}  // namespace lookahead::muzero
