#pragma once
/// \file
/// DiscreteDynamics: x_{k+1} = F(x_k, u_k), the face that trajectory solvers
/// differentiate through, and a finite-difference Jacobian checker.

#include <string>

#include <lookahead/dynamics/types.hpp>

namespace lookahead {

/// A discrete-time model. Implementations are immutable after construction,
/// so one object can be shared by threads.
class DiscreteDynamics {
 public:
  virtual ~DiscreteDynamics() = default;
  virtual int nx() const = 0;
  virtual int nu() const = 0;
  /// The next state. Throws Error on wrong sizes or non-finite input.
  virtual Vec step(const Vec& x, const Vec& u) const = 0;
  /// step() into an existing vector, so hot loops need not allocate; models
  /// override it when they can write in place. `next` must not alias x or u.
  virtual void step_into(const Vec& x, const Vec& u, Vec& next) const { next = step(x, u); }
  /// Fx = dF/dx (nx x nx), Fu = dF/du (nx x nu). Default: central differences.
  virtual void jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const;
  /// The next state and its Jacobians in one call; models that get both from
  /// one computation (CVODES sensitivities) override it.
  virtual Vec step_with_jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const;
  virtual std::string name() const = 0;

 protected:
  /// Throws Error naming this model when x or u has the wrong size or is not finite.
  void check_input(const Vec& x, const Vec& u) const;
};

/// Central-difference Jacobians of `f.step` with per-coordinate step h*(1+|v|).
void numeric_jacobians(const DiscreteDynamics& f, const Vec& x, const Vec& u, Mat& Fx, Mat& Fu,
                       double h = 1e-6);

/// How far a model's analytic Jacobians are from central differences.
struct JacobianCheck {
  double max_abs_error_fx = 0.0;
  double max_abs_error_fu = 0.0;
  /// Largest |analytic - numeric| / max(1, |numeric|) over both matrices.
  double max_scaled_error = 0.0;
  Mat fx, fu;  ///< analytic
  Mat fx_numeric, fu_numeric;
  bool ok(double tol) const { return max_scaled_error <= tol; }
};

/// Compares `f.jacobians` with `numeric_jacobians` at (x, u).
JacobianCheck check_jacobians(const DiscreteDynamics& f, const Vec& x, const Vec& u,
                              double h = 1e-6);

}  // namespace lookahead
