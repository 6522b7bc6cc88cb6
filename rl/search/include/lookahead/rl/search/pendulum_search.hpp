#pragma once
/// \file
/// MCTS on the Pendulum-v1 swing-up: the torque box seen through a finite
/// torque set (DiscretizedActions), pUCT over the true simulator, and leaf
/// values from a fitted cost-to-go V(θ, θ̇) (PeriodicValueFunction, from
/// `lookahead value-fit` or fitted here by Ceres to BoxIlqr solutions). The
/// leaf value is −V: V is the cost still to pay, the reward is −cost.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/pendulum.hpp>  // pendulum_dynamics_tag
#include <lookahead/solvers/value_function.hpp>

namespace lookahead::search {

/// An Environment with a Box action space, acted on by an index into a
/// finite list of actions. Everything else is the inner environment's.
class DiscretizedActions final : public Environment {
 public:
  /// Throws Error for a Discrete inner space, an empty action list, or an
  /// action of the wrong size or not finite.
  DiscretizedActions(std::unique_ptr<Environment> inner, std::vector<Vec> actions);

  Vec reset(std::uint64_t seed) override { return inner_->reset(seed); }
  /// action(0) is the index; Error when it is not one.
  Step step(const Vec& action) override;
  ActionSpace action_space() const override;
  int observation_dim() const override { return inner_->observation_dim(); }
  Vec observation() const override { return inner_->observation(); }
  Vec state() const override { return inner_->state(); }
  void set_state(const Vec& state) override { inner_->set_state(state); }
  std::unique_ptr<Environment> clone() const override;
  std::string name() const override { return inner_->name(); }
  int elapsed_steps() const override { return inner_->elapsed_steps(); }
  /// The action index i stands for.
  const Vec& action(int i) const;
  const Environment& inner() const { return *inner_; }

 private:
  std::unique_ptr<Environment> inner_;
  std::vector<Vec> actions_;
};

/// `count` (>= 2) torques spread evenly over [-max_torque, max_torque].
std::vector<Vec> torque_set(int count, double max_torque = 2.0);

/// Loads a value file and checks it was fitted for Pendulum-v1 (Error
/// naming the file otherwise).
PeriodicValueFunction load_pendulum_value(const std::string& path);

struct PendulumValueFitOptions {
  int angles = 16;        ///< start angles in [-π, π) (>= 1)
  int speeds = 9;         ///< start speeds in [-8, 8] (>= 1)
  int horizon = 100;      ///< steps of each BoxIlqr solve (>= 10)
  int tail_stride = 5;    ///< also every N-th state up to half the horizon (0: starts only)
  int iterations = 200;   ///< BoxIlqr iterations per solve (>= 1)
  ValueBasis basis = {};  ///< Fourier order × Legendre degree
  double ridge = 1e-6;
  int threads = 1;  ///< solves in parallel; the result does not depend on it
  /// Throws Error naming the bad field.
  void validate() const;
};

/// Cost-to-go samples (solvers' pendulum_value_targets) and the fit: from
/// each start on the grid, the best of BoxIlqr solves of the swing-up cost
/// (Q = diag(1, 0.1), R = 0.001) from three warm starts (no torque, and an
/// energy-pumping swing-up in either direction, which iLQR alone cannot find
/// from rest at the bottom), with the remaining costs along the best
/// trajectory; then Ceres least squares. Uses solvers only (no MPC).
/// `report` may be null.
PeriodicValueFunction fit_pendulum_value(const PendulumValueFitOptions& options,
                                         ValueFitReport* report = nullptr);

struct PendulumSearchOptions {
  int simulations = 100;  ///< pUCT simulations per move (>= 1)
  int torques = 5;        ///< size of the torque set over [-2, 2] (>= 2)
  double discount = 1.0;  ///< γ of backups, in [0, 1]
  double c1 = 1.25;       ///< pUCT's c1 (> 0)
  bool reuse_tree = true;
  std::uint64_t seed = 0;
  /// Throws Error naming the bad field.
  void validate() const;
};

struct PendulumSearchEpisode {
  int steps = 0;
  double total_reward = 0.0;
  std::vector<double> theta;     ///< wrapped to [-π, π), one per step after acting
  std::vector<double> thetadot;  ///< one per step
  std::vector<double> torque;    ///< the torque applied at each step
  /// max |θ| over the last 50 steps (or all of them when fewer).
  double final_max_abs_angle = 0.0;
  double seconds = 0.0;
};

/// A closed-loop episode of `steps` (>= 1) from `init` = (θ, θ̇) on
/// Pendulum-v1: at every step pUCT over the true simulator with leaf value
/// −V(state), the most visited torque applied.
PendulumSearchEpisode run_pendulum_search(const PeriodicValueFunction& value, const Vec& init,
                                          int steps, const PendulumSearchOptions& options);

}  // namespace lookahead::search
