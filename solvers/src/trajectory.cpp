#include <lookahead/solvers/trajectory.hpp>

namespace lookahead {

std::string to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::Converged:
      return "converged";
    case SolveStatus::MaxIterations:
      return "max_iterations";
    case SolveStatus::LineSearchFailed:
      return "line_search_failed";
    case SolveStatus::NumericalFailure:
      return "numerical_failure";
  }
  return "unknown";
}

}  // namespace lookahead
