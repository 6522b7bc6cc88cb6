#include <lookahead/solvers/box_ilqr.hpp>

#include <chrono>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>

#include "box_ilqr_kernel.hpp"

namespace lookahead {

void BoxIlqrOptions::validate() const {
  if (lqr_iter < 1) throw make_error("BoxIlqrOptions: lqr_iter = ", lqr_iter, " must be >= 1");
  if (!(eps >= 0)) throw make_error("BoxIlqrOptions: eps = ", eps, " must be >= 0");
  if (!(cost_tolerance >= 0))
    throw make_error("BoxIlqrOptions: cost_tolerance = ", cost_tolerance, " must be >= 0");
  if (!(linesearch_decay > 0 && linesearch_decay < 1))
    throw make_error("BoxIlqrOptions: linesearch_decay = ", linesearch_decay, " must be in (0, 1)");
  if (max_linesearch_iter < 1)
    throw make_error("BoxIlqrOptions: max_linesearch_iter = ", max_linesearch_iter,
                     " must be >= 1");
  if (!(armijo >= 0 && armijo < 1))
    throw make_error("BoxIlqrOptions: armijo = ", armijo, " must be in [0, 1)");
  if (!(mu_init >= 0) || !std::isfinite(mu_init))
    throw make_error("BoxIlqrOptions: mu_init = ", mu_init, " must be finite and >= 0");
  if (!(mu_min > 0)) throw make_error("BoxIlqrOptions: mu_min = ", mu_min, " must be > 0");
  if (!(mu_max > mu_min))
    throw make_error("BoxIlqrOptions: mu_max = ", mu_max, " must be > mu_min = ", mu_min);
  if (!(mu_factor > 1)) throw make_error("BoxIlqrOptions: mu_factor = ", mu_factor, " must be > 1");
  qp.validate();
}

BoxIlqr::BoxIlqr(BoxIlqrOptions options) : options_(options) {
  options_.validate();
}

BoxIlqr::~BoxIlqr() = default;
BoxIlqr::BoxIlqr(BoxIlqr&&) noexcept = default;
BoxIlqr& BoxIlqr::operator=(BoxIlqr&&) noexcept = default;

bool BoxIlqr::has_fixed_size_kernel(int nx, int nu) {
  return detail::has_fixed_ilqr_kernel(nx, nu);
}

bool BoxIlqr::uses_fixed_size(const ShootingProblem& p) const {
  return options_.fixed_size && has_fixed_size_kernel(p.nx(), p.nu());
}

void BoxIlqr::set_max_iterations(int lqr_iter) {
  if (lqr_iter < 1) throw make_error("BoxIlqr: lqr_iter = ", lqr_iter, " must be >= 1");
  options_.lqr_iter = lqr_iter;
}

namespace {

// The dynamic-size kernel: any nx, nu; the box QP of box_qp.cpp.
class DynamicIlqrKernel final : public detail::IlqrKernel {
 public:
  void start(const ShootingProblem& p) override {
    const int N = p.horizon();
    fx_.assign(N, Mat());
    fu_.assign(N, Mat());
    ld_.assign(N, StageDerivatives());
    k_.assign(N, Vec::Zero(p.nu()));
    K_.assign(N, Mat::Zero(p.nu(), p.nx()));
  }

  void linearize(const ShootingProblem& p, const Trajectory& nominal) override {
    const int N = p.horizon();
    for (int k = 0; k < N; ++k) {
      p.stage_cost().derivatives(k, nominal.x[k], nominal.u[k], ld_[k]);
      p.dynamics().jacobians(nominal.x[k], nominal.u[k], fx_[k], fu_[k]);
    }
    if (p.terminal_cost()) {
      p.terminal_cost()->derivatives(nominal.x[N], lf_);
    } else {
      lf_.value = 0.0;
      lf_.lx = Vec::Zero(p.nx());
      lf_.lxx = Mat::Zero(p.nx(), p.nx());
    }
  }

