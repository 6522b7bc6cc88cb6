#include <lookahead/solvers/cost.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>

namespace lookahead {

namespace {

// Central-difference gradient of a scalar function of one vector.
template <typename F>
Vec fd_gradient(const F& f, Vec v) {
  Vec g(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double h = 1e-5 * (1.0 + std::abs(v(i)));
    const double vi = v(i);
    v(i) = vi + h;
    const double plus = f(v);
    v(i) = vi - h;
    const double minus = f(v);
    v(i) = vi;
    g(i) = (plus - minus) / (2.0 * h);
  }
  return g;
}

}  // namespace

void StageCost::derivatives(int k, const Vec& x, const Vec& u, StageDerivatives& d) const {
  const Eigen::Index nx = x.size(), nu = u.size();
  Vec z(nx + nu);
  z << x, u;
  auto f = [&](const Vec& v) { return value(k, v.head(nx), v.tail(nu)); };
  auto grad = [&](const Vec& v) { return fd_gradient(f, v); };
  d.value = value(k, x, u);
  const Vec g = grad(z);
  Mat H(nx + nu, nx + nu);
  for (Eigen::Index i = 0; i < nx + nu; ++i) {
    const double h = 1e-4 * (1.0 + std::abs(z(i)));
    Vec zp = z, zm = z;
    zp(i) += h;
    zm(i) -= h;
    H.col(i) = (grad(zp) - grad(zm)) / (2.0 * h);
  }
  H = 0.5 * (H + H.transpose()).eval();
  d.lx = g.head(nx);
  d.lu = g.tail(nu);
  d.lxx = H.topLeftCorner(nx, nx);
  d.luu = H.bottomRightCorner(nu, nu);
  d.lux = H.bottomLeftCorner(nu, nx);
}

void TerminalCost::derivatives(const Vec& x, TerminalDerivatives& d) const {
  auto f = [&](const Vec& v) { return value(v); };
  d.value = value(x);
  d.lx = fd_gradient(f, x);
  d.lxx.resize(x.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = 1e-4 * (1.0 + std::abs(x(i)));
    Vec xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    d.lxx.col(i) = (fd_gradient(f, xp) - fd_gradient(f, xm)) / (2.0 * h);
  }
  d.lxx = 0.5 * (d.lxx + d.lxx.transpose()).eval();
}

QuadraticCost::QuadraticCost(Vec goal, Mat Q, Mat R, std::vector<int> angle_dims, Vec u_ref)
    : goal_(std::move(goal)),
      Q_(std::move(Q)),
      R_(std::move(R)),
      angle_dims_(std::move(angle_dims)),
      u_ref_(std::move(u_ref)) {
  const Eigen::Index nx = goal_.size();
  if (Q_.rows() != nx || Q_.cols() != nx)
    throw make_error("QuadraticCost: Q is ", Q_.rows(), "x", Q_.cols(), ", expected ", nx, "x", nx,
                     " (the goal has ", nx, " entries)");
  if (R_.rows() != R_.cols()) throw make_error("QuadraticCost: R is ", R_.rows(), "x", R_.cols());
  if (u_ref_.size() == 0) u_ref_ = Vec::Zero(R_.rows());
  if (u_ref_.size() != R_.rows())
    throw make_error("QuadraticCost: u_ref has ", u_ref_.size(), " entries, R is ", R_.rows(), "x",
                     R_.cols());
  for (int d : angle_dims_)
    if (d < 0 || d >= nx)
      throw make_error("QuadraticCost: angle dimension ", d, " is not in [0, ", nx, ")");
  if (!Q_.allFinite() || !R_.allFinite() || !goal_.allFinite())
    throw Error("QuadraticCost: Q, R and goal must be finite");
  if ((Q_ - Q_.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + Q_.cwiseAbs().maxCoeff()) ||
      (R_ - R_.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + R_.cwiseAbs().maxCoeff()))
    throw Error("QuadraticCost: Q and R must be symmetric");
  const auto is_diagonal = [](const Mat& M) {
    return (M - Mat(M.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0;
  };
  diagonal_ = is_diagonal(Q_) && is_diagonal(R_);
  q_diag_ = Q_.diagonal();
  r_diag_ = R_.diagonal();
  is_angle_.assign(static_cast<std::size_t>(nx), 0);
  for (int d : angle_dims_) is_angle_[static_cast<std::size_t>(d)] = 1;
}

double QuadraticCost::residual_entry(const Vec& x, Eigen::Index i) const {
  const double r = x(i) - goal_(i);
  return is_angle_[static_cast<std::size_t>(i)] ? angle_normalize(r) : r;
}

Vec QuadraticCost::residual(const Vec& x) const {
  if (x.size() != goal_.size())
    throw make_error("QuadraticCost: state has ", x.size(), " entries, expected ", goal_.size());
  Vec r = x - goal_;
  for (int d : angle_dims_) r(d) = angle_normalize(r(d));
  return r;
}

double QuadraticCost::value(int /*k*/, const Vec& x, const Vec& u) const {
  if (diagonal_ && x.size() == goal_.size() && u.size() == u_ref_.size()) {
    double total = 0.0;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double r = residual_entry(x, i);
      total += q_diag_(i) * r * r;
    }
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      const double du = u(i) - u_ref_(i);
      total += r_diag_(i) * du * du;
    }
    return total;
  }
  const Vec r = residual(x);
  const Vec du = u - u_ref_;
  return r.dot(Q_ * r) + du.dot(R_ * du);
}

void QuadraticCost::derivatives(int k, const Vec& x, const Vec& u, StageDerivatives& d) const {
  if (diagonal_ && x.size() == goal_.size() && u.size() == u_ref_.size()) {
    // Resizing to the same size does not reallocate: no heap traffic here.
    d.lx.resize(x.size());
    d.lu.resize(u.size());
    d.value = 0.0;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double r = residual_entry(x, i);
      d.value += q_diag_(i) * r * r;
      d.lx(i) = 2.0 * q_diag_(i) * r;
    }
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      const double du = u(i) - u_ref_(i);
      d.value += r_diag_(i) * du * du;
      d.lu(i) = 2.0 * r_diag_(i) * du;
    }
    d.lxx = Q_;
    d.lxx *= 2.0;
    d.luu = R_;
    d.luu *= 2.0;
    d.lux.setZero(u.size(), x.size());
    return;
  }
  const Vec r = residual(x);
  const Vec du = u - u_ref_;
  d.value = value(k, x, u);
  d.lx = 2.0 * (Q_ * r);
  d.lu = 2.0 * (R_ * du);
  d.lxx = 2.0 * Q_;
  d.luu = 2.0 * R_;
  d.lux = Mat::Zero(u.size(), x.size());
}

double QuadraticCost::value(const Vec& x) const {
  const Vec r = residual(x);
  return r.dot(Q_ * r);
}

void QuadraticCost::derivatives(const Vec& x, TerminalDerivatives& d) const {
  const Vec r = residual(x);
  d.value = r.dot(Q_ * r);
  d.lx = 2.0 * (Q_ * r);
  d.lxx = 2.0 * Q_;
}

QuadraticCost pendulum_swingup_cost() {
  Mat Q = Mat::Zero(2, 2);
  Q.diagonal() << 1.0, 0.1;
  return QuadraticCost(Vec::Zero(2), Q, Mat::Constant(1, 1, 0.001), {0});
}

}  // namespace lookahead
