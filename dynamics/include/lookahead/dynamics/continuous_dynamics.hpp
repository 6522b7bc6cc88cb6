#pragma once
/// \file
/// Continuous-time models xdot = f(t, x, u), and the two pendulum
/// conventions the project integrates with CVODE.

#include <string>

#include <Eigen/Core>

#include <lookahead/dynamics/types.hpp>

namespace lookahead {

/// xdot = f(t, x, u). Immutable; `rhs` is called from CVODE's callbacks, so it
/// takes Eigen::Ref views and must not allocate.
class ContinuousDynamics {
 public:
  virtual ~ContinuousDynamics() = default;
  virtual int nx() const = 0;
  virtual int nu() const = 0;
  virtual void rhs(double t, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u,
                   Eigen::Ref<Vec> xdot) const = 0;
  /// A = df/dx (nx x nx), B = df/du (nx x nu). Default: central differences.
  virtual void rhs_jacobians(double t, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u,
                             Eigen::Ref<Mat> A, Eigen::Ref<Mat> B) const;
  virtual std::string name() const = 0;
};

/// Pendulum with the angle measured from hanging down:
/// theta'' = -(g/l) sin(theta) - b/(m l^2) theta' + u/(m l^2).
struct PendulumOdeParams {
  double g = 9.81;
  double m = 1.0;
  double l = 1.0;
  double b = 0.0;         ///< viscous damping
  void validate() const;  ///< g >= 0, m > 0, l > 0, b >= 0, all finite
};

class PendulumOde final : public ContinuousDynamics {
 public:
  explicit PendulumOde(PendulumOdeParams p = {});
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void rhs(double t, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u,
           Eigen::Ref<Vec> xdot) const override;
  void rhs_jacobians(double t, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u, Eigen::Ref<Mat> A,
                     Eigen::Ref<Mat> B) const override;
  std::string name() const override { return "pendulum-ode"; }
  /// 1/2 m l^2 theta'^2 + m g l (1 - cos theta): 0 at rest hanging down.
  double energy(const Vec& x) const;
  const PendulumOdeParams& params() const { return p_; }

 private:
  PendulumOdeParams p_;
};

/// Gymnasium's convention (angle from upright, uniform rod, I = m l^2 / 3):
/// theta'' = 3g/(2l) sin(theta) + 3/(m l^2) u.
struct GymPendulumOdeParams {
  double g = 10.0;
  double m = 1.0;
  double l = 1.0;
  void validate() const;
};

class GymPendulumOde final : public ContinuousDynamics {
 public:
  explicit GymPendulumOde(GymPendulumOdeParams p = {});
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void rhs(double t, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u,
           Eigen::Ref<Vec> xdot) const override;
  void rhs_jacobians(double t, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u, Eigen::Ref<Mat> A,
                     Eigen::Ref<Mat> B) const override;
  std::string name() const override { return "pendulum-ode-gym"; }
  /// 1/6 m l^2 theta'^2 + 1/2 m g l cos(theta) (pivot height = 0).
  double energy(const Vec& x) const;
  const GymPendulumOdeParams& params() const { return p_; }

 private:
  GymPendulumOdeParams p_;
};

}  // namespace lookahead
