#pragma once
/// \file
/// Stage and terminal costs with their derivatives, and the quadratic cost
/// of the Pendulum-v1 swing-up (with angle-wrapped state residuals).

#include <vector>

#include <lookahead/dynamics/types.hpp>

namespace lookahead {

/// l(k, x, u) and its first and second derivatives.
struct StageDerivatives {
  double value = 0.0;
  Vec lx, lu;
  Mat lxx, luu, lux;  ///< lux is nu x nx
};

/// A stage cost l(k, x, u). Immutable; shared between threads.
class StageCost {
 public:
  virtual ~StageCost() = default;
  virtual double value(int k, const Vec& x, const Vec& u) const = 0;
  /// Default: central differences of value() (gradient) and of the gradient (Hessian).
  virtual void derivatives(int k, const Vec& x, const Vec& u, StageDerivatives& d) const;
};

/// lf(x) and its derivatives.
struct TerminalDerivatives {
  double value = 0.0;
  Vec lx;
  Mat lxx;
};

class TerminalCost {
 public:
  virtual ~TerminalCost() = default;
  virtual double value(const Vec& x) const = 0;
  /// Default: central differences.
  virtual void derivatives(const Vec& x, TerminalDerivatives& d) const;
};

/// l(x, u) = r(x)' Q r(x) + (u - u_ref)' R (u - u_ref), with r(x) = x - goal and
/// the entries listed in `angle_dims` wrapped to [-pi, pi) (so an angle of
/// 2 pi costs nothing; the derivative of the wrap is 1 away from its jump).
/// No factor 1/2: with Q = diag(1, 0.1), R = 0.001, goal (0, 0) and angle
/// dimension 0 this is exactly minus Pendulum-v1's reward.
/// As a TerminalCost it is r(x)' Q r(x).
class QuadraticCost final : public StageCost, public TerminalCost {
 public:
  /// Q is nx x nx, R nu x nu (both symmetric, positive semidefinite); u_ref
  /// defaults to zero. Throws Error on mismatched sizes or an angle index out of range.
  QuadraticCost(Vec goal, Mat Q, Mat R, std::vector<int> angle_dims = {}, Vec u_ref = Vec());

  double value(int k, const Vec& x, const Vec& u) const override;
  void derivatives(int k, const Vec& x, const Vec& u, StageDerivatives& d) const override;
  double value(const Vec& x) const override;
  void derivatives(const Vec& x, TerminalDerivatives& d) const override;

  /// x - goal with the angle entries wrapped.
  Vec residual(const Vec& x) const;
  const Vec& goal() const { return goal_; }
  const Mat& Q() const { return Q_; }
  const Mat& R() const { return R_; }

 private:
  double residual_entry(const Vec& x, Eigen::Index i) const;

  Vec goal_;
  Mat Q_, R_;
  std::vector<int> angle_dims_;
  Vec u_ref_;
  // Diagonal Q and R (the common case) are evaluated entry by entry, without
  // temporaries: the cost sits in every solver's inner loop.
  bool diagonal_ = false;
  Vec q_diag_, r_diag_;
  std::vector<char> is_angle_;
};

/// The Pendulum-v1 swing-up cost: Q = diag(1, 0.1), R = 0.001, goal upright (0, 0), angle wrapped.
QuadraticCost pendulum_swingup_cost();

}  // namespace lookahead
