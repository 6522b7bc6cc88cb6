#include <lookahead/solvers/nlopt_shooting.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <nlopt.h>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

const std::vector<std::string>& supported() {
  static const std::vector<std::string> names = {"LN_BOBYQA",       "LN_COBYLA",
                                                 "LN_SBPLX",        "LN_NELDERMEAD",
                                                 "LN_NEWUOA_BOUND", "GN_CRS2_LM",
                                                 "GN_ISRES",        "GN_ESCH",
                                                 "GN_DIRECT_L",     "LD_LBFGS",
                                                 "LD_SLSQP",        "LD_MMA",
                                                 "LD_CCSAQ",        "LD_TNEWTON_PRECOND_RESTART",
                                                 "LD_VAR2"};
  return names;
}

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};

// What the objective callback needs; it records the best point it has seen so
// the result never depends on what NLopt chooses to return on failure.
struct Context {
  const ShootingProblem* problem;
  const Vec* x0;
  bool gradient;
  std::vector<Vec> u;
  std::vector<Vec> grad;
  Trajectory scratch;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  int evaluations = 0;
  int failures = 0;
  std::string last_failure;
  std::vector<IterationLog> log;
  std::chrono::steady_clock::time_point start;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  const int nu = c.problem->nu();
  for (int k = 0; k < c.problem->horizon(); ++k)
    for (int i = 0; i < nu; ++i) c.u[k](i) = x[k * nu + i];
  ++c.evaluations;
  double cost = std::numeric_limits<double>::infinity();
  try {
    if (grad != nullptr) {
      cost = c.problem->cost_gradient(*c.x0, c.u, c.grad);
      for (int k = 0; k < c.problem->horizon(); ++k)
        for (int i = 0; i < nu; ++i) grad[k * nu + i] = c.grad[k](i);
    } else {
      cost = c.problem->rollout(*c.x0, c.u, c.scratch);
    }
  } catch (const Error& e) {
    ++c.failures;
    c.last_failure = e.what();
    if (grad != nullptr) std::fill(grad, grad + n, 0.0);
    return std::numeric_limits<double>::max();
  }
  if (!std::isfinite(cost)) return std::numeric_limits<double>::max();
  if (cost < c.best) {
    c.best = cost;
    c.best_x.assign(x, x + n);
    IterationLog entry;
    entry.iteration = c.evaluations;
    entry.cost = cost;
    entry.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count();
    c.log.push_back(entry);
  }
  return cost;
}

}  // namespace

std::vector<std::string> nlopt_algorithm_names() {
  return supported();
}

bool nlopt_uses_gradient(const std::string& algorithm) {
  return algorithm.rfind("LD_", 0) == 0;
}

void NloptShootingOptions::validate() const {
  const auto& names = supported();
  if (std::find(names.begin(), names.end(), algorithm) == names.end())
    throw make_error("NloptShootingOptions: algorithm '", algorithm, "' is not one of ",
                     join(names));
  if (max_evaluations < 1)
    throw make_error("NloptShootingOptions: max_evaluations = ", max_evaluations, " must be >= 1");
  if (!(max_seconds >= 0))
    throw make_error("NloptShootingOptions: max_seconds = ", max_seconds, " must be >= 0");
  if (!(xtol_rel >= 0))
    throw make_error("NloptShootingOptions: xtol_rel = ", xtol_rel, " must be >= 0");
  if (!(ftol_rel >= 0))
    throw make_error("NloptShootingOptions: ftol_rel = ", ftol_rel, " must be >= 0");
}

NloptShooting::NloptShooting(NloptShootingOptions options) : options_(std::move(options)) {
  options_.validate();
}

std::string NloptShooting::name() const {
  std::string n = "nlopt_" + options_.algorithm;
  for (auto& ch : n) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return n;
}

SolveResult NloptShooting::solve(const ShootingProblem& p, const Vec& x0,
                                 const Trajectory* warm_start) {
  const int N = p.horizon(), nu = p.nu();
  const unsigned n = static_cast<unsigned>(N * nu);
  const std::string who(name());
  const std::vector<Vec> u0 = p.start_controls(x0, warm_start, who.c_str());
  const bool global = options_.algorithm.rfind("GN_", 0) == 0;
  if (global && !p.bounded())
    throw make_error(name(), ": global algorithm ", options_.algorithm,
                     " needs control bounds; the problem has none");
  const nlopt_algorithm algorithm = nlopt_algorithm_from_string(options_.algorithm.c_str());
  std::unique_ptr<nlopt_opt_s, OptDeleter> opt(nlopt_create(algorithm, n));
  if (!opt) throw make_error(name(), ": nlopt_create failed for ", options_.algorithm);

  std::vector<double> x(n, 0.0);
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < nu; ++i) x[k * nu + i] = u0[static_cast<std::size_t>(k)](i);
  if (p.bounded()) {
    std::vector<double> lo(n), hi(n);
    for (int k = 0; k < N; ++k)
      for (int i = 0; i < nu; ++i) {
        lo[k * nu + i] = p.u_min()(i);
        hi[k * nu + i] = p.u_max()(i);
      }
    nlopt_set_lower_bounds(opt.get(), lo.data());
    nlopt_set_upper_bounds(opt.get(), hi.data());
  }
  Context ctx{&p,
              &x0,
              nlopt_uses_gradient(options_.algorithm),
              std::vector<Vec>(N, Vec(nu)),
              {},
              {},
              std::numeric_limits<double>::infinity(),
              x,
              0,
              0,
              {},
              {},
              std::chrono::steady_clock::now()};
  nlopt_set_min_objective(opt.get(), objective, &ctx);
  nlopt_set_maxeval(opt.get(), options_.max_evaluations);
  if (options_.max_seconds > 0) nlopt_set_maxtime(opt.get(), options_.max_seconds);
  if (options_.xtol_rel > 0) nlopt_set_xtol_rel(opt.get(), options_.xtol_rel);
  if (options_.ftol_rel > 0) nlopt_set_ftol_rel(opt.get(), options_.ftol_rel);
  if (options_.population > 0) nlopt_set_population(opt.get(), options_.population);
  if (global) nlopt_srand(static_cast<unsigned long>(options_.seed));

  double minf = 0.0;
  const nlopt_result rc = nlopt_optimize(opt.get(), x.data(), &minf);

  SolveResult r;
  switch (rc) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
    case NLOPT_ROUNDOFF_LIMITED:  // no further progress possible in double precision
      r.status = SolveStatus::Converged;
      break;
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED:
      r.status = SolveStatus::MaxIterations;
      break;
    default:
      r.status = SolveStatus::NumericalFailure;
  }
  r.message = std::string("nlopt ") + options_.algorithm + ": " + nlopt_result_to_string(rc) +
              " after " + std::to_string(ctx.evaluations) + " evaluations";
  if (ctx.failures > 0)
    r.message +=
        "; " + std::to_string(ctx.failures) + " rollouts failed (last: " + ctx.last_failure + ")";
  // The best point evaluated, which is what NLopt returns on success, and
  // still a feasible answer when it stopped on a failure.
  std::vector<Vec> u(N, Vec(nu));
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < nu; ++i) u[k](i) = ctx.best_x[k * nu + i];
  try {
    r.cost = p.rollout(x0, u, r.trajectory);
  } catch (const Error& e) {
    r.status = SolveStatus::NumericalFailure;
    r.message += std::string("; final rollout failed: ") + e.what();
  }
  r.iterations = ctx.evaluations;
  r.log = std::move(ctx.log);
  return r;
}

}  // namespace lookahead
