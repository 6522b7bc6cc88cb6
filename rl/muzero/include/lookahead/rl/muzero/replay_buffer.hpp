#pragma once
/// \file
/// A replay buffer of whole trajectories and the training batches MuZero
/// samples from it: K + 1 consecutive positions with their actions, n-step
/// value targets, rewards and search policies, padded past the episode end.
/// Sampling is uniform over stored steps or prioritised (PER, as MuZero:
/// P(i) proportional to p_i^alpha, with importance weights).

#include <cstdint>
#include <deque>
#include <optional>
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
/// The position whose value z_t bootstraps from: t + n if t + n < T (the root
/// value there), T after a truncation (final_value), nullopt when nothing is
/// added (t >= T, or the sum ran into a termination).
std::optional<std::size_t> bootstrap_index(const Trajectory& trajectory, std::size_t t,
                                           int td_steps);
/// z_t as above with `bootstrap_value` in place of the stored value at
/// bootstrap_index (ignored where there is none): what reanalyse computes.
double n_step_value_target(const Trajectory& trajectory, std::size_t t, int td_steps,
                           double discount, double bootstrap_value);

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
  /// stored, or more trajectories than capacity_trajectories, except the
  /// newest, which always stays (>= 1).
  std::int64_t capacity_steps = 100000;
  /// Limit in whole trajectories (>= 0; 0: no limit).
  std::int64_t capacity_trajectories = 0;
  /// Prioritised sampling: P(i) = p_i^alpha / sum_j p_j^alpha over every
  /// stored step, in [0, 1]. 0 is uniform (the default), drawn exactly as
  /// before priorities existed, so the same seed gives the same batches.
  double priority_alpha = 0.0;
  /// Importance-weight exponent beta in [0, 1]: w_i = (N P(i))^-beta,
  /// divided by the batch's largest w (1 corrects the bias fully).
  double priority_beta = 1.0;
  /// Added to |error| when a priority is updated (> 0), so no stored step
  /// becomes unsampleable.
  double priority_epsilon = 1e-6;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// Where a sample starts: trajectory index (oldest stored is 0) and step t.
struct SamplePosition {
  std::size_t trajectory = 0;
  std::size_t step = 0;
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
  /// Importance weight of each sample (1 x B): all 1 for uniform sampling.
  /// Empty means all 1 (for batches built by hand).
  Mat weights;
  /// Where each sample starts (B entries), for priority updates and reanalyse.
  std::vector<SamplePosition> positions;
  /// The representation's input at t+k for k = 1..K (entry k - 1, the same
  /// shape as `observations`), the targets of the consistency loss; zero
  /// past the end. `next_mask` (K x B) is 1 where t+k is an observed step
  /// (t+k <= T, o_T included) and 0 past it. Both may be empty (a batch built
  /// by hand) unless TrainingOptions::consistency_loss_weight > 0.
  std::vector<Mat> next_observations;
  Mat next_mask;

  int batch_size() const { return static_cast<int>(observations.cols()); }
  int unroll_steps() const { return static_cast<int>(actions.rows()); }
};

/// Stores trajectories up to a number of steps (and of trajectories) and
/// samples batches with its own seeded generator: the same seed, adds and
/// priority updates give the same batches.
///
/// Priorities: every stored step has one. A new step gets the largest
/// priority set so far (1 before any update; PER's rule: new data is seen at
/// least once soon, and no network is needed to add). update_priorities sets
/// p = |error| + priority_epsilon (the Trainer passes |v_0 - z_0| of each
/// trained sample). With priority_alpha > 0 a sum tree over p^alpha of all
/// stored steps gives O(log N) draws and updates; it is rebuilt (O(N)) only
/// when trajectories are added or dropped, and each inner node is always the
/// sum of its two children, so it depends on the priorities alone (a buffer
/// restored from a checkpoint samples exactly as the original). Priorities
/// live with their trajectory, so dropping old ones keeps the rest.
class ReplayBuffer {
 public:
  /// Error if the options or sizes are invalid.
  ReplayBuffer(int observation_size, int num_actions, ReplayOptions options, std::uint64_t seed);

