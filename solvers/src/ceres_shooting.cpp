#include <lookahead/solvers/ceres_shooting.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Eigenvalues>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

using RowMajorMap =
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

// S with S' S = M for a symmetric positive semidefinite M, from the
// eigen-decomposition M = V D V': S = D^{1/2} V'. Unlike Cholesky (LL') this
// does not need M to be definite, and zero eigenvalues give zero rows.
// Returns also V and D so the caller can solve S' c = b on range(M).
struct PsdRoot {
  Mat S;
  Mat V;
  Vec d;  // eigenvalues, clipped to >= 0
};

PsdRoot psd_root(const Mat& M, const char* who, const char* what) {
  const Eigen::SelfAdjointEigenSolver<Mat> eig(M);
  if (eig.info() != Eigen::Success)
    throw make_error(who, ": eigen-decomposition of ", what, " failed");
  const Vec& lambda = eig.eigenvalues();
  const double scale = std::max(1.0, lambda.cwiseAbs().maxCoeff());
  // Round-off makes exact zeros slightly negative; anything clearly negative
  // cannot be written as a sum of squares.
  if (lambda.minCoeff() < -1e-10 * scale)
    throw make_error(who, ": ", what, " has eigenvalue ", lambda.minCoeff(),
                     " < 0; a least-squares residual needs it positive semidefinite");
  PsdRoot r;
  r.V = eig.eigenvectors();
  r.d = lambda.unaryExpr([&](double l) { return l > 1e-14 * scale ? l : 0.0; });
  r.S = r.d.cwiseSqrt().asDiagonal() * r.V.transpose();
  return r;
}

// The problem's QuadraticCost(s) as residuals:
//   stage    [Sx r(x); Su u - cu],  |.|^2 = r' Q r + (u - u_ref)' R (u - u_ref)
//   terminal Sf r(x),               |.|^2 = r' Qf r
// with r(x) = QuadraticCost::residual (angle-wrapped, derivative 1).
class LeastSquaresCost {
 public:
  LeastSquaresCost(const ShootingProblem& p, const char* who) {
    stage_ = dynamic_cast<const QuadraticCost*>(&p.stage_cost());
    if (!stage_)
      throw make_error(who,
                       " needs a QuadraticCost as stage cost (a sum of squares); the problem's "
                       "stage cost is another StageCost");
    if (p.terminal_cost()) {
      terminal_ = dynamic_cast<const QuadraticCost*>(p.terminal_cost());
      if (!terminal_)
        throw make_error(who,
                         " needs a QuadraticCost as terminal cost (a sum of squares); the "
                         "problem's terminal cost is another TerminalCost");
    }
    nx_ = p.nx();
    nu_ = p.nu();
    if (stage_->goal().size() != nx_ || stage_->R().rows() != nu_)
      throw make_error(who, ": stage QuadraticCost is for nx = ", stage_->goal().size(),
                       ", nu = ", stage_->R().rows(), ", the dynamics have nx = ", nx_,
                       ", nu = ", nu_);
    if (terminal_ && terminal_->goal().size() != nx_)
      throw make_error(who, ": terminal QuadraticCost is for nx = ", terminal_->goal().size(),
                       ", the dynamics have nx = ", nx_);
    Sx_ = psd_root(stage_->Q(), who, "the stage cost's Q").S;
    const PsdRoot ru = psd_root(stage_->R(), who, "the stage cost's R");
    Su_ = ru.S;
    // u_ref is not exposed, but the gradient at u = 0 is -2 R u_ref. Then
    // cu = Su u_ref = D^{1/2} V' u_ref = D^{-1/2} V' (R u_ref) on D > 0.
    StageDerivatives d;
    stage_->derivatives(0, stage_->goal(), Vec::Zero(nu_), d);
    const Vec vr = ru.V.transpose() * (-0.5 * d.lu);
    cu_ = Vec::Zero(nu_);
    for (int i = 0; i < nu_; ++i)
      if (ru.d(i) > 0.0) cu_(i) = vr(i) / std::sqrt(ru.d(i));
    // The reconstruction must reproduce the cost: check at two controls.
    for (const Vec& u : {Vec(Vec::Zero(nu_)), Vec(Vec::Ones(nu_))}) {
      const double want = stage_->value(0, stage_->goal(), u);
      const double got = (Su_ * u - cu_).squaredNorm();
      if (std::abs(want - got) > 1e-8 * (1.0 + std::abs(want)))
        throw make_error(who, ": could not write the stage cost's control term as squares (", got,
                         " vs ", want, ")");
    }
    if (terminal_) Sf_ = psd_root(terminal_->Q(), who, "the terminal cost's Q").S;
  }

