#pragma once
/// \file
/// BoxIlqr: iterative LQR / box-DDP with control bounds enforced in the
/// backward pass by a projected-Newton box QP (Tassa, Mansard & Todorov 2014,
/// the approach of mpc.pytorch's `pnqp`), a backtracking line search on the
/// true cost and Levenberg-Marquardt regularisation that rises on failure and
/// falls on success.

#include <string>
#include <vector>

#include <lookahead/solvers/box_qp.hpp>
#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead {

/// Names follow mpc.pytorch where they mean the same thing, so settings move over.
struct BoxIlqrOptions {
  int lqr_iter = 50;  ///< maximum iterations (backward + forward pass)
  double eps = 1e-6;  ///< converged when an accepted step moves no control by more than eps
  /// Also converged when an accepted step lowers the cost by less than this
  /// fraction of it (0 disables the test).
  double cost_tolerance = 1e-12;
  double linesearch_decay = 0.2;  ///< step length factor after a rejected step
  int max_linesearch_iter = 10;   ///< step lengths tried per iteration: 1, decay, decay^2, ...
  /// A step is accepted when it lowers the cost by at least this fraction of the
  /// decrease the quadratic model predicts (0: any decrease, as mpc.pytorch).
  double armijo = 0.0;
  double mu_init = 0.0;     ///< initial regularisation added to Q_uu (raised on failure)
  double mu_min = 1e-8;     ///< below this mu is set to 0
  double mu_max = 1e10;     ///< giving up when mu would exceed this
  double mu_factor = 10.0;  ///< mu *= factor on failure, /= factor on success
  /// mpc.pytorch's exit_unconverged: when true, a solve that stops on the
  /// iteration cap says so in its message as an error for the caller (the
  /// status is MaxIterations either way).
  bool exit_unconverged = false;
  BoxQpOptions qp;
  /// Throws Error naming the bad field.
  void validate() const;
};

class BoxIlqr final : public TrajectorySolver {
 public:
  explicit BoxIlqr(BoxIlqrOptions options = {});
  std::string name() const override { return "box_ilqr"; }
  SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                    const Trajectory* warm_start) override;
  const BoxIlqrOptions& options() const { return options_; }
  /// Changes the iteration cap between solves (MPC's per-tick budget).
  void set_max_iterations(int lqr_iter);

 private:
  bool backward_pass(const ShootingProblem& p, double mu);
  double forward_pass(const ShootingProblem& p, const Vec& x0, double alpha, Trajectory& out);
  void linearize(const ShootingProblem& p);

  BoxIlqrOptions options_;
  // Workspace, sized per solve.
  Trajectory nominal_;
  std::vector<Mat> fx_, fu_;
  std::vector<StageDerivatives> ld_;
  TerminalDerivatives lf_;
  std::vector<Vec> k_;
  std::vector<Mat> K_;
  double dv1_ = 0.0, dv2_ = 0.0;
  // Backward- and forward-pass scratch, sized once per solve so the passes
  // themselves do not allocate.
  Vec Vx_, Qx_, Qu_, lo_, hi_, tmp_u_, dx_;
  Mat Vxx_, Qxx_, Quu_, Quu_reg_, Qux_, VxxA_, VxxB_, tmp_ux_, tmp_xx_;
  BoxQpResult qp_;
  Trajectory candidate_;
};

}  // namespace lookahead
