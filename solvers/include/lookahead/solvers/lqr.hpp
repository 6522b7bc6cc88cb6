#pragma once
/// \file
/// Finite-horizon, unconstrained discrete LQR by the Riccati recursion: the
/// exact optimum that the trajectory solvers are checked against.

#include <vector>

#include <lookahead/dynamics/types.hpp>
#include <lookahead/solvers/trajectory.hpp>

namespace lookahead {

/// min sum_k x_k' Q x_k + u_k' R u_k + x_N' Qf x_N, x_{k+1} = A x_k + B u_k
/// (no factor 1/2, as QuadraticCost). R must be positive definite.
struct LqrSolution {
  std::vector<Mat> K;     ///< u_k = K_k x_k
  std::vector<Mat> P;     ///< cost-to-go x' P_k x, P_N = Qf
  Trajectory trajectory;  ///< from the given x0
  double cost = 0.0;      ///< x0' P_0 x0
};

LqrSolution solve_lqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& Qf,
                      int horizon, const Vec& x0);

}  // namespace lookahead
