#pragma once
/// \file
/// Nonlinear least squares by Ceres: min_p 1/2 |r(p)|^2 with optional bounds,
/// for fitting models to data (learned-model MPC, value fitting). The caller
/// gives the residuals and their Jacobian; Ceres stays out of this header.

#include <functional>
#include <string>

#include <lookahead/dynamics/types.hpp>

namespace lookahead {

struct LeastSquaresProblem {
  int num_parameters = 0;
  int num_residuals = 0;
  /// Fills r (num_residuals) at p and, when J is not null, the Jacobian
  /// (num_residuals x num_parameters). Returns false when p is infeasible.
  std::function<bool(const Vec& p, Vec& r, Mat* J)> evaluate;
  Vec lower, upper;  ///< empty = unbounded; else num_parameters entries each
};

struct LeastSquaresOptions {
  int max_iterations = 100;
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  void validate() const;  ///< throws Error naming the field
};

struct LeastSquaresResult {
  Vec parameters;
  double cost = 0.0;  ///< 1/2 |r|^2 at the solution
  int iterations = 0;
  bool converged = false;
  std::string message;  ///< Ceres' brief report
};

/// Throws Error on inconsistent sizes; what the optimiser did is in the result.
LeastSquaresResult solve_least_squares(const LeastSquaresProblem& problem, const Vec& initial,
                                       const LeastSquaresOptions& options = {});

}  // namespace lookahead
