#pragma once
/// \file
/// Gymnasium's CartPole-v1 / v0: the environment and its step as DiscreteDynamics.
///
/// One step: force = +force_mag for action 1, -force_mag for 0; the pole and
/// cart accelerations of Barto, Sutton & Anderson (1983) as Gymnasium writes
/// them; explicit Euler (each update uses the old rates); terminated when
/// |x| > x_threshold or |theta| > theta_threshold on the new state (strict);
/// reward 1 on every step including the terminating one, 0 after it.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <lookahead/dynamics/discrete_dynamics.hpp>
#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/random.hpp>

namespace lookahead {

struct CartPoleParams {
  double gravity = 9.8;
  double masscart = 1.0;
  double masspole = 0.1;
  double length = 0.5;  ///< half the pole's length
  double force_mag = 10.0;
  double tau = 0.02;
  double theta_threshold = 12.0 * 2.0 * 3.14159265358979323846 / 360.0;
  double x_threshold = 2.4;
  /// Gymnasium's sutton_barto_reward: 0 per step, -1 on failure.
  bool sutton_barto_reward = false;
  double total_mass() const { return masspole + masscart; }
  double polemass_length() const { return masspole * length; }
  /// Throws Error naming the field when a value is not finite or not positive (gravity may be 0).
  void validate() const;
};

/// CartPole's Euler step as x+ = F(x, u), x = (x, x_dot, theta, theta_dot),
/// u = (force) in newtons, not clipped: the environment passes +-force_mag,
/// a solver may pass anything. Analytic Jacobians.
class CartPoleDynamics final : public DiscreteDynamics {
 public:
  explicit CartPoleDynamics(CartPoleParams p = {});
  int nx() const override { return 4; }
  int nu() const override { return 1; }
  Vec step(const Vec& x, const Vec& u) const override;
  void jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const override;
  std::string name() const override { return "CartPole"; }
  const CartPoleParams& params() const { return p_; }
  /// True when x lies outside the thresholds (strict inequalities).
  bool is_terminal(const Vec& x) const;

 private:
  CartPoleParams p_;
};

/// CartPole without the time limit (wrap it in TimeLimit: 500 for v1, 200 for v0).
/// Observation: the state rounded to float32. Actions Discrete(2).
class CartPoleEnv final : public Environment {
 public:
  explicit CartPoleEnv(CartPoleParams p = {}, std::string id = "CartPole-v1");

  Vec reset(std::uint64_t seed) override;
  Step step(const Vec& action) override;
  ActionSpace action_space() const override { return ActionSpace::discrete(2); }
  int observation_dim() const override { return 4; }
  Vec observation() const override;
  Vec state() const override { return state_; }
  void set_state(const Vec& state) override;
  std::unique_ptr<Environment> clone() const override;
  std::string name() const override { return id_; }
  int elapsed_steps() const override { return elapsed_; }

  const CartPoleParams& params() const { return dynamics_.params(); }
  const CartPoleDynamics& dynamics() const { return dynamics_; }
  /// Steps taken after the terminating one (Gymnasium's steps_beyond_terminated).
  std::optional<int> steps_beyond_terminated() const { return steps_beyond_terminated_; }

 private:
  CartPoleDynamics dynamics_;
  std::string id_;
  Rng rng_;
  Vec state_ = Vec::Zero(4);
  int elapsed_ = 0;
  bool was_reset_ = false;
  std::optional<int> steps_beyond_terminated_;
};

}  // namespace lookahead
