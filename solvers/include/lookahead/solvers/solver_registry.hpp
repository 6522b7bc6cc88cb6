#pragma once
/// \file
/// Trajectory solvers by name, with the few settings an experiment varies.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead {

struct SolverSpec {
  /// ilqr, ceres (single shooting), ceres-ms (multiple shooting), cem, mppi,
  /// random, or nlopt:<ALGORITHM> (e.g. nlopt:LN_BOBYQA; plain "nlopt" takes
  /// `algorithm`).
  std::string name = "ilqr";
  std::string algorithm = "LD_LBFGS";  ///< for plain "nlopt"
  /// ilqr: lqr_iter; ceres: Ceres iterations; cem / mppi: iterations per
  /// solve; nlopt: evaluations; random: ignored. Unset: the solver's default.
  std::optional<int> iterations;
  std::optional<int> samples;  ///< cem / mppi / random
  std::optional<double> eps;   ///< ilqr: convergence threshold on the control step
  std::uint64_t seed = 0;      ///< sampling planners and NLopt's global methods
  int threads = 1;             ///< sampling planners
};

/// Every name make_solver accepts ("nlopt:<ALGORITHM>" stands for the
/// family of names with an NLopt algorithm after the colon).
std::vector<std::string> solver_names();
/// Throws Error for an unknown name (listing the valid ones) or a bad setting.
std::unique_ptr<TrajectorySolver> make_solver(const SolverSpec& spec);

}  // namespace lookahead
