#pragma once
/// \file
/// Trajectory optimisation as a bounded nonlinear least-squares problem solved
/// by Ceres Solver's Levenberg-Marquardt: single shooting (the controls are the
/// unknowns, the states are simulated) and multiple shooting (states and
/// controls are both unknowns, tied by penalised dynamics defects).
///
/// Both need the problem's stage cost, and its terminal cost if it has one, to
/// be a QuadraticCost: a least-squares solver minimises a sum of squared
/// residuals, and a QuadraticCost is exactly one, r = S (x - goal) and
/// S_u (u - u_ref) with S' S = Q and S_u' S_u = R (a symmetric square root, so
/// positive semidefinite Q and R with zero eigenvalues are fine). Any other
/// cost makes solve() throw Error. Jacobians are analytic: the dynamics'
/// Jacobians, chained forward through the rollout for single shooting.
///
/// Ceres is an implementation detail: this header does not include it.

#include <string>

#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead {

/// Settings shared by both Ceres shooting solvers; the names of the
/// tolerances are Ceres' own (Solver::Options), so their meaning carries over.
struct CeresShootingOptions {
  int max_iterations = 100;  ///< Levenberg-Marquardt iterations (Ceres' max_num_iterations)
  /// Converged when |cost change| < function_tolerance * cost.
  double function_tolerance = 1e-12;
  /// Converged when the projected gradient's largest entry is below this.
  double gradient_tolerance = 1e-12;
  /// Converged when |step| <= parameter_tolerance * (|parameters| + parameter_tolerance).
  double parameter_tolerance = 1e-10;
  /// Multiple shooting only: the defect residual is sqrt(defect_weight) *
  /// (x_{k+1} - F(x_k, u_k)). A quadratic penalty, so defects shrink like
  /// 1 / defect_weight but never vanish; larger weights worsen conditioning.
  double defect_weight = 1e4;
  /// Debugging: Ceres compares every analytic Jacobian with numeric
  /// differences at every evaluation; a mismatch beyond
  /// gradient_check_relative_precision ends the solve with NumericalFailure
  /// and Ceres' report in the message. Slow.
  bool check_gradients = false;
  double gradient_check_relative_precision = 1e-6;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// Single shooting: minimises over u_0..u_{N-1} (one Ceres parameter block
/// each, with the problem's box as Ceres bounds) the residual vector of the
/// whole rollout. One residual block couples all controls, so Ceres solves a
/// dense (N (nx + nu) + nx) x (N nu) system per iteration (DENSE_QR): meant for
/// short horizons and small models.
///
/// The result's cost is the problem's own cost of the returned trajectory
/// (for a QuadraticCost twice Ceres' 1/2 |r|^2); `iterations` counts Ceres'
/// iterations after the initial evaluation, as Ceres' BriefReport does; the
/// log has one entry per Ceres iteration including the initial point, with
/// cost = 2 x Ceres' cost, step = the 2-norm of the step and regularization =
/// 1 / trust-region radius (LM's mu); the message is Ceres' BriefReport.
/// Status: Ceres' CONVERGENCE -> Converged, NO_CONVERGENCE -> MaxIterations,
/// FAILURE or USER_FAILURE -> NumericalFailure (the controls are then the
/// initial ones).
class CeresSingleShooting final : public TrajectorySolver {
 public:
  /// Throws Error on invalid options (defect_weight is ignored).
  explicit CeresSingleShooting(CeresShootingOptions options = {});
  std::string name() const override { return "ceres_single_shooting"; }
  /// Throws Error unless the costs are QuadraticCost (see the file comment),
  /// on wrong sizes of x0 or the warm start's controls, or when a cost matrix
  /// has a negative eigenvalue.
  SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                    const Trajectory* warm_start) override;
  const CeresShootingOptions& options() const { return options_; }
  /// Changes the iteration cap between solves (MPC's per-tick budget).
  void set_max_iterations(int max_iterations);

 private:
  CeresShootingOptions options_;
};

/// Multiple shooting: the unknowns are x_1..x_N and u_0..u_{N-1} (x_0 is
/// fixed at x0); residuals are each stage's cost residual (depending on x_k
/// and u_k only), the terminal residual on x_N and the dynamics defects
/// sqrt(defect_weight) (x_{k+1} - F(x_k, u_k)). The Jacobian is block sparse,
/// so Ceres uses SPARSE_NORMAL_CHOLESKY when a sparse library is available
/// (DENSE_QR otherwise).
///
/// This is a penalty method, not an exact constraint: the optimum keeps small
/// defects. So the returned trajectory is the optimised controls with the
/// states re-simulated from x0 (consistent with the dynamics), the cost is
/// the problem's cost of that trajectory, and the message starts with the
/// largest defect max_k |x_{k+1} - F(x_k, u_k)|_inf at Ceres' solution
/// ("max defect 3.2e-07; " then Ceres' BriefReport). The log's cost is the
/// penalised objective (cost + defect_weight |defects|^2). Status, iterations
/// and the rest of the log as CeresSingleShooting.
///
/// Warm start: unlike the other solvers this one uses the warm start's states
/// when it has N+1 of them (x_1..x_N start there, x_0 is always x0), else
/// states simulated from its controls; without a warm start, zero controls
/// clamped into the box and their simulated states.
class CeresMultipleShooting final : public TrajectorySolver {
 public:
  /// Throws Error on invalid options.
  explicit CeresMultipleShooting(CeresShootingOptions options = {});
  std::string name() const override { return "ceres_multiple_shooting"; }
  /// Throws Error as CeresSingleShooting::solve, and on a warm start whose
  /// states have the wrong size.
  SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                    const Trajectory* warm_start) override;
  const CeresShootingOptions& options() const { return options_; }
  /// Changes the iteration cap between solves (MPC's per-tick budget).
  void set_max_iterations(int max_iterations);

 private:
  CeresShootingOptions options_;
};

}  // namespace lookahead
