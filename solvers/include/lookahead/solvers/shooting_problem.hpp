#pragma once
/// \file
/// ShootingProblem: minimise sum_k l(k, x_k, u_k) + lf(x_N) over the controls,
/// x_{k+1} = F(x_k, u_k), with box bounds on u. Immutable, shared by threads.

#include <memory>
#include <vector>

#include <lookahead/dynamics/discrete_dynamics.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/trajectory.hpp>

namespace lookahead {

class ShootingProblem {
 public:
  /// `terminal` may be null (no terminal cost). u_min / u_max empty means
  /// unbounded; otherwise both have nu entries with u_min <= u_max. Throws
  /// Error naming the bad argument.
  ShootingProblem(std::shared_ptr<const DiscreteDynamics> dynamics,
                  std::shared_ptr<const StageCost> stage,
                  std::shared_ptr<const TerminalCost> terminal, int horizon, Vec u_min = Vec(),
                  Vec u_max = Vec());

  const DiscreteDynamics& dynamics() const { return *dynamics_; }
  std::shared_ptr<const DiscreteDynamics> dynamics_ptr() const { return dynamics_; }
  const StageCost& stage_cost() const { return *stage_; }
  const TerminalCost* terminal_cost() const { return terminal_.get(); }
  int horizon() const { return horizon_; }
  int nx() const { return dynamics_->nx(); }
  int nu() const { return dynamics_->nu(); }
  bool bounded() const { return u_min_.size() > 0; }
  const Vec& u_min() const { return u_min_; }
  const Vec& u_max() const { return u_max_; }
  /// The same problem with another horizon.
  ShootingProblem with_horizon(int horizon) const;

  /// u clipped into the box (unchanged when unbounded).
  Vec clamp(const Vec& u) const;
  /// Simulates the controls from x0 into `out` (out.u = u) and returns the total cost.
  /// Throws Error on a wrong number or size of controls.
  double rollout(const Vec& x0, const std::vector<Vec>& u, Trajectory& out) const;
  /// Total cost of a trajectory whose states are already simulated.
  double cost(const Trajectory& t) const;
  /// Total cost of the controls from x0 and its gradient with respect to every
  /// control, by one backward (adjoint) pass through the dynamics' Jacobians.
  double cost_gradient(const Vec& x0, const std::vector<Vec>& u, std::vector<Vec>& grad) const;
  /// Controls all equal to `u` (clamped), N of them.
  std::vector<Vec> constant_controls(const Vec& u) const;
  /// Throws Error unless t has horizon() controls of size nu and horizon()+1 states of size nx.
  void check_trajectory(const Trajectory& t, const char* who) const;
  /// The controls every trajectory solver starts from: the warm start's, each
  /// clamped into the box, or zeros (clamped) without one. Throws Error naming
  /// `who` for an x0 of the wrong size or not finite, a warm start of another
  /// horizon, or a warm-start control of the wrong size or not finite — the
  /// one check of a solve's inputs, so every solver refuses the same things.
  std::vector<Vec> start_controls(const Vec& x0, const Trajectory* warm_start,
                                  const char* who) const;
  /// start_controls() into `out`, reusing its storage (no allocation once it
  /// holds horizon() controls of size nu). `out` must not be warm_start->u.
  void start_controls_into(const Vec& x0, const Trajectory* warm_start, const char* who,
                           std::vector<Vec>& out) const;

 private:
  std::shared_ptr<const DiscreteDynamics> dynamics_;
  std::shared_ptr<const StageCost> stage_;
  std::shared_ptr<const TerminalCost> terminal_;
  int horizon_;
  Vec u_min_, u_max_;
};

/// A trajectory optimiser. solve() may be called many times; implementations
/// keep their scratch space in the object, so one solver per thread.
class TrajectorySolver {
 public:
  virtual ~TrajectorySolver() = default;
  virtual std::string name() const = 0;
  /// Optimises from x0. `warm_start` (may be null) gives initial controls
  /// (its states are ignored and re-simulated); otherwise the controls start
  /// at zero clamped into the box.
  virtual SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                            const Trajectory* warm_start) = 0;
  /// solve() into `out`, the same result. The default assigns solve()'s;
  /// solvers that reuse `out`'s storage override it (BoxIlqr on its
  /// fixed-size path then allocates nothing once `out` has held a solve of
  /// this problem). `warm_start` may point into `out`.
  virtual void solve_into(const ShootingProblem& problem, const Vec& x0,
                          const Trajectory* warm_start, SolveResult& out) {
    out = solve(problem, x0, warm_start);
  }
  /// The iteration cap of the next solves, or 0 for a solver without one.
  virtual int iteration_cap() const { return 0; }
  /// Changes that cap between solves (MPC's per-tick budget); a solver
  /// without one ignores it. Error for a cap < 1.
  virtual void set_iteration_cap(int iterations) { (void)iterations; }
};

}  // namespace lookahead
