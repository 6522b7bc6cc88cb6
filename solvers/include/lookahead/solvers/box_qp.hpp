#pragma once
/// \file
/// A small dense box-constrained QP, min 1/2 x'Hx + g'x s.t. lo <= x <= hi,
/// by projected Newton (Bertsekas 1982; the form used in box-DDP by Tassa,
/// Mansard & Todorov 2014): the clamped set is fixed from the gradient, a
/// Newton step is taken on the free set, and a projected Armijo line search
/// keeps the iterate feasible. It is what BoxIlqr solves at every stage.

#include <lookahead/dynamics/types.hpp>

#include <Eigen/Cholesky>

namespace lookahead {

struct BoxQpOptions {
  int max_iterations = 100;
  double min_gradient = 1e-10;  ///< stop when the free gradient's norm falls below this
  double min_relative_improvement = 1e-12;
  double step_decrease = 0.6;  ///< line-search backtracking factor
  double min_step = 1e-22;
  double armijo = 0.1;  ///< sufficient-decrease fraction
  void validate() const;
};

enum class BoxQpStatus {
  Converged,   ///< small free gradient or improvement
  AllClamped,  ///< every entry at a bound with the gradient pushing outward
  MaxIterations,
  NotPositiveDefinite,  ///< H restricted to the free set is not positive definite
  LineSearchFailed,
};

struct BoxQpResult {
  Vec x;
  /// true where x is free (not clamped at a bound) at the solution
  Eigen::Array<bool, Eigen::Dynamic, 1> free;
  /// Cholesky factor of H on the free entries (in their order), for gains
  // Factored from an empty matrix so that copying a fresh result never reads
  // Eigen's uninitialised status field (UBSan reports it).
  Eigen::LLT<Mat> free_factor{Mat()};
  BoxQpStatus status = BoxQpStatus::MaxIterations;
  int iterations = 0;
  double value = 0.0;
  bool ok() const {
    return status == BoxQpStatus::Converged || status == BoxQpStatus::AllClamped ||
           status == BoxQpStatus::MaxIterations;
  }
};

/// Solves the QP from the starting point x0 (clamped into the box). H must be
/// symmetric; sizes are checked (Error). Bounds may be infinite.
BoxQpResult solve_box_qp(const Mat& H, const Vec& g, const Vec& lo, const Vec& hi, const Vec& x0,
                         const BoxQpOptions& options = {});
/// The same, into `out`, reusing its storage (no allocation for one variable).
void solve_box_qp(const Mat& H, const Vec& g, const Vec& lo, const Vec& hi, const Vec& x0,
                  const BoxQpOptions& options, BoxQpResult& out);

}  // namespace lookahead
