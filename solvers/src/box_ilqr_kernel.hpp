#pragma once
// Internal to the solvers library: the per-stage work of BoxIlqr (linearise,
// backward pass with the box QP, forward pass with the line search's step
// length) behind one small interface, so one iteration loop (box_ilqr.cpp)
// drives either the dynamic-size kernel or a fixed-size one
// (box_ilqr_fixed.cpp). Virtual calls are per pass, never per stage.

#include <memory>
#include <vector>

#include <lookahead/solvers/box_qp.hpp>
#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead::detail {

class IlqrKernel {
 public:
  virtual ~IlqrKernel() = default;
  /// Sizes the workspace for p's horizon (no allocation when it is unchanged)
  /// and zeroes the gains: every solve starts from k = 0, K = 0.
  virtual void start(const ShootingProblem& p) = 0;
  /// Stage-cost and dynamics derivatives along `nominal`. Throws Error.
  virtual void linearize(const ShootingProblem& p, const Trajectory& nominal) = 0;
  /// Gains k, K and the expected decrease terms; false when Q_uu (+ mu) is not
  /// positive definite or the value function is not finite.
  virtual bool backward_pass(const ShootingProblem& p, const Trajectory& nominal, double mu,
                             const BoxQpOptions& qp) = 0;
  /// u = clamp(u_nom + alpha k + K (x - x_nom)) simulated from x0 into `out`;
  /// the total cost. May throw Error (the dynamics).
  virtual double forward_pass(const ShootingProblem& p, const Vec& x0, double alpha,
                              const Trajectory& nominal, Trajectory& out) = 0;
  /// max over stages and entries of |k|.
  virtual double max_step() const = 0;
  /// The gains K into `out` (reusing its storage).
  virtual void feedback(std::vector<Mat>& out) const = 0;
  double dv1() const { return dv1_; }
  double dv2() const { return dv2_; }

 protected:
  double dv1_ = 0.0, dv2_ = 0.0;
};

std::unique_ptr<IlqrKernel> make_dynamic_ilqr_kernel();
/// Whether a fixed-size kernel is compiled for (nx, nu).
bool has_fixed_ilqr_kernel(int nx, int nu);
/// The fixed-size kernel for (nx, nu); null when none is compiled.
std::unique_ptr<IlqrKernel> make_fixed_ilqr_kernel(int nx, int nu);

}  // namespace lookahead::detail
