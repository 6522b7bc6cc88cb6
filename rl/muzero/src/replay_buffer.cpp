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

std::optional<std::size_t> bootstrap_index(const Trajectory& trajectory, std::size_t t,
                                           int td_steps) {
  const std::size_t end = trajectory.steps();
  if (t >= end) return std::nullopt;
  const std::size_t n = static_cast<std::size_t>(td_steps);
  if (t + n < end) return t + n;
  if (!trajectory.terminated) return end;
  return std::nullopt;
}

double n_step_value_target(const Trajectory& trajectory, std::size_t t, int td_steps,
                           double discount) {
  const auto at = bootstrap_index(trajectory, t, td_steps);
  double v = 0.0;
  if (at) v = *at < trajectory.steps() ? trajectory.root_values[*at] : trajectory.final_value;
  return n_step_value_target(trajectory, t, td_steps, discount, v);
}

double n_step_value_target(const Trajectory& trajectory, std::size_t t, int td_steps,
                           double discount, double bootstrap_value) {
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
  if (bootstrap_index(trajectory, t, td_steps)) z += g * bootstrap_value;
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
  if (capacity_trajectories < 0)
    throw make_error("ReplayOptions: capacity_trajectories = ", capacity_trajectories,
                     " must be >= 0 (0: no limit)");
  if (!(priority_alpha >= 0.0 && priority_alpha <= 1.0))
    throw make_error("ReplayOptions: priority_alpha = ", priority_alpha, " must be in [0, 1]");
  if (!(priority_beta >= 0.0 && priority_beta <= 1.0))
    throw make_error("ReplayOptions: priority_beta = ", priority_beta, " must be in [0, 1]");
  if (!(priority_epsilon > 0.0) || !std::isfinite(priority_epsilon))
    throw make_error("ReplayOptions: priority_epsilon = ", priority_epsilon,
                     " must be finite and > 0");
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
  rebuild_index();
}

void ReplayBuffer::add(Trajectory trajectory) {
  trajectory.validate(observation_size_, num_actions_);
  num_steps_ += static_cast<std::int64_t>(trajectory.steps());
  priorities_.emplace_back(trajectory.steps(), max_priority_);
  trajectories_.push_back(std::move(trajectory));
  const auto over = [this] {
    return num_steps_ > options_.capacity_steps ||
           (options_.capacity_trajectories > 0 &&
            static_cast<std::int64_t>(trajectories_.size()) > options_.capacity_trajectories);
  };
  while (trajectories_.size() > 1 && over()) {
    const std::size_t dropped = trajectories_.front().steps();
    num_steps_ -= static_cast<std::int64_t>(dropped);
    // The cursor keeps pointing at the same step, or at the oldest one kept.
    reanalyse_cursor_ = reanalyse_cursor_ > dropped ? reanalyse_cursor_ - dropped : 0;
    trajectories_.pop_front();
    priorities_.pop_front();
  }
  rebuild_index();
}

std::vector<SamplePosition> ReplayBuffer::next_reanalyse_positions(std::size_t count) {
  std::vector<SamplePosition> out;
  const std::size_t n = starts_.back();
  if (n == 0) return out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    if (reanalyse_cursor_ >= n) reanalyse_cursor_ = 0;
    const std::size_t flat = reanalyse_cursor_++;
    // starts_ is sorted: the trajectory is the last start <= flat.
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), flat);
    const auto t = static_cast<std::size_t>(it - starts_.begin()) - 1;
    out.push_back({t, flat - starts_[t]});
  }
  return out;
}

void ReplayBuffer::set_search_statistics(const SamplePosition& position, double root_value,
                                         const Vec& policy) {
  const char* who = "ReplayBuffer::set_search_statistics";
  flat_index(position, who);
  if (!std::isfinite(root_value))
    throw make_error(who, ": root value ", root_value, " is not finite");
  if (policy.size() != num_actions_)
    throw make_error(who, ": a policy of ", policy.size(), " entries for ", num_actions_,
                     " actions");
  if (!policy.allFinite() || (policy.array() < 0.0).any() || std::fabs(policy.sum() - 1.0) > 1e-6)
    throw make_error(who, ": the policy is not a distribution (sum ", policy.sum(), ")");
  Trajectory& tr = trajectories_[position.trajectory];
  tr.root_values[position.step] = root_value;
  tr.policies[position.step] = policy;
}

void ReplayBuffer::set_final_value(std::size_t i, double value) {
  if (i >= trajectories_.size())
    throw make_error("ReplayBuffer::set_final_value: trajectory ", i, " of ", trajectories_.size());
  if (!std::isfinite(value))
    throw make_error("ReplayBuffer::set_final_value: ", value, " is not finite");
  trajectories_[i].final_value = value;
}

void ReplayBuffer::set_reanalyse_cursor(std::size_t cursor) {
  if (cursor > starts_.back())
    throw make_error("ReplayBuffer::set_reanalyse_cursor: ", cursor, " beyond the ", starts_.back(),
                     " stored steps");
  reanalyse_cursor_ = cursor;
}

void ReplayBuffer::rebuild_index() {
  starts_.assign(1, 0);
  for (const Trajectory& tr : trajectories_) starts_.push_back(starts_.back() + tr.steps());
  tree_.clear();
  leaves_ = 0;
  if (!prioritised()) return;
  leaves_ = 1;
  while (leaves_ < starts_.back()) leaves_ *= 2;
  tree_.assign(2 * leaves_, 0.0);
  std::size_t flat = leaves_;
  for (const std::vector<double>& ps : priorities_)
    for (double p : ps) tree_[flat++] = std::pow(p, options_.priority_alpha);
  for (std::size_t j = leaves_; j-- > 1;) tree_[j] = tree_[2 * j] + tree_[2 * j + 1];
}