  int nx() const { return nx_; }
  int nu() const { return nu_; }
  bool has_terminal() const { return terminal_ != nullptr; }
  int stage_residuals() const { return nx_ + nu_; }

  void stage(const Vec& x, const Vec& u, double* out) const {
    Eigen::Map<Vec> r(out, nx_ + nu_);
    r.head(nx_) = Sx_ * stage_->residual(x);
    r.tail(nu_) = Su_ * u - cu_;
  }
  void terminal(const Vec& x, double* out) const {
    Eigen::Map<Vec>(out, nx_) = Sf_ * terminal_->residual(x);
  }
  const Mat& Sx() const { return Sx_; }
  const Mat& Su() const { return Su_; }
  const Mat& Sf() const { return Sf_; }

 private:
  const QuadraticCost* stage_ = nullptr;
  const QuadraticCost* terminal_ = nullptr;
  int nx_ = 0, nu_ = 0;
  Mat Sx_, Su_, Sf_;
  Vec cu_;
};

// Exceptions must not cross Ceres; a failed evaluation is reported as
// `false`, which Ceres treats as an invalid step (or a failure at the start).
template <typename F>
bool guarded(F&& f) {
  try {
    return f();
  } catch (const std::exception&) {
    return false;
  }
}

// Single shooting: all residuals of one rollout as a function of all controls.
// d x_k / d u_j (j < k) is carried forward as G_k = dx_k/du (nx x N nu):
// G_{k+1} = Fx_k G_k + [0 .. Fu_k .. 0].
class RolloutResidual final : public ceres::CostFunction {
 public:
  RolloutResidual(const ShootingProblem& p, const LeastSquaresCost& c, const Vec& x0)
      : p_(p), c_(c), x0_(x0) {
    for (int k = 0; k < p.horizon(); ++k) mutable_parameter_block_sizes()->push_back(p.nu());
    set_num_residuals(p.horizon() * c.stage_residuals() + (c.has_terminal() ? c.nx() : 0));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return guarded([&] { return evaluate(parameters, residuals, jacobians); });
  }

 private:
  bool evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
    const int N = p_.horizon(), nx = c_.nx(), nu = c_.nu(), ns = c_.stage_residuals();
    const int m = num_residuals();
    const bool want_jacobian = jacobians != nullptr;
    Mat J, G, Fx, Fu;
    if (want_jacobian) {
      J = Mat::Zero(m, N * nu);
      G = Mat::Zero(nx, N * nu);
    }
    Vec x = x0_;
    for (int k = 0; k < N; ++k) {
      const Vec u = Eigen::Map<const Vec>(parameters[k], nu);
      c_.stage(x, u, residuals + k * ns);
      if (!want_jacobian) {
        x = p_.dynamics().step(x, u);
        continue;
      }
      // Only controls before k influence x_k.
      J.block(k * ns, 0, nx, k * nu) = c_.Sx() * G.leftCols(k * nu);
      J.block(k * ns + nx, k * nu, nu, nu) = c_.Su();
      x = p_.dynamics().step_with_jacobians(x, u, Fx, Fu);
      G.leftCols(k * nu) = (Fx * G.leftCols(k * nu)).eval();
      G.middleCols(k * nu, nu) = Fu;
    }
    if (c_.has_terminal()) {
      c_.terminal(x, residuals + N * ns);
      if (want_jacobian) J.bottomRows(nx) = c_.Sf() * G;
    }
    if (!Eigen::Map<const Vec>(residuals, m).allFinite()) return false;
    if (want_jacobian) {
      if (!J.allFinite()) return false;
      for (int j = 0; j < N; ++j)
        if (jacobians[j]) RowMajorMap(jacobians[j], m, nu) = J.middleCols(j * nu, nu);
    }
    return true;
  }

  const ShootingProblem& p_;
  const LeastSquaresCost& c_;
  Vec x0_;
};

