#pragma once
/// \file
/// Trajectory: N+1 states and N controls, and what a trajectory solver returns.

#include <string>
#include <vector>

#include <lookahead/dynamics/types.hpp>

namespace lookahead {

/// x[0..N] and u[0..N-1]: u[k] takes x[k] to x[k+1].
struct Trajectory {
  std::vector<Vec> x;
  std::vector<Vec> u;
  int horizon() const { return static_cast<int>(u.size()); }
};

/// Why a solve stopped.
enum class SolveStatus {
  Converged,         ///< the solver's own convergence test passed
  MaxIterations,     ///< the iteration cap was reached first
  LineSearchFailed,  ///< no step lowered the cost, even at the largest regularisation
  NumericalFailure,  ///< a non-finite cost or state, or the dynamics failed
};

/// "converged", "max_iterations", "line_search_failed", "numerical_failure".
std::string to_string(SolveStatus s);

/// One accepted (or final failed) iteration of a solve.
struct IterationLog {
  int iteration = 0;
  double cost = 0.0;               ///< cost after the iteration
  double expected_decrease = 0.0;  ///< model-predicted decrease of the accepted step
  double step = 0.0;               ///< line-search step length (1 = full step)
  double regularization = 0.0;     ///< Levenberg-Marquardt mu used
  double control_change = 0.0;     ///< max |u_new - u_old| over stages and entries
  double seconds = 0.0;            ///< wall time since the solve started
};

struct SolveResult {
  Trajectory trajectory;
  double cost = 0.0;
  int iterations = 0;
  SolveStatus status = SolveStatus::MaxIterations;
  std::string message;
  std::vector<IterationLog> log;
  /// Time-varying feedback u = u_k + K_k (x - x_k), when the solver computes it (iLQR).
  std::vector<Mat> feedback;
  bool converged() const { return status == SolveStatus::Converged; }
};

}  // namespace lookahead
