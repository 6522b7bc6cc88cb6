#include <lookahead/dynamics/continuous_dynamics.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

// Central differences balance truncation (h^2) against rounding (eps/h) at h ~ eps^(1/3).
constexpr double kRhsFdStep = 6e-6;

void check_finite_at_least(const char* type, const char* field, double value, double bound,
                           bool strict) {
  const bool ok = std::isfinite(value) && (strict ? value > bound : value >= bound);
  if (!ok)
    throw make_error(type, ": ", field, " = ", value, " must be finite and ",
                     strict ? ">" : ">=", " ", bound);
}

void check_state_size(const char* model, const Vec& x) {
  if (x.size() != 2) throw make_error(model, ": state has ", x.size(), " entries, expected 2");
}

}  // namespace

void ContinuousDynamics::rhs_jacobians(double t, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u,
                                       Eigen::Ref<Mat> A, Eigen::Ref<Mat> B) const {
  const int n = nx();
  const int m = nu();
  if (x.size() != n || u.size() != m || A.rows() != n || A.cols() != n || B.rows() != n ||
      B.cols() != m)
    throw make_error(name(), ": rhs_jacobians got x of size ", x.size(), ", u of size ", u.size(),
                     ", A ", A.rows(), "x", A.cols(), ", B ", B.rows(), "x", B.cols(),
                     "; expected nx = ", n, ", nu = ", m);
  Vec xp = x;
  Vec up = u;
  Vec f_plus(n);
  Vec f_minus(n);
  for (int j = 0; j < n; ++j) {
    const double h = kRhsFdStep * (1.0 + std::abs(x(j)));
    xp(j) = x(j) + h;
    const double hi = xp(j);
    rhs(t, xp, u, f_plus);
    xp(j) = x(j) - h;
    const double lo = xp(j);
    rhs(t, xp, u, f_minus);
    xp(j) = x(j);
    // Divide by the step actually taken after rounding, not the nominal 2h.
    A.col(j) = (f_plus - f_minus) / (hi - lo);
  }
  for (int j = 0; j < m; ++j) {
    const double h = kRhsFdStep * (1.0 + std::abs(u(j)));
    up(j) = u(j) + h;
    const double hi = up(j);
    rhs(t, x, up, f_plus);
    up(j) = u(j) - h;
    const double lo = up(j);
    rhs(t, x, up, f_minus);
    up(j) = u(j);
    B.col(j) = (f_plus - f_minus) / (hi - lo);
  }
}

// --- PendulumOde ---------------------------------------------------------------------------

void PendulumOdeParams::validate() const {
  constexpr const char* type = "PendulumOdeParams";
  check_finite_at_least(type, "g", g, 0.0, false);
  check_finite_at_least(type, "m", m, 0.0, true);
  check_finite_at_least(type, "l", l, 0.0, true);
  check_finite_at_least(type, "b", b, 0.0, false);
}

PendulumOde::PendulumOde(PendulumOdeParams p) : p_(p) {
  p_.validate();
}

void PendulumOde::rhs(double /*t*/, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u,
                      Eigen::Ref<Vec> xdot) const {
  const double inertia = p_.m * p_.l * p_.l;
  xdot(0) = x(1);
  xdot(1) = -(p_.g / p_.l) * std::sin(x(0)) - p_.b / inertia * x(1) + u(0) / inertia;
}

void PendulumOde::rhs_jacobians(double /*t*/, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> /*u*/,
                                Eigen::Ref<Mat> A, Eigen::Ref<Mat> B) const {
  const double inertia = p_.m * p_.l * p_.l;
  A(0, 0) = 0.0;
  A(0, 1) = 1.0;
  A(1, 0) = -(p_.g / p_.l) * std::cos(x(0));
  A(1, 1) = -p_.b / inertia;
  B(0, 0) = 0.0;
  B(1, 0) = 1.0 / inertia;
}

double PendulumOde::energy(const Vec& x) const {
  check_state_size("pendulum-ode", x);
  const double inertia = p_.m * p_.l * p_.l;
  return 0.5 * inertia * x(1) * x(1) + p_.m * p_.g * p_.l * (1.0 - std::cos(x(0)));
}

// --- GymPendulumOde ------------------------------------------------------------------------

void GymPendulumOdeParams::validate() const {
  constexpr const char* type = "GymPendulumOdeParams";
  check_finite_at_least(type, "g", g, 0.0, false);
  check_finite_at_least(type, "m", m, 0.0, true);
  check_finite_at_least(type, "l", l, 0.0, true);
}

GymPendulumOde::GymPendulumOde(GymPendulumOdeParams p) : p_(p) {
  p_.validate();
}

void GymPendulumOde::rhs(double /*t*/, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u,
                         Eigen::Ref<Vec> xdot) const {
  xdot(0) = x(1);
  xdot(1) = 3.0 * p_.g / (2.0 * p_.l) * std::sin(x(0)) + 3.0 / (p_.m * p_.l * p_.l) * u(0);
}

void GymPendulumOde::rhs_jacobians(double /*t*/, Eigen::Ref<const Vec> x,
                                   Eigen::Ref<const Vec> /*u*/, Eigen::Ref<Mat> A,
                                   Eigen::Ref<Mat> B) const {
  A(0, 0) = 0.0;
  A(0, 1) = 1.0;
  A(1, 0) = 3.0 * p_.g / (2.0 * p_.l) * std::cos(x(0));
  A(1, 1) = 0.0;
  B(0, 0) = 0.0;
  B(1, 0) = 3.0 / (p_.m * p_.l * p_.l);
}

double GymPendulumOde::energy(const Vec& x) const {
  check_state_size("pendulum-ode-gym", x);
  return p_.m * p_.l * p_.l * x(1) * x(1) / 6.0 + 0.5 * p_.m * p_.g * p_.l * std::cos(x(0));
}

}  // namespace lookahead