  bool backward_pass(const ShootingProblem& p, const Trajectory& nominal, double mu,
                     const BoxQpOptions& qp_options) override {
    const int N = p.horizon();
    const int nu = p.nu();
    const double inf = std::numeric_limits<double>::infinity();
    Vx_ = lf_.lx;
    Vxx_ = lf_.lxx;
    dv1_ = dv2_ = 0.0;
    for (int k = N - 1; k >= 0; --k) {
      const Mat& A = fx_[k];
      const Mat& B = fu_[k];
      const StageDerivatives& l = ld_[k];
      Qx_ = l.lx;
      Qx_.noalias() += A.transpose() * Vx_;
      Qu_ = l.lu;
      Qu_.noalias() += B.transpose() * Vx_;
      VxxA_.noalias() = Vxx_ * A;
      VxxB_.noalias() = Vxx_ * B;
      Qxx_ = l.lxx;
      Qxx_.noalias() += A.transpose() * VxxA_;
      Quu_ = l.luu;
      Quu_.noalias() += B.transpose() * VxxB_;
      Qux_ = l.lux;
      Qux_.noalias() += B.transpose() * VxxA_;
      Quu_reg_ = Quu_;
      Quu_reg_.diagonal().array() += mu;

      // Bounds on the step du around the nominal control.
      if (p.bounded()) {
        lo_ = p.u_min() - nominal.u[k];
        hi_ = p.u_max() - nominal.u[k];
      } else {
        lo_.setConstant(nu, -inf);
        hi_.setConstant(nu, inf);
      }
      solve_box_qp(Quu_reg_, Qu_, lo_, hi_, k_[k], qp_options, qp_);
      if (qp_.status == BoxQpStatus::NotPositiveDefinite) return false;
      k_[k] = qp_.x;
      // Gains only on the free controls: a clamped control cannot respond to x.
      Mat& KK = K_[k];
      if (qp_.free.all()) {
        KK = qp_.free_factor.solve(Qux_);
        KK *= -1.0;
      } else {
        KK.setZero(nu, p.nx());
        if (qp_.free.any()) {
          Mat Qux_free(qp_.free.count(), p.nx());
          for (Eigen::Index i = 0, j = 0; i < nu; ++i)
            if (qp_.free(i)) Qux_free.row(j++) = Qux_.row(i);
          const Mat K_free = -qp_.free_factor.solve(Qux_free);
          for (Eigen::Index i = 0, j = 0; i < nu; ++i)
            if (qp_.free(i)) KK.row(i) = K_free.row(j++);
        }
      }
      const Vec& kk = k_[k];
      tmp_u_.noalias() = Quu_ * kk;
      dv1_ += kk.dot(Qu_);
      dv2_ += 0.5 * kk.dot(tmp_u_);
      // Vx = Qx + K'(Quu k + Qu) + Qux' k;  Vxx = Qxx + K'(Quu K + Qux) + Qux' K.
      tmp_u_ += Qu_;
      Vx_ = Qx_;
      Vx_.noalias() += KK.transpose() * tmp_u_;
      Vx_.noalias() += Qux_.transpose() * kk;
      tmp_ux_ = Qux_;
      tmp_ux_.noalias() += Quu_ * KK;
      Vxx_ = Qxx_;
      Vxx_.noalias() += KK.transpose() * tmp_ux_;
      Vxx_.noalias() += Qux_.transpose() * KK;
      tmp_xx_ = Vxx_.transpose();
      Vxx_ += tmp_xx_;
      Vxx_ *= 0.5;
      if (!Vx_.allFinite() || !Vxx_.allFinite()) return false;
    }
    return true;
  }