// Multiple shooting, stage k: [Sx r(x_k); Su u_k - cu] on blocks (x_k, u_k).
class StageResidual final : public ceres::CostFunction {
 public:
  explicit StageResidual(const LeastSquaresCost& c) : c_(c) {
    mutable_parameter_block_sizes()->push_back(c.nx());
    mutable_parameter_block_sizes()->push_back(c.nu());
    set_num_residuals(c.stage_residuals());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return guarded([&] {
      const int nx = c_.nx(), nu = c_.nu(), ns = c_.stage_residuals();
      c_.stage(Eigen::Map<const Vec>(parameters[0], nx), Eigen::Map<const Vec>(parameters[1], nu),
               residuals);
      if (jacobians && jacobians[0]) {
        RowMajorMap Jx(jacobians[0], ns, nx);
        Jx.setZero();
        Jx.topRows(nx) = c_.Sx();
      }
      if (jacobians && jacobians[1]) {
        RowMajorMap Ju(jacobians[1], ns, nu);
        Ju.setZero();
        Ju.bottomRows(nu) = c_.Su();
      }
      return Eigen::Map<const Vec>(residuals, ns).allFinite();
    });
  }

 private:
  const LeastSquaresCost& c_;
};

// Multiple shooting, terminal: Sf r(x_N) on block x_N.
class TerminalResidual final : public ceres::CostFunction {
 public:
  explicit TerminalResidual(const LeastSquaresCost& c) : c_(c) {
    mutable_parameter_block_sizes()->push_back(c.nx());
    set_num_residuals(c.nx());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return guarded([&] {
      const int nx = c_.nx();
      c_.terminal(Eigen::Map<const Vec>(parameters[0], nx), residuals);
      if (jacobians && jacobians[0]) RowMajorMap(jacobians[0], nx, nx) = c_.Sf();
      return Eigen::Map<const Vec>(residuals, nx).allFinite();
    });
  }

 private:
  const LeastSquaresCost& c_;
};

// Multiple shooting, defect k: sqrt(w) (x_{k+1} - F(x_k, u_k)) on (x_k, u_k, x_{k+1}).
class DefectResidual final : public ceres::CostFunction {
 public:
  DefectResidual(const DiscreteDynamics& f, double sqrt_weight) : f_(f), sqrt_w_(sqrt_weight) {
    mutable_parameter_block_sizes()->push_back(f.nx());
    mutable_parameter_block_sizes()->push_back(f.nu());
    mutable_parameter_block_sizes()->push_back(f.nx());
    set_num_residuals(f.nx());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return guarded([&] {
      const int nx = f_.nx(), nu = f_.nu();
      const Vec x = Eigen::Map<const Vec>(parameters[0], nx);
      const Vec u = Eigen::Map<const Vec>(parameters[1], nu);
      const Eigen::Map<const Vec> next(parameters[2], nx);
      Eigen::Map<Vec> r(residuals, nx);
      if (!jacobians) {
        r = sqrt_w_ * (next - f_.step(x, u));
        return r.allFinite();
      }
      Mat Fx, Fu;
      r = sqrt_w_ * (next - f_.step_with_jacobians(x, u, Fx, Fu));
      if (jacobians[0]) RowMajorMap(jacobians[0], nx, nx) = -sqrt_w_ * Fx;
      if (jacobians[1]) RowMajorMap(jacobians[1], nx, nu) = -sqrt_w_ * Fu;
      if (jacobians[2]) RowMajorMap(jacobians[2], nx, nx) = sqrt_w_ * Mat::Identity(nx, nx);
      return r.allFinite() && Fx.allFinite() && Fu.allFinite();
    });
  }

 private:
  const DiscreteDynamics& f_;
  double sqrt_w_;
};

ceres::Solver::Options solver_options(const CeresShootingOptions& o,
                                      ceres::LinearSolverType linear_solver) {
  ceres::Solver::Options s;
  s.minimizer_type = ceres::TRUST_REGION;
  s.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  s.linear_solver_type = linear_solver;
  s.max_num_iterations = o.max_iterations;
  s.function_tolerance = o.function_tolerance;
  s.gradient_tolerance = o.gradient_tolerance;
  s.parameter_tolerance = o.parameter_tolerance;
  s.minimizer_progress_to_stdout = false;
  s.logging_type = ceres::SILENT;
  s.num_threads = 1;
  s.check_gradients = o.check_gradients;
  s.gradient_check_relative_precision = o.gradient_check_relative_precision;
  return s;
}

