#pragma once
/// \file
/// Affine discrete dynamics x+ = A x + B u + c: exact reference problems for
/// the solvers' tests, and the shape of locally fitted models.

#include <string>

#include <lookahead/dynamics/discrete_dynamics.hpp>

namespace lookahead {

class LinearDynamics final : public DiscreteDynamics {
 public:
  /// A is nx x nx, B nx x nu, c nx (empty = zero). Throws Error on mismatched sizes.
  LinearDynamics(Mat A, Mat B, Vec c = Vec());
  int nx() const override { return static_cast<int>(A_.rows()); }
  int nu() const override { return static_cast<int>(B_.cols()); }
  Vec step(const Vec& x, const Vec& u) const override;
  void jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const override;
  std::string name() const override { return "linear"; }
  const Mat& A() const { return A_; }
  const Mat& B() const { return B_; }
  const Vec& c() const { return c_; }

 private:
  Mat A_, B_;
  Vec c_;
};

}  // namespace lookahead