  double forward_pass(const ShootingProblem& p, const Vec& x0, double alpha,
                      const Trajectory& nominal, Trajectory& out) override {
    const int N = p.horizon();
    out.x.resize(static_cast<std::size_t>(N) + 1);
    out.u.resize(static_cast<std::size_t>(N));
    out.x[0] = x0;
    double total = 0.0;
    for (int k = 0; k < N; ++k) {
      dx_ = out.x[k] - nominal.x[k];
      Vec& u = out.u[k];
      u = nominal.u[k] + alpha * k_[k];
      u.noalias() += K_[k] * dx_;
      if (p.bounded()) u = u.cwiseMax(p.u_min()).cwiseMin(p.u_max());
      total += p.stage_cost().value(k, out.x[k], u);
      p.dynamics().step_into(out.x[k], u, out.x[k + 1]);
    }
    if (p.terminal_cost()) total += p.terminal_cost()->value(out.x[N]);
    return total;
  }

  double max_step() const override {
    double max_k = 0.0;
    for (const Vec& kk : k_) max_k = std::max(max_k, kk.cwiseAbs().maxCoeff());
    return max_k;
  }

  void feedback(std::vector<Mat>& out) const override { out = K_; }

 private:
  std::vector<Mat> fx_, fu_;
  std::vector<StageDerivatives> ld_;
  TerminalDerivatives lf_;
  std::vector<Vec> k_;
  std::vector<Mat> K_;
  // Backward- and forward-pass scratch, sized on first use so the passes
  // themselves do not allocate.
  Vec Vx_, Qx_, Qu_, lo_, hi_, tmp_u_, dx_;
  Mat Vxx_, Qxx_, Quu_, Quu_reg_, Qux_, VxxA_, VxxB_, tmp_ux_, tmp_xx_;
  BoxQpResult qp_;
};

}  // namespace

namespace detail {
std::unique_ptr<IlqrKernel> make_dynamic_ilqr_kernel() {
  return std::make_unique<DynamicIlqrKernel>();
}
}  // namespace detail

SolveResult BoxIlqr::solve(const ShootingProblem& p, const Vec& x0, const Trajectory* warm_start) {
  SolveResult r;
  solve_into(p, x0, warm_start, r);
  return r;
}

void BoxIlqr::solve_into(const ShootingProblem& p, const Vec& x0, const Trajectory* warm_start,
                         SolveResult& r) {
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const int N = p.horizon();
  // Reads the warm start before anything is written: it may live in r.
  p.start_controls_into(x0, warm_start, "BoxIlqr", u0_);
  detail::IlqrKernel* kernel = nullptr;
  if (uses_fixed_size(p)) {
    if (!fixed_kernel_ || fixed_nx_ != p.nx() || fixed_nu_ != p.nu()) {
      fixed_kernel_ = detail::make_fixed_ilqr_kernel(p.nx(), p.nu());
      fixed_nx_ = p.nx();
      fixed_nu_ = p.nu();
    }
    kernel = fixed_kernel_.get();
  } else {
    if (!dynamic_kernel_) dynamic_kernel_ = detail::make_dynamic_ilqr_kernel();
    kernel = dynamic_kernel_.get();
  }
  kernel->start(p);

  // Every field of r is set below (r may hold an earlier result).
  r.cost = 0.0;
  r.iterations = 0;
  r.message.clear();
  r.log.clear();
  // Room for every message and one log entry per iteration: after the first
  // solve into r, later ones do not grow them.
  r.message.reserve(96);
  r.log.reserve(static_cast<std::size_t>(options_.lqr_iter));
  double cost = 0.0;
  try {
    cost = p.rollout(x0, u0_, nominal_);
  } catch (const Error& e) {
    r.trajectory.x.clear();
    r.trajectory.u.clear();
    r.feedback.clear();
    r.status = SolveStatus::NumericalFailure;
    r.message = std::string("initial rollout failed: ") + e.what();
    return;
  }
  if (!std::isfinite(cost)) {
    r.trajectory = nominal_;
    r.feedback.clear();
    r.cost = cost;
    r.status = SolveStatus::NumericalFailure;
    r.message = "the initial rollout's cost is not finite";
    return;
  }

  double mu = options_.mu_init;
  Trajectory& candidate = candidate_;
  r.status = SolveStatus::MaxIterations;
  bool need_linearize = true;
  int it = 0;
  while (it < options_.lqr_iter) {
    ++it;
    if (need_linearize) {
      try {
        kernel->linearize(p, nominal_);
      } catch (const Error& e) {
        r.status = SolveStatus::NumericalFailure;
        r.message = std::string("linearisation failed: ") + e.what();
        break;
      }
      need_linearize = false;
    }
    // Backward pass, raising mu until Q_uu is positive definite.
    bool backward_ok = kernel->backward_pass(p, nominal_, mu, options_.qp);
    while (!backward_ok) {
      mu = std::max(mu * options_.mu_factor, options_.mu_min);
      if (mu > options_.mu_max) break;
      backward_ok = kernel->backward_pass(p, nominal_, mu, options_.qp);
    }
    if (!backward_ok) {
      r.status = SolveStatus::NumericalFailure;
      r.message = "backward pass failed: Q_uu not positive definite up to mu_max";
      break;
    }
    const double dv1 = kernel->dv1(), dv2 = kernel->dv2();
    // Nothing left to gain: the optimal step is (numerically) zero.
    if (kernel->max_step() < options_.eps && dv1 > -1e-14 * (1.0 + std::abs(cost))) {
      r.status = SolveStatus::Converged;
      r.message = "converged: the optimal step is below eps";
      break;
    }
    double alpha = 1.0;
    bool accepted = false;
    double new_cost = cost, expected = 0.0;
    for (int ls = 0; ls < options_.max_linesearch_iter; ++ls, alpha *= options_.linesearch_decay) {
      expected = -(alpha * dv1 + alpha * alpha * dv2);
      try {
        new_cost = kernel->forward_pass(p, x0, alpha, nominal_, candidate);
      } catch (const Error&) {
        continue;  // e.g. CVODE failed on this step: try a shorter one
      }
      if (!std::isfinite(new_cost)) continue;
      const double decrease = cost - new_cost;
      if (decrease > 0 && decrease >= options_.armijo * expected) {
        accepted = true;
        break;
      }
    }
    IterationLog entry;
    entry.iteration = it;
    entry.regularization = mu;
    if (!accepted) {
      mu = std::max(mu * options_.mu_factor, options_.mu_min);
      entry.cost = cost;
      entry.seconds = seconds();
      r.log.push_back(entry);
      if (mu > options_.mu_max) {
        r.status = SolveStatus::LineSearchFailed;
        r.message = "line search failed at every step length up to mu_max";
        break;
      }
      continue;
    }
    double change = 0.0;
    for (int k = 0; k < N; ++k)
      change = std::max(change, (candidate.u[k] - nominal_.u[k]).cwiseAbs().maxCoeff());
    const double relative_decrease = (cost - new_cost) / std::max(std::abs(cost), 1e-300);
    std::swap(nominal_, candidate);
    cost = new_cost;
    need_linearize = true;
    mu = mu / options_.mu_factor;
    if (mu < options_.mu_min) mu = 0.0;
    entry.cost = cost;
    entry.expected_decrease = expected;
    entry.step = alpha;
    entry.control_change = change;
    entry.seconds = seconds();
    r.log.push_back(entry);
    // Only a full step says the model is right; a short step that moved
    // little says nothing about optimality.
    if (alpha == 1.0 && change < options_.eps) {
      r.status = SolveStatus::Converged;
      r.message = "converged: control change below eps";
      break;
    }
    if (alpha == 1.0 && relative_decrease < options_.cost_tolerance) {
      r.status = SolveStatus::Converged;
      r.message = "converged: relative cost decrease below cost_tolerance";
      break;
    }
  }
  if (r.status == SolveStatus::MaxIterations) {
    // Appended in pieces into r.message's storage: no temporary string.
    r.message = options_.exit_unconverged ? "error: not converged within lqr_iter = "
                                          : "stopped at lqr_iter = ";
    r.message += std::to_string(options_.lqr_iter);  // short: no heap
    r.message += options_.exit_unconverged ? " iterations (exit_unconverged)" : " iterations";
  }
  r.iterations = it;
  r.trajectory = nominal_;
  r.cost = cost;
  kernel->feedback(r.feedback);
}

}  // namespace lookahead