SolveStatus status_of(ceres::TerminationType t) {
  switch (t) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS:
      return SolveStatus::Converged;
    case ceres::NO_CONVERGENCE:
      return SolveStatus::MaxIterations;
    case ceres::FAILURE:
    case ceres::USER_FAILURE:
      break;
  }
  return SolveStatus::NumericalFailure;
}

// What the bounded least-squares loop did.
struct BoxedRun {
  SolveStatus status = SolveStatus::MaxIterations;
  int iterations = 0;
  int rounds = 0;
  int held = 0;  // control entries held at a bound in the last round
  std::vector<IterationLog> log;
  std::string report;  // the last Ceres BriefReport, and why it failed
};

// Builds the residual blocks of one Ceres problem (the same cost-function
// objects every time; the Problem does not own them).
using AddResiduals = std::function<void(ceres::Problem&)>;

ceres::Problem::Options borrowing_problem() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

// d(1/2 |r|^2) / du at the current parameter values, or false if an
// evaluation failed.
bool control_gradient(const std::vector<double*>& u, const AddResiduals& add,
                      std::vector<double>& g) {
  ceres::Problem problem(borrowing_problem());
  add(problem);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = u;  // the others (states, x0) are held where they are
  return problem.Evaluate(eo, nullptr, nullptr, &g, nullptr);
}

// The control entries that first-order optimality keeps on their bound: on
// the bound with the gradient pointing out of the box.
std::vector<char> held_at_bounds(const ShootingProblem& p, const std::vector<double*>& u,
                                 const std::vector<double>& g) {
  const int nu = p.nu();
  std::vector<char> held(g.size(), 0);
  for (std::size_t k = 0; k < u.size(); ++k)
    for (int i = 0; i < nu; ++i) {
      const double v = u[k][i], lo = p.u_min()(i), hi = p.u_max()(i);
      const double gi = g[k * nu + i];
      const bool at_lo = v <= lo + 1e-12 * (1.0 + std::abs(lo));
      const bool at_hi = v >= hi - 1e-12 * (1.0 + std::abs(hi));
      held[k * nu + i] = (at_lo && at_hi) || (at_lo && gi > 0) || (at_hi && gi < 0) ? 1 : 0;
    }
  return held;
}

// Ends a Ceres round as soon as a free control entry lands on a bound it was
// not on when the round began: from there on Ceres' projected steps stall,
// and the outer loop should decide whether to hold the entry.
class StopOnNewContact final : public ceres::IterationCallback {
 public:
  StopOnNewContact(const ShootingProblem& p, const std::vector<double*>& u,
                   const std::vector<char>& held)
      : p_(p), u_(u), held_(held), start_(on_bounds()) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    const std::vector<char> now = on_bounds();
    for (std::size_t j = 0; j < now.size(); ++j)
      if (now[j] && !start_[j] && !held_[j]) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    return ceres::SOLVER_CONTINUE;
  }

 private:
  std::vector<char> on_bounds() const {
    const int nu = p_.nu();
    std::vector<char> on(held_.size(), 0);
    for (std::size_t k = 0; k < u_.size(); ++k)
      for (int i = 0; i < nu; ++i) {
        const double v = u_[k][i];
        on[k * nu + i] = v <= p_.u_min()(i) || v >= p_.u_max()(i) ? 1 : 0;
      }
    return on;
  }
  const ShootingProblem& p_;
  const std::vector<double*>& u_;
  const std::vector<char>& held_;
  std::vector<char> start_;
};

