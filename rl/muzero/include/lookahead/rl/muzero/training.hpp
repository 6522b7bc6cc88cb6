#pragma once
/// \file
/// MuZero's unrolled training objective and its update step. From the
/// representation of o_t the dynamics is unrolled K steps along the stored
/// actions; at every position k = 0..K the prediction is scored against the
/// search policy (cross-entropy on the logits), the n-step value target and,
/// for k >= 1, the observed reward:
///   L = sum_k w_k (c_p CE(p_k, pi_k) + c_v l_v(v_k, z_k) + c_r l_r(r_k, u_k)),
/// w_0 = 1 and w_k = 1/K for the unrolled steps, l MSE for a scalar head and
/// cross-entropy against two-hot(h(target)) for a categorical one; each term
/// is a mean over the batch, of each sample's loss times its importance weight
/// (Batch::weights; all 1 for uniform sampling, and then the weighting is
/// skipped, so the numbers are exactly the unweighted ones). The gradient entering the dynamics
/// network through its latent input is scaled by `dynamics_gradient_scale` (1/2 in MuZero) so the
/// total gradient reaching the dynamics stays constant as K grows; with scale 1 the gradients are
/// exactly dL/dparameters. With consistency_loss_weight c_c > 0 the sum gains
/// c_c l_c(s_k, sg(h(o_{t+k}))) at every k >= 1 (EfficientZero's
/// self-supervised consistency, see TrainingOptions).
///
/// Stochastic networks (MuZeroNetworks::stochastic()) unroll each step as
/// afterstate as_k = φ(s_{k-1}, a), outcome code c_k = one-hot(argmax
/// e([o_{t+k-1}; o_{t+k}])) from the encoder, s_k = g(as_k, c_k), and add
/// per unrolled step (Antonoglou et al. 2022)
///   w_k (c_v l_v(Q_k, z_{t+k-1}) + c_σ CE(σ_k, c_k) + β |c_k - softmax(e)|²),
/// the outcome terms masked past the end of the episode. The gradient
/// reaches the encoder straight through the one-hot code (as if it were
/// softmax(e)) and through the commitment term; dynamics_gradient_scale
/// acts once per step, where φ's gradient enters s_{k-1}.

#include <cstdint>
#include <optional>
#include <vector>

#include <lookahead/rl/muzero/networks.hpp>
#include <lookahead/rl/muzero/replay_buffer.hpp>
#include <lookahead/rl/nn/optimizers.hpp>

