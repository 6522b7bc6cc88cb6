#include <lookahead/solvers/lqr.hpp>

#include <Eigen/Cholesky>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

LqrSolution solve_lqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& Qf,
                      int horizon, const Vec& x0) {
  if (horizon < 1) throw make_error("solve_lqr: horizon = ", horizon, " must be >= 1");
  LqrSolution s;
  s.K.resize(static_cast<std::size_t>(horizon));
  s.P.resize(static_cast<std::size_t>(horizon) + 1);
  s.P[horizon] = Qf;
  for (int k = horizon - 1; k >= 0; --k) {
    const Mat& P = s.P[k + 1];
    const Mat H = R + B.transpose() * P * B;
    const Eigen::LLT<Mat> llt(H);
    if (llt.info() != Eigen::Success) throw Error("solve_lqr: R + B'PB is not positive definite");
    s.K[k] = -llt.solve(B.transpose() * P * A);
    const Mat Acl = A + B * s.K[k];
    s.P[k] = Q + s.K[k].transpose() * R * s.K[k] + Acl.transpose() * P * Acl;
    s.P[k] = 0.5 * (s.P[k] + s.P[k].transpose()).eval();
  }
  s.trajectory.x.resize(static_cast<std::size_t>(horizon) + 1);
  s.trajectory.u.resize(static_cast<std::size_t>(horizon));
  s.trajectory.x[0] = x0;
  for (int k = 0; k < horizon; ++k) {
    s.trajectory.u[k] = s.K[k] * s.trajectory.x[k];
    s.trajectory.x[k + 1] = A * s.trajectory.x[k] + B * s.trajectory.u[k];
  }
  s.cost = x0.dot(s.P[0] * x0);
  return s;
}

}  // namespace lookahead