// Ceres' own bounds (a projected line search along the unconstrained
// trust-region step, ceres-solver issue #187) stall once controls sit on the
// box: measured here, 66 iterations ending 2% above the bounded LQ optimum.
// So the box is handled by an active set around Ceres: entries that
// first-order optimality keeps on a bound are held there (constant block or
// SubsetManifold), Ceres solves for the rest with its bounds still on, and
// the set is updated from the gradient until it no longer changes. Unbounded
// problems take one round.
BoxedRun solve_boxed(const ShootingProblem& p, const CeresShootingOptions& o,
                     ceres::LinearSolverType linear_solver, const std::vector<double*>& u,
                     const AddResiduals& add) {
  constexpr int kMaxRounds = 20;
  const int nu = p.nu();
  BoxedRun run;
  std::vector<double> g;
  std::vector<char> held(u.size() * static_cast<std::size_t>(nu), 0);
  if (p.bounded()) {
    if (!control_gradient(u, add, g)) {
      run.status = SolveStatus::NumericalFailure;
      run.report = "the residuals could not be evaluated at the initial point";
      return run;
    }
    held = held_at_bounds(p, u, g);
  }
  double seconds = 0.0;
  for (int round = 0;; ++round) {
    std::vector<std::unique_ptr<ceres::Manifold>> manifolds;  // outlive the Problem
    ceres::Problem problem(borrowing_problem());
    add(problem);
    for (std::size_t k = 0; k < u.size(); ++k) {
      if (!p.bounded()) break;
      for (int i = 0; i < nu; ++i) {
        // Ceres' default bounds are +-max double; infinite box sides stay unset.
        if (std::isfinite(p.u_min()(i))) problem.SetParameterLowerBound(u[k], i, p.u_min()(i));
        if (std::isfinite(p.u_max()(i))) problem.SetParameterUpperBound(u[k], i, p.u_max()(i));
      }
      std::vector<int> fixed;
      for (int i = 0; i < nu; ++i)
        if (held[k * nu + i]) fixed.push_back(i);
      if (static_cast<int>(fixed.size()) == nu) {
        problem.SetParameterBlockConstant(u[k]);
      } else if (!fixed.empty()) {
        manifolds.push_back(std::make_unique<ceres::SubsetManifold>(nu, fixed));
        problem.SetManifold(u[k], manifolds.back().get());
      }
    }
    ceres::Solver::Options so = solver_options(o, linear_solver);
    so.max_num_iterations = o.max_iterations - run.iterations;
    std::optional<StopOnNewContact> stop;
    if (p.bounded()) {
      stop.emplace(p, u, held);
      so.update_state_every_iteration = true;  // the callback reads the controls
      so.callbacks.push_back(&*stop);
    }
    ceres::Solver::Summary s;
    ceres::Solve(so, &problem, &s);

    for (const ceres::IterationSummary& it : s.iterations) {
      // Iteration 0 of a later round repeats the previous round's end; a
      // rejected step's summary carries the rejected candidate's cost.
      if (it.iteration == 0 ? round > 0 : !it.step_is_successful) continue;
      IterationLog l;
      l.iteration = static_cast<int>(run.log.size());
      l.cost = 2.0 * it.cost;  // Ceres minimises 1/2 |r|^2
      l.step = it.step_norm;
      l.regularization = it.trust_region_radius > 0 ? 1.0 / it.trust_region_radius : 0.0;
      l.seconds = seconds + it.cumulative_time_in_seconds;
      run.log.push_back(l);
    }
    seconds += s.total_time_in_seconds;
    run.iterations += std::max(0, static_cast<int>(s.iterations.size()) - 1);
    run.rounds = round + 1;
    run.status = status_of(s.termination_type);
    run.report = s.BriefReport();
    if (run.status == SolveStatus::NumericalFailure) {
      // Ceres' reason, first line only (a failed gradient check appends a table).
      const std::size_t from = std::min(s.message.find_first_not_of(" \n"), s.message.size());
      run.report += " (" + s.message.substr(from, s.message.find('\n', from) - from) + ")";
      return run;
    }
    if (!p.bounded()) return run;
    if (!control_gradient(u, add, g)) {
      run.status = SolveStatus::NumericalFailure;
      run.report += " (the residuals could not be evaluated at the solution)";
      return run;
    }
    std::vector<char> next = held_at_bounds(p, u, g);
    run.held = static_cast<int>(std::count(next.begin(), next.end(), 1));
    // A round the callback cut short is never the last: its stop is no optimum.
    const bool cut_short = s.termination_type == ceres::USER_SUCCESS;
    if (next == held && run.status == SolveStatus::Converged && !cut_short) return run;
    if (run.iterations >= o.max_iterations) {
      run.status = SolveStatus::MaxIterations;
      return run;
    }
    if (round + 1 == kMaxRounds) {
      run.status = SolveStatus::MaxIterations;
      run.report += " (the set of controls on the bounds did not settle)";
      return run;
    }
    held = std::move(next);
  }
}

