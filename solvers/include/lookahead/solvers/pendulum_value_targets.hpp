#pragma once
/// \file
/// Cost-to-go samples of the Pendulum-v1 swing-up cost (pendulum_swingup_cost)
/// for fitting a value V(θ, θ̇): start states on a grid, and from each start
/// the cost of a solved trajectory and the remaining costs along it. How a
/// start is solved is the caller's (long-horizon closed loops polished by
/// iLQR, or iLQR from several warm starts); the grid and the samples are
/// the same whichever solve stands behind them.

#include <functional>
#include <vector>

#include <lookahead/solvers/trajectory.hpp>
#include <lookahead/solvers/value_function.hpp>

namespace lookahead {

/// Start states on a grid: n_theta angles in [-π, π) times n_speed speeds in
/// [-8, 8] (0 when n_speed is 1), angle-major. Error when either is < 1.
std::vector<Vec> pendulum_value_grid(int n_theta, int n_speed);

/// The best trajectory of `horizon` steps from a start (its cost the total
/// swing-up cost), or a result with a non-finite cost when there is none.
/// Called from several threads at once.
using PendulumStartSolve = std::function<SolveResult(const Vec& start)>;

/// For each start, in order: the start with the cost of solve(start), then,
/// every `tail_stride` steps along that trajectory up to half the horizon,
/// the state it visits with the cost still to pay there (0 = no tails).
/// A start whose solve has no finite cost gives no sample. Starts run on
/// `threads` threads; the result does not depend on the thread count.
/// Error for horizon < 1, tail_stride < 0, threads < 1, or a finite solve
/// whose trajectory does not have `horizon` steps.
std::vector<ValueSample> pendulum_value_targets(const std::vector<Vec>& starts, int horizon,
                                                int tail_stride, int threads,
                                                const PendulumStartSolve& solve);

/// Grid dynamic programming of the same cost-to-go: value iteration
/// V(x) <- min_u [c(x, u) + V(F(x, u))] over the Gym step F (PendulumParams
/// defaults) and `torques` evenly spread torques, on `angles` nodes over
/// [-pi, pi) (periodic) times `speeds` nodes over [-max_speed, max_speed],
/// V(F(x, u)) interpolated between nodes. Undiscounted: the upright rest state
/// costs nothing and keeps itself, so V converges to the cost-to-go of a
/// long horizon, cliffs included (one more swing is one more node away, not
/// a blur over a basis function), which long-horizon solves from grid starts
/// see only where their trajectories pass.
struct PendulumDpOptions {
  int angles = 256;         ///< nodes over 2 pi (>= 8)
  int speeds = 161;         ///< nodes over [-8, 8] (>= 3)
  int torques = 21;         ///< evenly over [-2, 2] (>= 2)
  int max_sweeps = 2000;    ///< value-iteration sweeps at most (>= 1)
  double tolerance = 1e-6;  ///< stop when no node moves more (> 0)
  int threads = 1;          ///< the result does not depend on it
  /// V(F(x, u)) Catmull-Rom cubic between nodes (true) or bilinear (false):
  /// bilinear smears the cliffs by about a cell per sweep.
  bool cubic = true;
  /// Throws Error naming the field.
  void validate() const;
};

struct PendulumDpValue {
  PendulumDpOptions options;
  /// V at node (i, j) = values[i * speeds + j]: angle -pi + 2 pi i / angles,
  /// speed -8 + 16 j / (speeds - 1).
  std::vector<double> values;
  int sweeps = 0;
  bool converged = false;  ///< the last sweep moved no node more than tolerance
  double last_change = 0.0;
  /// The state of node (i, j).
  Vec node(int i, int j) const;
  /// V(x) interpolated between the nodes as the sweeps did (the angle
  /// wrapped, the speed clamped).
  double value(const Vec& x) const;
};

/// Runs the value iteration above.
PendulumDpValue pendulum_dp_value(const PendulumDpOptions& options);

/// Every node of the DP as a cost-to-go sample (angle-major).
std::vector<ValueSample> pendulum_dp_value_targets(const PendulumDpValue& dp);

/// Cost-to-go samples of the balance near upright, where a value fitted to
/// swing-ups is least sure (its errors are larger than V itself there, and a
/// fitted bowl off the top holds the pendulum off the top): on an `n` x `n`
/// grid over |theta| <= max_angle, |thetadot| <= max_speed, the cost of the
/// infinite-horizon LQR of the Gym step linearised at the top, run on the
/// nonlinear Gym step for `steps` steps; a state whose LQR torque ever leaves
/// the box gives no sample (the linear law is only optimal inside it). Each
/// sample carries `weight`. Error for n < 2, a bound or weight not > 0, or
/// steps < 1.
std::vector<ValueSample> pendulum_upright_targets(int n = 25, double max_angle = 0.4,
                                                  double max_speed = 1.5, int steps = 200,
                                                  double weight = 10.0);

/// The terminal value MPC (`lookahead value-fit --targets dp`) and the
/// pendulum search use: every node of the grid DP plus the upright LQR
/// samples, fitted on cubic B-splines with a low expectile. The defaults
/// are the measured best on this machine (docs/mpc.md); a coarse DP and basis
/// (e.g. 128 x 81 nodes, 32 x 24 cells) fit in about a second.
struct PendulumTerminalValueOptions {
  PendulumDpOptions dp = {.angles = 512, .speeds = 321, .torques = 5};
  ValueBasis basis = {.kind = ValueBasisKind::BSpline, .theta_cells = 96, .speed_cells = 64};
  ValueFitOptions fit = {.ridge = 1e-5, .folds = 0, .expectile = 0.2, .expectile_rounds = 6};
  double upright_weight = 10.0;  ///< 0: no upright samples
  /// Throws Error naming the field.
  void validate() const;
};

/// Runs the DP, adds the upright samples and fits. With a Grid basis
/// (ValueBasisKind::Grid) nothing is fitted: the value is the DP's own
/// nodes (theta_cells = dp.angles, speed_cells = dp.speeds - 1, speed_scale
/// the pendulum's speed limit, whatever `basis` held), Catmull-Rom between
/// them, so its cliffs are as sharp as the DP's; the upright samples, ridge
/// and expectile are not used. `report` and `dp` (the DP's result) may be
/// null. Error when the DP does not converge.
PeriodicValueFunction fit_pendulum_terminal_value(const PendulumTerminalValueOptions& options,
                                                  ValueFitReport* report = nullptr,
                                                  PendulumDpValue* dp = nullptr);

}  // namespace lookahead
