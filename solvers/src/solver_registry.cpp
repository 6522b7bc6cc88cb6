#include <lookahead/solvers/solver_registry.hpp>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/ceres_shooting.hpp>
#include <lookahead/solvers/nlopt_shooting.hpp>
#include <lookahead/solvers/sampling.hpp>

namespace lookahead {

std::vector<std::string> solver_names() {
  return {"ilqr", "ceres", "ceres-ms", "cem", "mppi", "random", "nlopt", "nlopt:<ALGORITHM>"};
}

std::unique_ptr<TrajectorySolver> make_solver(const SolverSpec& spec) {
  if (spec.name == "ilqr") {
    BoxIlqrOptions o;
    if (spec.iterations) o.lqr_iter = *spec.iterations;
    if (spec.eps) o.eps = *spec.eps;
    return std::make_unique<BoxIlqr>(o);
  }
  if (spec.name == "ceres" || spec.name == "ceres-ms") {
    CeresShootingOptions o;
    if (spec.iterations) o.max_iterations = *spec.iterations;
    if (spec.name == "ceres") return std::make_unique<CeresSingleShooting>(o);
    return std::make_unique<CeresMultipleShooting>(o);
  }
  if (spec.name == "cem") {
    CemOptions o;
    if (spec.iterations) o.iterations = *spec.iterations;
    if (spec.samples) o.samples = *spec.samples;
    o.seed = spec.seed;
    o.threads = spec.threads;
    return std::make_unique<Cem>(o);
  }
  if (spec.name == "mppi") {
    MppiOptions o;
    if (spec.iterations) o.iterations = *spec.iterations;
    if (spec.samples) o.samples = *spec.samples;
    o.seed = spec.seed;
    o.threads = spec.threads;
    return std::make_unique<Mppi>(o);
  }
  if (spec.name == "random") {
    RandomShootingOptions o;
    if (spec.samples) o.samples = *spec.samples;
    o.seed = spec.seed;
    o.threads = spec.threads;
    return std::make_unique<RandomShooting>(o);
  }
  if (spec.name == "nlopt" || spec.name.rfind("nlopt:", 0) == 0) {
    NloptShootingOptions o;
    o.algorithm = spec.name == "nlopt" ? spec.algorithm : spec.name.substr(6);
    if (spec.iterations) o.max_evaluations = *spec.iterations;
    o.seed = spec.seed;
    return std::make_unique<NloptShooting>(o);
  }
  const std::string valid = join(solver_names());
  throw make_error("unknown solver '", spec.name, "' (valid: ", valid, ")");
}

}  // namespace lookahead
