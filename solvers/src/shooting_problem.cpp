#include <lookahead/solvers/shooting_problem.hpp>

#include <algorithm>
#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

ShootingProblem::ShootingProblem(std::shared_ptr<const DiscreteDynamics> dynamics,
                                 std::shared_ptr<const StageCost> stage,
                                 std::shared_ptr<const TerminalCost> terminal, int horizon,
                                 Vec u_min, Vec u_max)
    : dynamics_(std::move(dynamics)),
      stage_(std::move(stage)),
      terminal_(std::move(terminal)),
      horizon_(horizon),
      u_min_(std::move(u_min)),
      u_max_(std::move(u_max)) {
  if (!dynamics_) throw Error("ShootingProblem: dynamics is null");
  if (!stage_) throw Error("ShootingProblem: stage cost is null");
  if (horizon_ < 1) throw make_error("ShootingProblem: horizon = ", horizon_, " must be >= 1");
  if (u_min_.size() != u_max_.size())
    throw make_error("ShootingProblem: u_min has ", u_min_.size(), " entries, u_max ",
                     u_max_.size());
  if (u_min_.size() != 0 && u_min_.size() != dynamics_->nu())
    throw make_error("ShootingProblem: bounds have ", u_min_.size(),
                     " entries, the dynamics nu = ", dynamics_->nu());
  for (Eigen::Index i = 0; i < u_min_.size(); ++i)
    if (std::isnan(u_min_(i)) || std::isnan(u_max_(i)) || u_min_(i) > u_max_(i))
      throw make_error("ShootingProblem: u_min[", i, "] = ", u_min_(i), " must be <= u_max[", i,
                       "] = ", u_max_(i));
}

ShootingProblem ShootingProblem::with_horizon(int horizon) const {
  return ShootingProblem(dynamics_, stage_, terminal_, horizon, u_min_, u_max_);
}

Vec ShootingProblem::clamp(const Vec& u) const {
  if (!bounded()) return u;
  return u.cwiseMax(u_min_).cwiseMin(u_max_);
}

void ShootingProblem::check_trajectory(const Trajectory& t, const char* who) const {
  if (t.horizon() != horizon_)
    throw make_error(who, ": trajectory has ", t.horizon(), " controls, the horizon is ", horizon_);
  if (t.x.size() != t.u.size() + 1)
    throw make_error(who, ": trajectory has ", t.x.size(), " states for ", t.u.size(),
                     " controls, expected ", t.u.size() + 1);
  for (const Vec& u : t.u)
    if (u.size() != nu())
      throw make_error(who, ": a control has ", u.size(), " entries, nu = ", nu());
  for (const Vec& x : t.x)
    if (x.size() != nx())
      throw make_error(who, ": a state has ", x.size(), " entries, nx = ", nx());
}

std::vector<Vec> ShootingProblem::start_controls(const Vec& x0, const Trajectory* warm_start,
                                                 const char* who) const {
  std::vector<Vec> u;
  start_controls_into(x0, warm_start, who, u);
  return u;
}

void ShootingProblem::start_controls_into(const Vec& x0, const Trajectory* warm_start,
                                          const char* who, std::vector<Vec>& u) const {
  if (x0.size() != nx()) throw make_error(who, ": x0 has ", x0.size(), " entries, nx = ", nx());
  if (!x0.allFinite()) throw make_error(who, ": x0 is not finite");
  if (warm_start) {
    if (warm_start->horizon() != horizon_)
      throw make_error(who, ": warm start has ", warm_start->horizon(),
                       " controls, the horizon is ", horizon_);
    for (const Vec& w : warm_start->u) {
      if (w.size() != nu())
        throw make_error(who, ": a warm-start control has ", w.size(), " entries, nu = ", nu());
      if (!w.allFinite()) throw make_error(who, ": a warm-start control is not finite");
    }
  }
  u.resize(static_cast<std::size_t>(horizon_));
  for (std::size_t k = 0; k < u.size(); ++k) {
    Vec& uk = u[k];
    if (warm_start)
      uk = warm_start->u[k];
    else
      uk.setZero(nu());
    if (bounded()) uk = uk.cwiseMax(u_min_).cwiseMin(u_max_);
  }
}

double ShootingProblem::rollout(const Vec& x0, const std::vector<Vec>& u, Trajectory& out) const {
  if (static_cast<int>(u.size()) != horizon_)
    throw make_error("ShootingProblem::rollout: ", u.size(), " controls, the horizon is ",
                     horizon_);
  if (x0.size() != nx())
    throw make_error("ShootingProblem::rollout: x0 has ", x0.size(), " entries, nx = ", nx());
  out.u = u;
  out.x.resize(u.size() + 1);
  out.x[0] = x0;
  double total = 0.0;
  for (int k = 0; k < horizon_; ++k) {
    total += stage_->value(k, out.x[k], u[k]);
    dynamics_->step_into(out.x[k], u[k], out.x[k + 1]);
  }
  if (terminal_) total += terminal_->value(out.x.back());
  return total;
}

double ShootingProblem::cost(const Trajectory& t) const {
  check_trajectory(t, "ShootingProblem::cost");
  double total = 0.0;
  for (int k = 0; k < horizon_; ++k) total += stage_->value(k, t.x[k], t.u[k]);
  if (terminal_) total += terminal_->value(t.x.back());
  return total;
}

double ShootingProblem::cost_gradient(const Vec& x0, const std::vector<Vec>& u,
                                      std::vector<Vec>& grad) const {
  if (static_cast<int>(u.size()) != horizon_)
    throw make_error("ShootingProblem::cost_gradient: ", u.size(), " controls, the horizon is ",
                     horizon_);
  std::vector<Vec> x(u.size() + 1);
  std::vector<Mat> Fx(u.size()), Fu(u.size());
  std::vector<StageDerivatives> d(u.size());
  x[0] = x0;
  double total = 0.0;
  for (int k = 0; k < horizon_; ++k) {
    stage_->derivatives(k, x[k], u[k], d[k]);
    total += d[k].value;
    x[k + 1] = dynamics_->step_with_jacobians(x[k], u[k], Fx[k], Fu[k]);
  }
  // Adjoint: lambda_N = dlf/dx_N, lambda_k = l_x + Fx' lambda_{k+1}; dJ/du_k = l_u + Fu'
  // lambda_{k+1}.
  Vec lambda = Vec::Zero(nx());
  if (terminal_) {
    TerminalDerivatives td;
    terminal_->derivatives(x.back(), td);
    total += td.value;
    lambda = td.lx;
  }
  grad.resize(u.size());
  for (int k = horizon_ - 1; k >= 0; --k) {
    grad[k] = d[k].lu + Fu[k].transpose() * lambda;
    lambda = d[k].lx + Fx[k].transpose() * lambda;
  }
  return total;
}

std::vector<Vec> ShootingProblem::constant_controls(const Vec& u) const {
  if (u.size() != nu())
    throw make_error("ShootingProblem: control has ", u.size(), " entries, nu = ", nu());
  return std::vector<Vec>(static_cast<std::size_t>(horizon_), clamp(u));
}

}  // namespace lookahead