namespace lookahead::muzero {

struct TrainingOptions {
  /// c_p, c_v, c_r (each >= 0). MuZero weights a scalar value loss by 0.25.
  double policy_loss_weight = 1.0;
  double value_loss_weight = 0.25;
  double reward_loss_weight = 1.0;
  /// Factor on the gradient flowing back into each latent through the dynamics, in [0, 1].
  double dynamics_gradient_scale = 0.5;
  /// c_c (>= 0; 0, the default, leaves the objective as above): the
  /// self-supervised consistency term of EfficientZero (Ye et al. 2021), here
  /// as a squared error: at each unrolled step k >= 1 the dynamics' latent
  /// s_k is pulled towards the representation of the observation actually
  /// seen there, sg(h(o_{t+k})) (the current network, no gradient through
  /// the target; min-max scaled like every latent), w_k mean_i (s_k,i -
  /// sg(h)_i)^2 per sample, masked past the end of the episode. It gives the
  /// dynamics a dense signal before rewards and values carry any.
  double consistency_loss_weight = 0.0;
  /// c_σ (>= 0): stochastic networks' cross-entropy of the afterstate's
  /// outcome distribution σ against the encoder's code.
  double chance_loss_weight = 1.0;
  /// β (>= 0): stochastic networks' commitment term |c - softmax(e)|², which
  /// pulls the encoder towards confident codes (VQ-VAE's β = 0.25, van den
  /// Oord et al. 2017).
  double commitment_loss_weight = 0.25;
  /// Global gradient-norm clip over the three networks (> 0; infinity turns it off).
  double max_gradient_norm = 10.0;
  /// Adam for every parameter; its decoupled weight_decay is the L2 term.
  nn::AdamOptions adam{.learning_rate = 3e-3, .weight_decay = 1e-4};
  /// If set, the learning rate of training step t is schedule->rate(t).
  std::optional<nn::LrSchedule> schedule;
  /// Learner::train_step cuts the batch into this many consecutive column
  /// blocks (sizes differing by at most one; fewer when the batch is
  /// smaller), computes each block's loss and gradient on its own copy of the
  /// networks and sums them in block order, weighted by block size: the same
  /// loss and gradient up to rounding. The numbers depend on shards, not on
  /// threads; 1 (1-64) is the undivided step.
  int shards = 1;
  /// Threads that compute the shards (1-64; more than shards are not used).
  int threads = 1;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// The largest TrainingOptions::shards and threads.
inline constexpr int kMaxTrainingShards = 64;

/// The parts of the loss of one batch (each already weighted by w_k, not by c).
struct LossParts {
  double total = 0.0;   ///< c_p policy + c_v value + c_r reward + c_c consistency
  double policy = 0.0;  ///< sum_k w_k CE(p_k, pi_k)
  double value = 0.0;   ///< sum_k w_k l_v
  double reward = 0.0;  ///< sum_{k>=1} w_k l_r
  /// sum_{k>=1} w_k l_c (0 when consistency_loss_weight is 0: not computed).
  double consistency = 0.0;
  /// Stochastic networks (0 otherwise): sum_{k>=1} w_k of the afterstate
  /// value loss l_v(Q_k, z_{k-1}) (weighted by c_v in total), of the outcome
  /// cross-entropy (c_σ) and of the commitment term (β).
  double afterstate_value = 0.0;
  double chance = 0.0;
  double commitment = 0.0;
  /// Stochastic networks: how many observed transitions of the batch (t+k
  /// within the episode, k = 1..K) the encoder gave each code
  /// (chance_outcomes entries; empty otherwise).
  Vec code_counts;
  /// Global gradient norm before clipping (0 if gradients were not computed).
  double gradient_norm = 0.0;
  /// Whether train_step updated the parameters (false on a non-finite loss or gradient).
  bool applied = false;
  /// Per sample b: |decoded predicted value at k = 0 - z_0| (B entries), the
  /// error prioritised replay sets the sampled positions' priorities from.
  Vec value_errors;
};

/// The unrolled loss of `batch`. With `compute_gradients` the networks'
/// gradients are zeroed and then hold the (scaled) gradient of `total`.
/// Error if the batch does not fit the networks.
LossParts unrolled_loss(MuZeroNetworks& networks, const Batch& batch,
                        const TrainingOptions& options, bool compute_gradients);

/// Reanalyse (MuZero Reanalyze, value targets only): for the first `count`
/// samples of `batch` (its samples are independent draws, so these are a
/// random subset), every value target z_{t+k} that bootstraps from a stored
/// value — the search root value v_{t+k+n}, or final_value past a truncation
/// — is recomputed with the current network's value at that position instead:
/// f(h(stacked observation at min(t+k+n, T))) decoded to a scalar. This is the
/// prediction alone, not a fresh search (cheaper; the search's root value is
/// what was stored). Rewards and policy targets are left as stored; targets
/// with no bootstrap (the sum ran into a termination, or padding) are
/// unchanged. `batch.positions` must come from `replay` as it is now. Error if
/// count is outside [0, batch size] or a position is not in the buffer.
/// Returns the number of value targets replaced.
int reanalyse_value_targets(Batch& batch, const ReplayBuffer& replay, MuZeroNetworks& networks,
                            int count);

/// Everything a Learner changes besides the parameters.
struct LearnerState {
  std::int64_t steps = 0;
  nn::AdamState representation;
  nn::AdamState dynamics;
  nn::AdamState prediction;
  /// Stochastic networks: φ, ψ and the encoder's (empty otherwise).
  std::vector<nn::AdamState> chance;
};

/// nn::Adam over each of the three networks with one global gradient clip.
/// Keeps a reference to `networks`, which must outlive it.
class Learner {
 public:
  /// Error if the options are invalid.
  Learner(MuZeroNetworks& networks, TrainingOptions options);
  /// One update from `batch`. A non-finite loss or gradient norm leaves the
  /// parameters untouched and is reported with applied = false.
  LossParts train_step(const Batch& batch);
  /// Updates applied so far.
  std::int64_t steps() const { return steps_; }
  const TrainingOptions& options() const { return options_; }
  /// The optimiser state, for checkpoints.
  LearnerState state() const;
  /// Restores a state; Error naming the network if its Adam state does not
  /// fit (nn::Adam::set_state); the learner is unchanged then.
  void set_state(const LearnerState& state);

 private:
  LossParts sharded_loss(const Batch& batch, int shards);
  std::vector<nn::AdamState> chance_states() const;

  MuZeroNetworks& networks_;
  TrainingOptions options_;
  std::vector<MuZeroNetworks> shard_networks_;  // shards 1.. (shard 0 is networks_)
  std::vector<Batch> shard_batches_;
  std::int64_t steps_ = 0;
  nn::Adam representation_adam_;
  nn::Adam dynamics_adam_;
  nn::Adam prediction_adam_;
  std::vector<nn::Adam> chance_adam_;  // φ, ψ, e of stochastic networks
};

}  // namespace lookahead::muzero