void ReplayBuffer::set_leaf(std::size_t flat, double priority) {
  if (!prioritised()) return;
  std::size_t j = leaves_ + flat;
  tree_[j] = std::pow(priority, options_.priority_alpha);
  // Each inner node recomputed from its children: the tree is a function of the leaves.
  for (j /= 2; j >= 1; j /= 2) tree_[j] = tree_[2 * j] + tree_[2 * j + 1];
}

std::size_t ReplayBuffer::flat_index(const SamplePosition& p, const char* who) const {
  if (p.trajectory >= trajectories_.size())
    throw make_error(who, ": trajectory ", p.trajectory, " of ", trajectories_.size());
  if (p.step >= trajectories_[p.trajectory].steps())
    throw make_error(who, ": step ", p.step, " of a ", trajectories_[p.trajectory].steps(),
                     "-step trajectory");
  return starts_[p.trajectory] + p.step;
}

void ReplayBuffer::update_priorities(const std::vector<SamplePosition>& positions,
                                     const Vec& errors) {
  if (static_cast<Eigen::Index>(positions.size()) != errors.size())
    throw make_error("ReplayBuffer::update_priorities: ", positions.size(), " positions and ",
                     errors.size(), " errors");
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double e = errors(static_cast<Eigen::Index>(i));
    if (!std::isfinite(e))
      throw make_error("ReplayBuffer::update_priorities: error ", i, " = ", e, " is not finite");
    flat_index(positions[i], "ReplayBuffer::update_priorities");
  }
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double p = std::fabs(errors(static_cast<Eigen::Index>(i))) + options_.priority_epsilon;
    priorities_[positions[i].trajectory][positions[i].step] = p;
    max_priority_ = std::max(max_priority_, p);
    set_leaf(flat_index(positions[i], "ReplayBuffer::update_priorities"), p);
  }
}

void ReplayBuffer::set_priorities(std::size_t i, const std::vector<double>& priorities) {
  if (i >= trajectories_.size())
    throw make_error("ReplayBuffer::set_priorities: trajectory ", i, " of ", trajectories_.size());
  if (priorities.size() != trajectories_[i].steps())
    throw make_error("ReplayBuffer::set_priorities: ", priorities.size(),
                     " priorities for a trajectory of ", trajectories_[i].steps(), " steps");
  for (std::size_t t = 0; t < priorities.size(); ++t)
    if (!(priorities[t] > 0.0) || !std::isfinite(priorities[t]))
      throw make_error("ReplayBuffer::set_priorities: priority ", t, " = ", priorities[t],
                       " must be finite and > 0");
  priorities_[i] = priorities;
  for (std::size_t t = 0; t < priorities.size(); ++t) set_leaf(starts_[i] + t, priorities[t]);
}

void ReplayBuffer::set_max_priority(double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw make_error("ReplayBuffer::set_max_priority: ", value, " must be finite and > 0");
  max_priority_ = value;
}

double ReplayBuffer::probability(const SamplePosition& position) const {
  const std::size_t flat = flat_index(position, "ReplayBuffer::probability");
  if (!prioritised()) return 1.0 / static_cast<double>(num_steps_);
  return tree_[leaves_ + flat] / tree_[1];
}

SamplePosition ReplayBuffer::draw_prioritised() {
  double u = rng_.uniform() * tree_[1];
  std::size_t j = 1;
  while (j < leaves_) {
    const double left = tree_[2 * j];
    // Rounding can leave u just above a subtree's sum: never step into an empty one.
    if ((u < left && left > 0.0) || !(tree_[2 * j + 1] > 0.0)) {
      j = 2 * j;
    } else {
      u -= left;
      j = 2 * j + 1;
    }
  }
  const std::size_t flat = j - leaves_;
  const auto it = std::upper_bound(starts_.begin(), starts_.end(), flat);
  SamplePosition p;
  p.trajectory = static_cast<std::size_t>(it - starts_.begin()) - 1;
  p.step = flat - starts_[p.trajectory];
  return p;
}

Batch ReplayBuffer::sample(int batch_size) {
  if (batch_size < 1) throw make_error("ReplayBuffer::sample: batch_size = ", batch_size);
  if (num_steps_ == 0) throw make_error("ReplayBuffer::sample: the buffer is empty");
  if (prioritised()) {
    std::vector<SamplePosition> positions(static_cast<std::size_t>(batch_size));
    for (SamplePosition& p : positions) p = draw_prioritised();
    Batch batch = make_batch(positions, rng_);
    // w = (N P)^-beta over the batch's largest: at most 1, only ever scaling updates down.
    const double n = static_cast<double>(num_steps_);
    for (int b = 0; b < batch_size; ++b)
      batch.weights(0, b) = std::pow(n * probability(positions[static_cast<std::size_t>(b)]),
                                     -options_.priority_beta);
    batch.weights /= batch.weights.maxCoeff();
    return batch;
  }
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
  batch.weights = Mat::Ones(1, b_size);
  batch.positions = positions;
  batch.next_observations.assign(static_cast<std::size_t>(k_steps),
                                 Mat::Zero(observation_size_ * options_.stack_frames, b_size));
  batch.next_mask = Mat::Zero(k_steps, b_size);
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
      if (k > 0 && t <= end) {
        batch.next_observations[static_cast<std::size_t>(k - 1)].col(b) =
            stack_observations(tr, t, options_.stack_frames);
        batch.next_mask(k - 1, b) = 1.0;
      }
      if (k < k_steps)
        batch.actions(k, b) =
            t < end ? tr.actions[t]
                    : static_cast<int>(padding_rng.below(static_cast<std::uint64_t>(num_actions_)));
    }
  }
  return batch;
}

}  // namespace lookahead::muzero
