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

}  // namespace lookahead
