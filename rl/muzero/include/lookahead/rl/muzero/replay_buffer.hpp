#pragma once
/// \file
/// A replay buffer of whole trajectories and the training batches MuZero
/// samples from it: K + 1 consecutive positions with their actions, n-step
/// value targets, rewards and search policies, padded past the episode end.

#include <cstdint>
#include <deque>
#include <vector>

#include <Eigen/Core>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/dynamics/types.hpp>

namespace lookahead::muzero {

/// One episode as self-play saw it. With T steps: observations o_0..o_T (the
/// last is where the episode stopped), actions a_0..a_{T-1}, rewards
/// r_0..r_{T-1} (r_t follows a_t), and the search's root value v_t and root
/// visit policy pi_t at o_t for t < T.
struct Trajectory {
  std::vector<Vec> observations;
  std::vector<int> actions;
  std::vector<double> rewards;
  std::vector<double> root_values;
  std::vector<Vec> policies;
  /// true: o_T is terminal, its value is 0. false: the episode was truncated
  /// (time limit) and the return goes on past o_T, worth `final_value`.
  bool terminated = true;
  /// The last root value, at o_T: bootstrapped past a truncation, ignored
  /// after a termination.
  double final_value = 0.0;

  std::size_t steps() const { return actions.size(); }
  /// Error naming the field: inconsistent lengths, observation or policy
  /// sizes, actions outside [0, num_actions), non-finite numbers, or no step.
  void validate(int observation_size, int num_actions) const;
};

/// z_t = sum_{i<n} gamma^i r_{t+i} + gamma^n v_{t+n}, with the sum stopped at
/// the end T: after a termination nothing is added, after a truncation
/// gamma^(T-t) final_value. Positions t >= T are absorbing: 0.
double n_step_value_target(const Trajectory& trajectory, std::size_t t, int td_steps,
                           double discount);

/// o_t stacked with the `frames - 1` observations before it, oldest first
/// (frames before o_0 repeat o_0), as one vector.
Vec stack_observations(const Trajectory& trajectory, std::size_t t, int frames);

struct ReplayOptions {
  /// K: unrolled dynamics steps per sample (>= 1).
  int unroll_steps = 5;
  /// n of the value targets (>= 1).
  int td_steps = 10;
  /// gamma of the value targets, in [0, 1].
  double discount = 0.997;
  /// Observations stacked into the representation's input (>= 1).
  int stack_frames = 1;
  /// The oldest trajectories are dropped while more steps than this are
  /// stored, except the newest (>= 1).
  std::int64_t capacity_steps = 100000;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// A training batch of B samples, each K + 1 positions t, t+1, ..., t+K.
struct Batch {
  /// The representation's input at t (observation_size * stack_frames x B).
  Mat observations;
  /// a_{t+k} for k < K (K x B); past the end a seeded random action.
  Eigen::MatrixXi actions;
  /// z_{t+k} for k <= K ((K+1) x B); 0 past the end.
  Mat target_values;
  /// Row k: the reward of the step into t+k, r_{t+k-1}; row 0 is 0 and not
  /// trained ((K+1) x B); 0 past the end.
  Mat target_rewards;
  /// pi_{t+k} (num_actions x B for each k <= K); uniform past the end.
  std::vector<Mat> target_policies;

  int batch_size() const { return static_cast<int>(observations.cols()); }
  int unroll_steps() const { return static_cast<int>(actions.rows()); }
};

/// Where a sample starts: trajectory index (oldest stored is 0) and step t.
struct SamplePosition {
  std::size_t trajectory = 0;
  std::size_t step = 0;
};

/// Stores trajectories up to a number of steps and samples batches with its
/// own seeded generator: the same seed and the same adds give the same batches.
class ReplayBuffer {
 public:
  /// Error if the options or sizes are invalid.
  ReplayBuffer(int observation_size, int num_actions, ReplayOptions options, std::uint64_t seed);

  /// Validates and stores `trajectory`, then drops the oldest while over capacity.
  void add(Trajectory trajectory);
  std::size_t num_trajectories() const { return trajectories_.size(); }
  /// Steps (positions with an action) stored.
  std::int64_t num_steps() const { return num_steps_; }
  const Trajectory& trajectory(std::size_t i) const { return trajectories_.at(i); }
  const ReplayOptions& options() const { return options_; }

  /// `batch_size` positions drawn uniformly over all stored steps. Error if
  /// empty or batch_size < 1.
  Batch sample(int batch_size);
  /// The batch for given positions; `padding_rng` draws the actions past the
  /// end. Error for a position outside the buffer.
  Batch make_batch(const std::vector<SamplePosition>& positions, Rng& padding_rng) const;

  /// The sampling generator (for checkpoints).
  const Rng& rng() const { return rng_; }
  void set_rng(const Rng& rng) { rng_ = rng; }

 private:
  int observation_size_;
  int num_actions_;
  ReplayOptions options_;
  Rng rng_;
  std::deque<Trajectory> trajectories_;
  std::int64_t num_steps_ = 0;
};

}  // namespace lookahead::muzero
