#pragma once
// Helpers for the rl/muzero suites: central differences, the norm-wise
// relative error, seeded matrices and batches, a reference head loss and a
// tiny synthetic chain world.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/muzero/networks.hpp>
#include <lookahead/rl/muzero/replay_buffer.hpp>
#include <lookahead/rl/nn/layers.hpp>
#include <lookahead/rl/nn/losses.hpp>

#include "../nn/nn_test_support.hpp"

namespace lookahead::muzero::test {

using nn::test::MessageHas;
using nn::test::relative_error;

/// Central differences of `f` over x[0..n) (perturbed in place, restored),
/// with the step the muzero losses' tolerances were set for.
inline Vec numeric_gradient(const std::function<double()>& f, double* x, Eigen::Index n,
                            double h = 1e-6) {
  return nn::test::numeric_gradient(f, x, n, h);
}

inline Vec random_vector(Eigen::Index n, Rng& rng) {
  Vec v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = rng.normal();
  return v;
}

/// A random distribution over n actions (not uniform, so the policy loss has a gradient).
inline Vec random_policy(int n, Rng& rng) {
  Vec p(n);
  for (int i = 0; i < n; ++i) p(i) = 0.1 + rng.uniform();
  return p / p.sum();
}

/// A chain of `states` cells, observed one-hot; action 1 moves right, 0 left
/// (walls hold); reaching the right end pays 1 and terminates. Self-play is
/// faked: seeded random actions, a policy leaning right, root values
/// gamma^(distance to the end).
inline Trajectory chain_trajectory(int states, int max_steps, double discount, Rng& rng) {
  Trajectory tr;
  int s = 0;
  const auto one_hot = [states](int i) {
    Vec o = Vec::Zero(states);
    o(i) = 1.0;
    return o;
  };
  tr.observations.push_back(one_hot(s));
  for (int t = 0; t < max_steps; ++t) {
    const int a = rng.uniform() < 0.7 ? 1 : 0;
    tr.actions.push_back(a);
    tr.root_values.push_back(std::pow(discount, states - 1 - s - 1));
    Vec pi(2);
    pi << 0.2, 0.8;
    tr.policies.push_back(pi);
    s = std::clamp(s + (a == 1 ? 1 : -1), 0, states - 1);
    const bool goal = s == states - 1;
    tr.rewards.push_back(goal ? 1.0 : 0.0);
    tr.observations.push_back(one_hot(s));
    if (goal) {
      tr.terminated = true;
      return tr;
    }
  }
  tr.terminated = false;
  tr.final_value = std::pow(discount, states - 1 - s - 1);
  return tr;
}

// No interprocedural optimisation: specialised for constant sizes, GCC 12
// sees Eigen's vectorised copies of tiny columns as overreads
// (-Wstringop-overread, a false positive).
/// Tiny networks over 3 observations and 2 actions (tanh keeps the losses
/// smooth, so central differences see no kinks).
inline MuZeroNetworksOptions tiny_network_options(int support, std::uint64_t seed = 17) {
  return {.observation_size = 3,
          .num_actions = 2,
          .latent_size = 4,
          .representation_hidden = {5},
          .dynamics_hidden = {5},
          .prediction_hidden = {5},
          .activation = Activation::Tanh,
          .value_support = support,
          .reward_support = support,
          .seed = seed};
}

/// A batch of seeded random inputs and targets (K steps, `batch` samples),
/// with next observations and a mask that ends one episode at the last step.
[[gnu::noipa]] inline Batch random_batch(int k_steps, int batch, int obs, int actions,
                                         std::uint64_t seed) {
  Rng rng(seed);
  Batch b;
  b.observations.resize(obs, batch);
  for (Eigen::Index i = 0; i < b.observations.size(); ++i) b.observations.data()[i] = rng.normal();
  b.actions.resize(k_steps, batch);
  for (Eigen::Index i = 0; i < b.actions.size(); ++i)
    b.actions.data()[i] = static_cast<int>(rng.below(static_cast<std::uint64_t>(actions)));
  b.target_values.resize(k_steps + 1, batch);
  b.target_rewards.resize(k_steps + 1, batch);
  for (Eigen::Index i = 0; i < b.target_values.size(); ++i) {
    b.target_values.data()[i] = 2.0 * rng.normal();
    b.target_rewards.data()[i] = rng.normal();
  }
  b.target_rewards.row(0).setZero();
  for (int k = 0; k <= k_steps; ++k) {
    Mat pi(actions, batch);
    for (int j = 0; j < batch; ++j) pi.col(j) = random_policy(actions, rng);
    b.target_policies.push_back(pi);
  }
  // Drawn last, so the draws above are those of a batch without them.
  for (int k = 0; k < k_steps; ++k) {
    Mat o(obs, batch);
    for (Eigen::Index i = 0; i < o.size(); ++i) o.data()[i] = rng.normal();
    b.next_observations.push_back(o);
  }
  b.next_mask = Mat::Ones(k_steps, batch);
  b.next_mask(k_steps - 1, batch - 1) = 0.0;  // past the end of one episode
  return b;
}

/// A head's loss written from the losses' definitions (MSE or two-hot cross-entropy).
inline double reference_head_loss(const MuZeroNetworks& net, const Mat& out, const Vec& targets,
                                  bool is_value) {
  const int support = is_value ? net.options().value_support : net.options().reward_support;
  if (support == 0) return (out.row(0).transpose() - targets).squaredNorm() / targets.size();
  const nn::CategoricalSupport s = is_value ? net.value_support() : net.reward_support();
  return nn::softmax_cross_entropy(out, s.encode(targets));
}

}  // namespace lookahead::muzero::test
