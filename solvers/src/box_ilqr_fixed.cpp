// The fixed-size BoxIlqr kernel: per-stage derivatives, gains and the
// backward pass's value function in Eigen fixed-size types, for one control
// (nu = 1, where the box QP is its closed form) and a compile-time nx.
//
// Bit-identical to the dynamic kernel (box_ilqr.cpp): every expression below
// is the dynamic kernel's, in its order. With nx = 2 and nu = 1 no inner
// product has more than two terms, so Eigen's choice of summation order
// (fixed-size unrolled vs dynamic-size GEMV / lazy products) cannot change a
// bit; the one-variable box QP is solve_box_qp's closed form, and its gain
// K = -Qux / H is taken as Eigen's LLT solve computes it (two triangular
// solves by the reciprocal of sqrt(H)). A larger nx would sum longer inner
// products in another order: add it with a tolerance test, not as is.
//
// The model's and cost's virtual interfaces are kept (they take Vec): the
// trajectories stay std::vector<Vec>, read through fixed-size maps, and the
// derivatives land in reused dynamic scratch before being copied to the
// stage. Nothing here allocates once the horizon has been seen.

#include <algorithm>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>

#include "box_ilqr_kernel.hpp"

namespace lookahead::detail {

namespace {

template <int NX>
class FixedIlqrKernel final : public IlqrKernel {
  using VecX = Eigen::Matrix<double, NX, 1>;
  using RowX = Eigen::Matrix<double, 1, NX>;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MapX = Eigen::Map<const VecX>;

  struct Stage {
    MatXX A;    // Fx
    VecX B;     // Fu (nx x 1)
    VecX lx;    // l_x
    double lu;  // l_u
    MatXX lxx;
    double luu;
    RowX lux;
    double k;  // feedforward step
    RowX K;    // feedback gain (1 x nx)
  };

 public:
  void start(const ShootingProblem& p) override {
    stages_.resize(static_cast<std::size_t>(p.horizon()));
    for (Stage& s : stages_) {
      s.k = 0.0;
      s.K.setZero();
    }
  }

  void linearize(const ShootingProblem& p, const Trajectory& nominal) override {
    const int N = p.horizon();
    for (int k = 0; k < N; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      Stage& s = stages_[i];
      p.stage_cost().derivatives(k, nominal.x[i], nominal.u[i], d_);
      if (d_.lx.size() != NX || d_.lu.size() != 1 || d_.lxx.rows() != NX || d_.lxx.cols() != NX ||
          d_.luu.size() != 1 || d_.lux.rows() != 1 || d_.lux.cols() != NX)
        throw make_error("BoxIlqr: the stage cost's derivatives at stage ", k,
                         " have the wrong sizes for nx = ", NX, ", nu = 1");
      s.lx = d_.lx;
      s.lu = d_.lu(0);
      s.lxx = d_.lxx;
      s.luu = d_.luu(0, 0);
      s.lux = d_.lux;
      p.dynamics().jacobians(nominal.x[i], nominal.u[i], fx_, fu_);
      if (fx_.rows() != NX || fx_.cols() != NX || fu_.rows() != NX || fu_.cols() != 1)
        throw make_error("BoxIlqr: the dynamics' Jacobians at stage ", k,
                         " have the wrong sizes for nx = ", NX, ", nu = 1");
      s.A = fx_;
      s.B = fu_;
    }
    if (p.terminal_cost()) {
      p.terminal_cost()->derivatives(nominal.x[static_cast<std::size_t>(N)], lf_);
      if (lf_.lx.size() != NX || lf_.lxx.rows() != NX || lf_.lxx.cols() != NX)
        throw make_error("BoxIlqr: the terminal cost's derivatives have the wrong sizes for nx = ",
                         NX);
      Vf_x_ = lf_.lx;
      Vf_xx_ = lf_.lxx;
    } else {
      Vf_x_.setZero();
      Vf_xx_.setZero();
    }
  }

