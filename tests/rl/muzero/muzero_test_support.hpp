#pragma once
// Helpers for the rl/muzero suites: central differences, the norm-wise
// relative error, seeded matrices and a tiny synthetic chain world.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/muzero/replay_buffer.hpp>
#include <lookahead/rl/nn/layers.hpp>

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

}  // namespace lookahead::muzero::test