  /// Validates and stores `trajectory` (its steps at max_priority()), then
  /// drops the oldest while over either capacity.
  void add(Trajectory trajectory);
  std::size_t num_trajectories() const { return trajectories_.size(); }
  /// Steps (positions with an action) stored.
  std::int64_t num_steps() const { return num_steps_; }
  const Trajectory& trajectory(std::size_t i) const { return trajectories_.at(i); }
  const ReplayOptions& options() const { return options_; }

  /// `batch_size` positions drawn over all stored steps, uniformly
  /// (priority_alpha = 0) or by priority, with their importance weights.
  /// Error if empty or batch_size < 1.
  Batch sample(int batch_size);
  /// The batch for given positions; `padding_rng` draws the actions past the
  /// end. Error for a position outside the buffer.
  Batch make_batch(const std::vector<SamplePosition>& positions, Rng& padding_rng) const;

  /// Sets the priority of each position to |errors(i)| + priority_epsilon
  /// (a position listed twice keeps the last). Error for a position outside
  /// the buffer, a size mismatch or a non-finite error.
  void update_priorities(const std::vector<SamplePosition>& positions, const Vec& errors);
  /// The priorities of trajectory i's steps.
  const std::vector<double>& priorities(std::size_t i) const { return priorities_.at(i); }
  /// The largest priority set so far (what new steps get).
  double max_priority() const { return max_priority_; }
  /// P(i) of a stored position under the current priorities (1/N when uniform).
  double probability(const SamplePosition& position) const;
  /// For checkpoints: restores trajectory i's priorities (one per step, each
  /// finite and > 0) and the running maximum (finite, > 0). Error otherwise.
  void set_priorities(std::size_t i, const std::vector<double>& priorities);
  void set_max_priority(double value);

  /// Full reanalyse: the next `count` stored positions in storage order
  /// (oldest trajectory first), continuing where the last call stopped and
  /// wrapping round to the oldest after the newest; so every stored step is
  /// refreshed once before any twice. Dropping old trajectories moves the
  /// cursor with the steps that stay. count may exceed the stored steps
  /// (positions then repeat); empty when nothing is stored.
  std::vector<SamplePosition> next_reanalyse_positions(std::size_t count);
  /// Replaces the search's root value and visit policy stored at `position`.
  /// Error for a position outside the buffer, a non-finite value, or a
  /// policy of the wrong size, with a negative or non-finite entry, or not
  /// summing to 1 (within 1e-6).
  void set_search_statistics(const SamplePosition& position, double root_value, const Vec& policy);
  /// Replaces trajectory i's final_value (the value at o_T after a
  /// truncation). Error if it is not finite or i is outside the buffer.
  void set_final_value(std::size_t i, double value);
  /// The reanalyse cursor: a flat index over the stored steps (checkpoints).
  std::size_t reanalyse_cursor() const { return reanalyse_cursor_; }
  /// Error if `cursor` exceeds the stored steps.
  void set_reanalyse_cursor(std::size_t cursor);

  /// The sampling generator (for checkpoints).
  const Rng& rng() const { return rng_; }
  void set_rng(const Rng& rng) { rng_ = rng; }

 private:
  bool prioritised() const { return options_.priority_alpha > 0.0; }
  std::size_t flat_index(const SamplePosition& position, const char* who) const;
  void rebuild_index();
  void set_leaf(std::size_t flat, double priority);
  SamplePosition draw_prioritised();

  int observation_size_;
  int num_actions_;
  ReplayOptions options_;
  Rng rng_;
  std::deque<Trajectory> trajectories_;
  std::deque<std::vector<double>> priorities_;
  std::int64_t num_steps_ = 0;
  double max_priority_ = 1.0;
  std::size_t reanalyse_cursor_ = 0;
  // starts_[i]: flat index of trajectory i's first step; starts_.back() = N.
  std::vector<std::size_t> starts_;
  // Sum tree (prioritised only): node 1 is the root, node j has children 2j
  // and 2j + 1, leaves_ leaves from index leaves_ hold p^alpha in storage order.
  std::vector<double> tree_;
  std::size_t leaves_ = 0;
};

}  // namespace lookahead::muzero
