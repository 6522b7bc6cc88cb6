#pragma once
/// \file
/// Gymnasium's Pendulum-v1: the environment and its step as DiscreteDynamics.
///
/// One step, in Gymnasium's order: u = clip(action, -max_torque, max_torque);
/// reward = -(angle_normalize(theta)^2 + 0.1 thetadot^2 + 0.001 u^2) from the
/// state before the step; thetadot' = clip(thetadot + (3g/(2l) sin(theta) +
/// 3/(m l^2) u) dt, -max_speed, max_speed); theta' = theta + thetadot' dt
/// (semi-implicit Euler). theta is 0 upright and is never wrapped.

#include <cstdint>
#include <memory>
#include <string>

#include <lookahead/dynamics/discrete_dynamics.hpp>
#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/random.hpp>

namespace lookahead {

/// Pendulum-v1's constants (Gymnasium defaults).
struct PendulumParams {
  double g = 10.0;
  double m = 1.0;
  double l = 1.0;
  double dt = 0.05;
  double max_speed = 8.0;
  double max_torque = 2.0;
  /// Throws Error naming the field when a value is not finite or not positive
  /// (g may be 0).
  void validate() const;
};

/// ((x + pi) mod 2 pi) - pi with floor-mod, as Gymnasium computes it: pi maps to -pi.
double angle_normalize(double x);

/// One line naming the Gym step's constants ("Pendulum-v1 g=10 m=1 ..."):
/// value files fitted for these dynamics carry it, so a file fitted for
/// others is rejected by every user of such files (MPC and search).
std::string pendulum_dynamics_tag(const PendulumParams& params = {});

/// The Pendulum-v1 reward of state x = (theta, thetadot) and an already clipped torque u.
double pendulum_reward(const PendulumParams& p, const Vec& x, double u_clipped);

/// Pendulum-v1's step as x+ = F(x, u), x = (theta, thetadot), u = (torque).
/// The Jacobians are analytic and piecewise at the clips (zero rate through a
/// clipped torque or a clipped speed).
class GymPendulumDynamics final : public DiscreteDynamics {
 public:
  explicit GymPendulumDynamics(PendulumParams p = {});
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  Vec step(const Vec& x, const Vec& u) const override;
  void step_into(const Vec& x, const Vec& u, Vec& next) const override;
  void jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const override;
  std::string name() const override { return "Pendulum-v1"; }
  const PendulumParams& params() const { return p_; }

 private:
  PendulumParams p_;
  // 3g/(2l) and 3/(m l^2), computed as Gymnasium's expressions evaluate them.
  double k_sin_ = 0.0, k_u_ = 0.0;
};

/// Bounds of reset()'s uniform draw: theta in [-x_init, x_init], thetadot in
/// [-y_init, y_init] (Gymnasium's reset options; defaults pi and 1).
struct PendulumResetBounds {
  double x_init = 3.14159265358979323846;
  double y_init = 1.0;
};

/// Pendulum-v1 without the time limit (wrap it in TimeLimit(…, 200)).
/// Observation (cos theta, sin theta, thetadot), each rounded to float32 as
/// Gymnasium's float32 observation is. Never terminates.
class PendulumEnv final : public Environment {
 public:
  explicit PendulumEnv(PendulumParams p = {});

  Vec reset(std::uint64_t seed) override { return reset(seed, PendulumResetBounds{}); }
  Vec reset(std::uint64_t seed, const PendulumResetBounds& bounds);
  Step step(const Vec& action) override;
  ActionSpace action_space() const override;
  int observation_dim() const override { return 3; }
  Vec observation() const override;
  Vec state() const override { return state_; }
  void set_state(const Vec& state) override;
  std::unique_ptr<Environment> clone() const override;
  std::string name() const override { return "Pendulum-v1"; }
  int elapsed_steps() const override { return elapsed_; }

  const PendulumParams& params() const { return dynamics_.params(); }
  const GymPendulumDynamics& dynamics() const { return dynamics_; }

 private:
  GymPendulumDynamics dynamics_;
  Rng rng_;
  Vec state_ = Vec::Zero(2);
  int elapsed_ = 0;
  bool was_reset_ = false;
};

}  // namespace lookahead