  bool backward_pass(const ShootingProblem& p, const Trajectory& nominal, double mu,
                     const BoxQpOptions& /*qp: the one-variable QP is solved exactly*/) override {
    const int N = p.horizon();
    const double inf = std::numeric_limits<double>::infinity();
    VecX Vx = Vf_x_;
    MatXX Vxx = Vf_xx_;
    dv1_ = dv2_ = 0.0;
    for (int k = N - 1; k >= 0; --k) {
      Stage& s = stages_[static_cast<std::size_t>(k)];
      VecX Qx = s.lx;
      Qx.noalias() += s.A.transpose() * Vx;
      const double Qu = s.lu + s.B.dot(Vx);
      MatXX VxxA;
      VxxA.noalias() = Vxx * s.A;
      VecX VxxB;
      VxxB.noalias() = Vxx * s.B;
      MatXX Qxx = s.lxx;
      Qxx.noalias() += s.A.transpose() * VxxA;
      const double Quu = s.luu + s.B.dot(VxxB);
      RowX Qux = s.lux;
      Qux.noalias() += s.B.transpose() * VxxA;
      const double H = Quu + mu;

      // The box QP in one variable (solve_box_qp's n == 1 branch): the clipped
      // Newton point, free when strictly inside the bounds.
      double lo = -inf, hi = inf;
      if (p.bounded()) {
        const double u = nominal.u[static_cast<std::size_t>(k)](0);
        lo = p.u_min()(0) - u;
        hi = p.u_max()(0) - u;
      }
      if (!(H > 0)) return false;
      const double newton = -Qu / H;
      s.k = std::clamp(newton, lo, hi);
      if (newton > lo && newton < hi) {
        // Eigen's LLT<Mat>::solve for 1 x 1: L = sqrt(H), then two triangular
        // solves that multiply by 1 / L.
        const double inv_l = 1.0 / std::sqrt(H);
        s.K = Qux * inv_l;
        s.K *= inv_l;
        s.K *= -1.0;
      } else {
        s.K.setZero();  // a clamped control cannot respond to x
      }
      const double kk = s.k;
      double tmp_u = Quu * kk;
      dv1_ += kk * Qu;
      dv2_ += 0.5 * (kk * tmp_u);
      // Vx = Qx + K'(Quu k + Qu) + Qux' k;  Vxx = Qxx + K'(Quu K + Qux) + Qux' K.
      tmp_u += Qu;
      Vx = Qx;
      Vx.noalias() += s.K.transpose() * tmp_u;
      Vx.noalias() += Qux.transpose() * kk;
      RowX tmp_ux = Qux;
      tmp_ux.noalias() += Quu * s.K;
      Vxx = Qxx;
      Vxx.noalias() += s.K.transpose() * tmp_ux;
      Vxx.noalias() += Qux.transpose() * s.K;
      const MatXX tmp_xx = Vxx.transpose();
      Vxx += tmp_xx;
      Vxx *= 0.5;
      if (!Vx.allFinite() || !Vxx.allFinite()) return false;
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
      const std::size_t i = static_cast<std::size_t>(k);
      const Stage& s = stages_[i];
      const VecX dx = MapX(out.x[i].data()) - MapX(nominal.x[i].data());
      double u = nominal.u[i](0) + alpha * s.k;
      u += s.K.dot(dx);
      if (p.bounded()) u = std::min(std::max(u, p.u_min()(0)), p.u_max()(0));
      Vec& uk = out.u[i];
      uk.resize(1);
      uk(0) = u;
      total += p.stage_cost().value(k, out.x[i], uk);
      p.dynamics().step_into(out.x[i], uk, out.x[i + 1]);
    }
    if (p.terminal_cost()) total += p.terminal_cost()->value(out.x[static_cast<std::size_t>(N)]);
    return total;
  }

  double max_step() const override {
    double max_k = 0.0;
    for (const Stage& s : stages_) max_k = std::max(max_k, std::abs(s.k));
    return max_k;
  }

  void feedback(std::vector<Mat>& out) const override {
    out.resize(stages_.size());
    for (std::size_t i = 0; i < stages_.size(); ++i) out[i] = stages_[i].K;
  }

 private:
  std::vector<Stage> stages_;
  VecX Vf_x_ = VecX::Zero();
  MatXX Vf_xx_ = MatXX::Zero();
  // Reused scratch for the virtual interfaces' outputs.
  StageDerivatives d_;
  TerminalDerivatives lf_;
  Mat fx_, fu_;
};

}  // namespace

bool has_fixed_ilqr_kernel(int nx, int nu) {
  return nu == 1 && nx == 2;
}

std::unique_ptr<IlqrKernel> make_fixed_ilqr_kernel(int nx, int nu) {
  if (nu == 1 && nx == 2) return std::make_unique<FixedIlqrKernel<2>>();
  return nullptr;
}

}  // namespace lookahead::detail
