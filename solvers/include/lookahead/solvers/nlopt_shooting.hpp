#pragma once
/// \file
/// NloptShooting: single shooting over the control sequence with NLopt, by
/// algorithm name. Derivative-free local (LN_*) and global (GN_*) methods see
/// only cost values; gradient-based ones (LD_*) get the exact gradient from
/// the problem's adjoint pass (ShootingProblem::cost_gradient).

#include <cstdint>
#include <string>
#include <vector>

#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead {

struct NloptShootingOptions {
  /// One of nlopt_algorithm_names(), e.g. "LN_BOBYQA", "GN_CRS2_LM", "LD_LBFGS".
  std::string algorithm = "LD_LBFGS";
  int max_evaluations = 2000;  ///< cost evaluations (with gradient, for LD_*)
  double max_seconds = 0.0;    ///< wall-time limit; 0 = none
  double xtol_rel = 1e-8;      ///< relative change of the controls; 0 = off
  double ftol_rel = 1e-12;     ///< relative change of the cost; 0 = off
  unsigned population = 0;     ///< GN_* population size; 0 = NLopt's default
  /// Seed of NLopt's generator for the stochastic algorithms (GN_CRS2_LM,
  /// GN_ISRES, GN_ESCH). NLopt's generator is process-global: solves that use
  /// it are reproducible only when not run concurrently.
  std::uint64_t seed = 0;
  /// Throws Error naming the field; an unknown algorithm lists the valid ones.
  void validate() const;
};

/// The algorithms NloptShooting accepts (NLopt's names without "NLOPT_").
std::vector<std::string> nlopt_algorithm_names();
/// True for the LD_* algorithms, which use the adjoint gradient.
bool nlopt_uses_gradient(const std::string& algorithm);

class NloptShooting final : public TrajectorySolver {
 public:
  explicit NloptShooting(NloptShootingOptions options = {});
  std::string name() const override;  ///< "nlopt_" + lower-case algorithm, e.g. "nlopt_ln_bobyqa"
  /// Global algorithms (GN_*) need a bounded problem (Error otherwise).
  SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                    const Trajectory* warm_start) override;
  const NloptShootingOptions& options() const { return options_; }

 private:
  NloptShootingOptions options_;
};

}  // namespace lookahead