// The reported trajectory: `u` simulated from x0 and the problem's cost. A
// failed or non-finite rollout falls back to `fallback` with NumericalFailure.
void finish(const ShootingProblem& p, const Vec& x0, const std::vector<Vec>& u,
            const std::vector<Vec>& fallback, SolveResult& r) {
  bool ok = true;
  try {
    r.cost = p.rollout(x0, u, r.trajectory);
  } catch (const Error&) {
    ok = false;
  }
  if (ok && std::isfinite(r.cost)) return;
  r.cost = p.rollout(x0, fallback, r.trajectory);
  r.status = SolveStatus::NumericalFailure;
  r.message =
      "the optimised controls give a non-finite rollout; returning the initial ones. " + r.message;
}

void fill(const BoxedRun& run, SolveResult& r) {
  r.status = run.status;
  r.iterations = run.iterations;
  r.log = run.log;
  r.message = run.report;
  if (run.rounds > 1) {
    std::ostringstream os;
    os << "; " << run.rounds << " active-set rounds, " << run.held
       << " control entries held on a bound";
    r.message += os.str();
  }
}

}  // namespace

void CeresShootingOptions::validate() const {
  const auto nonneg = [](double v, const char* field) {
    if (!(v >= 0) || !std::isfinite(v))
      throw make_error("CeresShootingOptions: ", field, " = ", v, " must be finite and >= 0");
  };
  if (max_iterations < 1)
    throw make_error("CeresShootingOptions: max_iterations = ", max_iterations, " must be >= 1");
  nonneg(function_tolerance, "function_tolerance");
  nonneg(gradient_tolerance, "gradient_tolerance");
  nonneg(parameter_tolerance, "parameter_tolerance");
  if (!(defect_weight > 0) || !std::isfinite(defect_weight))
    throw make_error("CeresShootingOptions: defect_weight = ", defect_weight,
                     " must be finite and > 0");
  if (!(gradient_check_relative_precision > 0) || !std::isfinite(gradient_check_relative_precision))
    throw make_error("CeresShootingOptions: gradient_check_relative_precision = ",
                     gradient_check_relative_precision, " must be finite and > 0");
}

// ---- single shooting ---------------------------------------------------------

CeresSingleShooting::CeresSingleShooting(CeresShootingOptions options) : options_(options) {
  options_.validate();
}

void CeresSingleShooting::set_max_iterations(int max_iterations) {
  if (max_iterations < 1)
    throw make_error("CeresSingleShooting: max_iterations = ", max_iterations, " must be >= 1");
  options_.max_iterations = max_iterations;
}

SolveResult CeresSingleShooting::solve(const ShootingProblem& p, const Vec& x0,
                                       const Trajectory* warm_start) {
  const char* who = "CeresSingleShooting";
  const LeastSquaresCost cost(p, who);
  const std::vector<Vec> u0 = p.start_controls(x0, warm_start, who);
  const int N = p.horizon(), nu = p.nu();

  // Ceres optimises these doubles in place: one block of nu per control.
  std::vector<double> params(static_cast<std::size_t>(N * nu));
  std::vector<double*> blocks(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) {
    blocks[k] = params.data() + k * nu;
    Eigen::Map<Vec>(blocks[k], nu) = u0[k];
  }
  RolloutResidual residual(p, cost, x0);
  const BoxedRun run = solve_boxed(
      p, options_, ceres::DENSE_QR, blocks,
      [&](ceres::Problem& problem) { problem.AddResidualBlock(&residual, nullptr, blocks); });

  SolveResult r;
  fill(run, r);
  std::vector<Vec> u(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) u[k] = Eigen::Map<const Vec>(blocks[k], nu);
  finish(p, x0, u, u0, r);
  return r;
}

// ---- multiple shooting -------------------------------------------------------

