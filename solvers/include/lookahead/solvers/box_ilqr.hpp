#pragma once
/// \file
/// BoxIlqr: iterative LQR / box-DDP with control bounds enforced in the
/// backward pass by a projected-Newton box QP (Tassa, Mansard & Todorov 2014,
/// the approach of mpc.pytorch's `pnqp`), a backtracking line search on the
/// true cost and Levenberg-Marquardt regularisation that rises on failure and
/// falls on success.
///
/// Small problems run on a fixed-size kernel: when (nx, nu) is one that is
/// compiled (today (2, 1), the pendulum) the passes use Eigen fixed-size
/// types, the same operations in the same order as the dynamic-size kernel
/// (results bit-identical), and a solve allocates nothing once the solver and
/// the result it writes into have held a solve of that horizon.

#include <memory>
#include <string>
#include <vector>

#include <lookahead/solvers/box_qp.hpp>
#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead {

namespace detail {
class IlqrKernel;
}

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
  /// Use the fixed-size kernel when one is compiled for the problem's (nx, nu);
  /// false forces the dynamic-size kernel (to compare the two).
  bool fixed_size = true;
  /// Throws Error naming the bad field.
  void validate() const;
};

class BoxIlqr final : public TrajectorySolver {
 public:
  explicit BoxIlqr(BoxIlqrOptions options = {});
  ~BoxIlqr() override;
  BoxIlqr(BoxIlqr&&) noexcept;
  BoxIlqr& operator=(BoxIlqr&&) noexcept;
  std::string name() const override { return "box_ilqr"; }
  SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                    const Trajectory* warm_start) override;
  void solve_into(const ShootingProblem& problem, const Vec& x0, const Trajectory* warm_start,
                  SolveResult& out) override;
  const BoxIlqrOptions& options() const { return options_; }
  /// Changes the iteration cap between solves (MPC's per-tick budget).
  void set_max_iterations(int lqr_iter);
  int iteration_cap() const override { return options_.lqr_iter; }
  void set_iteration_cap(int iterations) override { set_max_iterations(iterations); }
  /// Whether a fixed-size kernel is compiled for (nx, nu).
  static bool has_fixed_size_kernel(int nx, int nu);
  /// Whether a solve of `problem` runs on the fixed-size kernel with these options.
  bool uses_fixed_size(const ShootingProblem& problem) const;

 private:
  BoxIlqrOptions options_;
  // Workspace, kept between solves: the kernels (made on first use) hold the
  // per-stage derivatives and gains; the loop holds the trajectories.
  std::unique_ptr<detail::IlqrKernel> dynamic_kernel_, fixed_kernel_;
  int fixed_nx_ = 0, fixed_nu_ = 0;  ///< what fixed_kernel_ was made for
  std::vector<Vec> u0_;
  Trajectory nominal_, candidate_;
};

}  // namespace lookahead
