#include <lookahead/dynamics/discrete_dynamics.hpp>

#include <algorithm>
#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

void DiscreteDynamics::check_input(const Vec& x, const Vec& u) const {
  if (x.size() != nx())
    throw make_error(name(), ": state has ", x.size(), " entries, expected ", nx());
  if (u.size() != nu())
    throw make_error(name(), ": control has ", u.size(), " entries, expected ", nu());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x(i)))
      throw make_error(name(), ": state[", i, "] = ", x(i), " is not finite");
  for (Eigen::Index i = 0; i < u.size(); ++i)
    if (!std::isfinite(u(i)))
      throw make_error(name(), ": control[", i, "] = ", u(i), " is not finite");
}

void DiscreteDynamics::jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const {
  numeric_jacobians(*this, x, u, Fx, Fu);
}

Vec DiscreteDynamics::step_with_jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const {
  jacobians(x, u, Fx, Fu);
  return step(x, u);
}

void numeric_jacobians(const DiscreteDynamics& f, const Vec& x, const Vec& u, Mat& Fx, Mat& Fu,
                       double h) {
  const int nx = f.nx();
  const int nu = f.nu();
  Fx.resize(nx, nx);
  Fu.resize(nx, nu);
  Vec xp = x;
  Vec up = u;
  for (int j = 0; j < nx; ++j) {
    const double hj = h * (1.0 + std::abs(x(j)));
    xp(j) = x(j) + hj;
    const Vec plus = f.step(xp, u);
    xp(j) = x(j) - hj;
    const Vec minus = f.step(xp, u);
    xp(j) = x(j);
    Fx.col(j) = (plus - minus) / (2.0 * hj);
  }
  for (int j = 0; j < nu; ++j) {
    const double hj = h * (1.0 + std::abs(u(j)));
    up(j) = u(j) + hj;
    const Vec plus = f.step(x, up);
    up(j) = u(j) - hj;
    const Vec minus = f.step(x, up);
    up(j) = u(j);
    Fu.col(j) = (plus - minus) / (2.0 * hj);
  }
}

JacobianCheck check_jacobians(const DiscreteDynamics& f, const Vec& x, const Vec& u, double h) {
  JacobianCheck c;
  f.jacobians(x, u, c.fx, c.fu);
  numeric_jacobians(f, x, u, c.fx_numeric, c.fu_numeric, h);
  auto scaled = [](const Mat& a, const Mat& n) {
    double worst = 0.0;
    for (Eigen::Index i = 0; i < a.size(); ++i)
      worst = std::max(worst, std::abs(a(i) - n(i)) / std::max(1.0, std::abs(n(i))));
    return worst;
  };
  c.max_abs_error_fx = (c.fx - c.fx_numeric).cwiseAbs().maxCoeff();
  c.max_abs_error_fu = (c.fu - c.fu_numeric).cwiseAbs().maxCoeff();
  c.max_scaled_error = std::max(scaled(c.fx, c.fx_numeric), scaled(c.fu, c.fu_numeric));
  return c;
}

}  // namespace lookahead
