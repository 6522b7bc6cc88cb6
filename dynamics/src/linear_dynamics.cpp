#include <lookahead/dynamics/linear_dynamics.hpp>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

LinearDynamics::LinearDynamics(Mat A, Mat B, Vec c)
    : A_(std::move(A)), B_(std::move(B)), c_(std::move(c)) {
  if (A_.rows() == 0 || A_.rows() != A_.cols())
    throw make_error("LinearDynamics: A is ", A_.rows(), "x", A_.cols(), ", expected square");
  if (B_.rows() != A_.rows() || B_.cols() == 0)
    throw make_error("LinearDynamics: B is ", B_.rows(), "x", B_.cols(), ", expected ", A_.rows(),
                     "xnu with nu >= 1");
  if (c_.size() == 0) c_ = Vec::Zero(A_.rows());
  if (c_.size() != A_.rows())
    throw make_error("LinearDynamics: c has ", c_.size(), " entries, expected ", A_.rows());
}

Vec LinearDynamics::step(const Vec& x, const Vec& u) const {
  check_input(x, u);
  return A_ * x + B_ * u + c_;
}

void LinearDynamics::jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const {
  check_input(x, u);
  Fx = A_;
  Fu = B_;
}

}  // namespace lookahead