CeresMultipleShooting::CeresMultipleShooting(CeresShootingOptions options) : options_(options) {
  options_.validate();
}

void CeresMultipleShooting::set_max_iterations(int max_iterations) {
  if (max_iterations < 1)
    throw make_error("CeresMultipleShooting: max_iterations = ", max_iterations, " must be >= 1");
  options_.max_iterations = max_iterations;
}

SolveResult CeresMultipleShooting::solve(const ShootingProblem& p, const Vec& x0,
                                         const Trajectory* warm_start) {
  const char* who = "CeresMultipleShooting";
  const LeastSquaresCost cost(p, who);
  const std::vector<Vec> u0 = p.start_controls(x0, warm_start, who);
  const int N = p.horizon(), nx = p.nx(), nu = p.nu();

  // Initial states: the warm start's when it has all N+1, else simulated.
  Trajectory init;
  p.rollout(x0, u0, init);
  if (warm_start && warm_start->x.size() == static_cast<std::size_t>(N + 1)) {
    for (int k = 1; k <= N; ++k) {
      const Vec& x = warm_start->x[k];
      if (x.size() != nx)
        throw make_error(who, ": a warm-start state has ", x.size(), " entries, nx = ", nx);
      if (!x.allFinite()) throw make_error(who, ": a warm-start state is not finite");
      init.x[k] = x;
    }
  }

  // Layout: x_0..x_N (x_0 held constant at x0), then u_0..u_{N-1}.
  std::vector<double> params(static_cast<std::size_t>((N + 1) * nx + N * nu));
  std::vector<double*> xs(static_cast<std::size_t>(N + 1)), us(static_cast<std::size_t>(N));
  for (int k = 0; k <= N; ++k) {
    xs[k] = params.data() + k * nx;
    Eigen::Map<Vec>(xs[k], nx) = k == 0 ? x0 : init.x[k];
  }
  for (int k = 0; k < N; ++k) {
    us[k] = params.data() + (N + 1) * nx + k * nu;
    Eigen::Map<Vec>(us[k], nu) = u0[k];
  }

  // One object per residual kind serves all stages: the residuals do not depend on k.
  StageResidual stage(cost);
  DefectResidual defect(p.dynamics(), std::sqrt(options_.defect_weight));
  std::unique_ptr<TerminalResidual> terminal;
  if (cost.has_terminal()) terminal = std::make_unique<TerminalResidual>(cost);
  const AddResiduals add = [&](ceres::Problem& problem) {
    for (int k = 0; k < N; ++k) {
      problem.AddResidualBlock(&stage, nullptr, xs[k], us[k]);
      problem.AddResidualBlock(&defect, nullptr, xs[k], us[k], xs[k + 1]);
    }
    if (terminal) problem.AddResidualBlock(terminal.get(), nullptr, xs[N]);
    problem.SetParameterBlockConstant(xs[0]);
  };
  // Each residual touches at most two consecutive stages: a banded normal matrix.
  const ceres::LinearSolverType linear_solver =
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(
          ceres::Solver::Options().sparse_linear_algebra_library_type)
          ? ceres::SPARSE_NORMAL_CHOLESKY
          : ceres::DENSE_QR;
  const BoxedRun run = solve_boxed(p, options_, linear_solver, us, add);

  SolveResult r;
  fill(run, r);
  double max_defect = 0.0;
  bool defect_ok = true;
  try {
    for (int k = 0; k < N; ++k) {
      const Vec next =
          p.dynamics().step(Eigen::Map<const Vec>(xs[k], nx), Eigen::Map<const Vec>(us[k], nu));
      max_defect =
          std::max(max_defect, (Eigen::Map<const Vec>(xs[k + 1], nx) - next).cwiseAbs().maxCoeff());
    }
  } catch (const Error&) {
    defect_ok = false;
  }
  std::ostringstream msg;
  msg.precision(3);
  if (defect_ok)
    msg << "max defect " << max_defect << "; ";
  else
    msg << "max defect unknown (the dynamics failed at the solution); ";
  r.message = msg.str() + r.message;
  std::vector<Vec> u(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) u[k] = Eigen::Map<const Vec>(us[k], nu);
  finish(p, x0, u, u0, r);
  return r;
}

}  // namespace lookahead
