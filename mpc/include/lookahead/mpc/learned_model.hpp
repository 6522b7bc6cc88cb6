#pragma once
/// \file
/// MPC without access to the dynamics: collect transitions from the plant,
/// fit a model by Ceres least squares, plan with it. Two models of the
/// pendulum, both with x = (theta, thetadot), u = (torque):
///  * the Gym step with its physical parameters g and l fitted (m is held: in
///    the Gym step only 3g/(2l) and 3/(m l^2) are identifiable);
///  * a generic feature model: thetadot+ = thetadot + dt w' phi(x, u) with phi
///    every monomial of degree <= 2 in (cos theta, sin theta, thetadot, u), and
///    theta+ = theta + dt thetadot+ (the kinematics are assumed, the dynamics
///    learned). It has no speed clip: the plant's clip at 8 rad/s is not
///    something it knows.

#include <cstdint>
#include <memory>
#include <vector>

#include <lookahead/dynamics/discrete_dynamics.hpp>
#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/solvers/least_squares.hpp>

namespace lookahead {

struct Transition {
  Vec x, u, next;
  int episode = 0;  ///< transitions of one episode are consecutive
};

/// `episodes` episodes of `steps` steps with torques uniform in the action
/// box, each from env.reset(seed + i). The environment's time limit, if any,
/// ends an episode early.
std::vector<Transition> collect_random_transitions(Environment& env, int episodes, int steps,
                                                   std::uint64_t seed);

struct PendulumFit {
  PendulumParams params;  ///< the initial guess with g and l replaced by the fit
  LeastSquaresResult fit;
  int samples_used = 0;  ///< transitions whose speed did not hit the clip
};

/// Fits g and l of Pendulum-v1's step to the transitions (residuals: the
/// predicted minus the observed next speed), starting from `guess`.
PendulumFit fit_pendulum_parameters(const std::vector<Transition>& data,
                                    const PendulumParams& guess);

class FeatureDynamics final : public DiscreteDynamics {
 public:
  static constexpr int kFeatures = 15;
  /// weights has kFeatures entries; dt > 0.
  FeatureDynamics(Vec weights, double dt);
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  Vec step(const Vec& x, const Vec& u) const override;
  void jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const override;
  std::string name() const override { return "pendulum-features"; }
  /// phi(x, u) and, when d is not null, dphi/d(theta, thetadot, u) (kFeatures x 3).
  static void features(const Vec& x, const Vec& u, Vec& phi, Mat* d);
  const Vec& weights() const { return w_; }
  double dt() const { return dt_; }

 private:
  Vec w_;
  double dt_;
};

struct FeatureFit {
  std::shared_ptr<const FeatureDynamics> model;
  LeastSquaresResult fit;
  int samples_used = 0;
};

/// Least-squares weights (with a small ridge penalty `ridge` on them) from the
/// transitions whose speed did not hit the plant's clip `max_speed`.
FeatureFit fit_feature_model(const std::vector<Transition>& data, double dt, double max_speed,
                             double ridge = 1e-6);

struct PredictionError {
  double one_step_rmse = 0.0;    ///< over (wrapped angle, speed) of every transition
  double multi_step_rmse = 0.0;  ///< after `horizon` open-loop steps on the recorded torques
  int horizon = 0;
  int segments = 0;  ///< multi-step segments evaluated
};

/// How well `model` predicts held-out transitions, one step and `horizon` steps ahead.
PredictionError prediction_error(const DiscreteDynamics& model, const std::vector<Transition>& test,
                                 int horizon);

}  // namespace lookahead
