#include <lookahead/solvers/box_qp.hpp>

#include <algorithm>
#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

void BoxQpOptions::validate() const {
  if (max_iterations < 1)
    throw make_error("BoxQpOptions: max_iterations = ", max_iterations, " must be >= 1");
  if (!(step_decrease > 0 && step_decrease < 1))
    throw make_error("BoxQpOptions: step_decrease = ", step_decrease, " must be in (0, 1)");
  if (!(armijo > 0 && armijo < 1))
    throw make_error("BoxQpOptions: armijo = ", armijo, " must be in (0, 1)");
  if (!(min_gradient >= 0))
    throw make_error("BoxQpOptions: min_gradient = ", min_gradient, " must be >= 0");
}

namespace {

double qp_value(const Mat& H, const Vec& g, const Vec& x) {
  return x.dot(g) + 0.5 * x.dot(H * x);
}

// Gathers the entries of v where mask is true.
Vec gather(const Vec& v, const Eigen::Array<bool, Eigen::Dynamic, 1>& mask) {
  Vec out(mask.count());
  for (Eigen::Index i = 0, j = 0; i < v.size(); ++i)
    if (mask(i)) out(j++) = v(i);
  return out;
}

Mat gather(const Mat& M, const Eigen::Array<bool, Eigen::Dynamic, 1>& mask) {
  const Eigen::Index n = mask.count();
  Mat out(n, n);
  for (Eigen::Index i = 0, a = 0; i < M.rows(); ++i) {
    if (!mask(i)) continue;
    for (Eigen::Index j = 0, b = 0; j < M.cols(); ++j)
      if (mask(j)) out(a, b++) = M(i, j);
    ++a;
  }
  return out;
}

}  // namespace

BoxQpResult solve_box_qp(const Mat& H, const Vec& g, const Vec& lo, const Vec& hi, const Vec& x0,
                         const BoxQpOptions& options) {
  BoxQpResult r;
  solve_box_qp(H, g, lo, hi, x0, options, r);
  return r;
}

void solve_box_qp(const Mat& H, const Vec& g, const Vec& lo, const Vec& hi, const Vec& x0,
                  const BoxQpOptions& options, BoxQpResult& r) {
  const Eigen::Index n = g.size();
  if (H.rows() != n || H.cols() != n || lo.size() != n || hi.size() != n || x0.size() != n)
    throw make_error("solve_box_qp: sizes H ", H.rows(), "x", H.cols(), ", g ", n, ", lo ",
                     lo.size(), ", hi ", hi.size(), ", x0 ", x0.size(), " do not agree");
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(lo(i) <= hi(i)))
      throw make_error("solve_box_qp: lo[", i, "] = ", lo(i), " > hi[", i, "] = ", hi(i));

  if (n == 1) {
    // One variable: the minimiser is the clipped Newton point, exactly.
    r.iterations = 1;
    r.free.resize(1);
    r.x.resize(1);
    if (!(H(0, 0) > 0)) {
      r.x(0) = std::clamp(x0(0), lo(0), hi(0));
      r.free(0) = true;
      r.status = BoxQpStatus::NotPositiveDefinite;
      return;
    }
    const double newton = -g(0) / H(0, 0);
    r.x(0) = std::clamp(newton, lo(0), hi(0));
    r.free(0) = newton > lo(0) && newton < hi(0);
    r.status = r.free(0) ? BoxQpStatus::Converged : BoxQpStatus::AllClamped;
    if (r.free(0)) r.free_factor.compute(H);
    r.value = g(0) * r.x(0) + 0.5 * H(0, 0) * r.x(0) * r.x(0);
    return;
  }
  r.iterations = 0;
  r.status = BoxQpStatus::MaxIterations;
  r.x = x0.cwiseMax(lo).cwiseMin(hi);
  r.free = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(n, true);
  double value = qp_value(H, g, r.x);
  Eigen::Array<bool, Eigen::Dynamic, 1> old_free = r.free;
  bool factored = false;

  for (int it = 1; it <= options.max_iterations; ++it) {
    r.iterations = it;
    const Vec grad = g + H * r.x;
    // Clamped: at a bound with the gradient pushing outward.
    Eigen::Array<bool, Eigen::Dynamic, 1> clamped(n);
    for (Eigen::Index i = 0; i < n; ++i)
      clamped(i) = (r.x(i) <= lo(i) && grad(i) > 0) || (r.x(i) >= hi(i) && grad(i) < 0);
    r.free = !clamped;
    if (clamped.all()) {
      r.status = BoxQpStatus::AllClamped;
      factored = false;
      break;
    }
    // Refactor only when the free set changed.
    if (!factored || (r.free != old_free).any()) {
      r.free_factor.compute(gather(H, r.free));
      if (r.free_factor.info() != Eigen::Success) {
        r.status = BoxQpStatus::NotPositiveDefinite;
        r.value = value;
        return;
      }
      factored = true;
      old_free = r.free;
    }
    const Vec grad_free = gather(grad, r.free);
    if (grad_free.norm() < options.min_gradient) {
      r.status = BoxQpStatus::Converged;
      break;
    }
    // Newton step on the free set with the clamped entries held.
    const Vec step_free = -r.free_factor.solve(grad_free);
    Vec search = Vec::Zero(n);
    for (Eigen::Index i = 0, j = 0; i < n; ++i)
      if (r.free(i)) search(i) = step_free(j++);
    const double expected_slope = search.dot(grad);
    if (expected_slope >= 0) {  // cannot happen with H_ff positive definite, but guard
      r.status = BoxQpStatus::Converged;
      break;
    }
    double step = 1.0;
    Vec candidate;
    double candidate_value = 0.0;
    bool accepted = false;
    while (step >= options.min_step) {
      candidate = (r.x + step * search).cwiseMax(lo).cwiseMin(hi);
      candidate_value = qp_value(H, g, candidate);
      if ((candidate_value - value) / (step * expected_slope) > options.armijo) {
        accepted = true;
        break;
      }
      step *= options.step_decrease;
    }
    if (!accepted) {
      r.status = BoxQpStatus::LineSearchFailed;
      break;
    }
    const double improvement = value - candidate_value;
    r.x = candidate;
    value = candidate_value;
    if (improvement < options.min_relative_improvement * std::abs(value)) {
      r.status = BoxQpStatus::Converged;
      break;
    }
    if (it == options.max_iterations) r.status = BoxQpStatus::MaxIterations;
  }
  // The factor must describe the final free set (the gains use it).
  const Vec grad = g + H * r.x;
  for (Eigen::Index i = 0; i < n; ++i)
    r.free(i) = !((r.x(i) <= lo(i) && grad(i) > 0) || (r.x(i) >= hi(i) && grad(i) < 0));
  if (r.free.any()) {
    r.free_factor.compute(gather(H, r.free));
    if (r.free_factor.info() != Eigen::Success) r.status = BoxQpStatus::NotPositiveDefinite;
  }
  r.value = value;
}

}  // namespace lookahead
