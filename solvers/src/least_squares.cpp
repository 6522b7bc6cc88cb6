#include <lookahead/solvers/least_squares.hpp>

#include <memory>

#include <ceres/ceres.h>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

// One residual block holding every residual, over one parameter block.
class Residuals final : public ceres::CostFunction {
 public:
  explicit Residuals(const LeastSquaresProblem& p) : p_(p) {
    mutable_parameter_block_sizes()->push_back(p.num_parameters);
    set_num_residuals(p.num_residuals);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Vec x = Eigen::Map<const Vec>(parameters[0], p_.num_parameters);
    Vec r(p_.num_residuals);
    Mat J;
    const bool want_j = jacobians != nullptr && jacobians[0] != nullptr;
    if (!p_.evaluate(x, r, want_j ? &J : nullptr)) return false;
    if (r.size() != p_.num_residuals || !r.allFinite()) return false;
    Eigen::Map<Vec>(residuals, p_.num_residuals) = r;
    if (want_j) {
      if (J.rows() != p_.num_residuals || J.cols() != p_.num_parameters || !J.allFinite())
        return false;
      // Ceres wants row-major Jacobians.
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], p_.num_residuals, p_.num_parameters) = J;
    }
    return true;
  }

 private:
  const LeastSquaresProblem& p_;
};

}  // namespace

void LeastSquaresOptions::validate() const {
  if (max_iterations < 1)
    throw make_error("LeastSquaresOptions: max_iterations = ", max_iterations, " must be >= 1");
  if (!(function_tolerance >= 0) || !(gradient_tolerance >= 0) || !(parameter_tolerance >= 0))
    throw Error("LeastSquaresOptions: tolerances must be >= 0");
}

LeastSquaresResult solve_least_squares(const LeastSquaresProblem& problem, const Vec& initial,
                                       const LeastSquaresOptions& options) {
  options.validate();
  if (problem.num_parameters < 1 || problem.num_residuals < 1 || !problem.evaluate)
    throw make_error("solve_least_squares: ", problem.num_parameters, " parameters and ",
                     problem.num_residuals,
                     " residuals; both must be >= 1 with an evaluate function");
  if (initial.size() != problem.num_parameters)
    throw make_error("solve_least_squares: initial has ", initial.size(), " entries, expected ",
                     problem.num_parameters);
  const bool bounded = problem.lower.size() > 0 || problem.upper.size() > 0;
  if (bounded && (problem.lower.size() != problem.num_parameters ||
                  problem.upper.size() != problem.num_parameters))
    throw make_error("solve_least_squares: bounds need ", problem.num_parameters, " entries each");

  LeastSquaresResult out;
  out.parameters = initial;
  if (bounded) out.parameters = out.parameters.cwiseMax(problem.lower).cwiseMin(problem.upper);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(po);
  const auto cost = std::make_unique<Residuals>(problem);
  ceres_problem.AddResidualBlock(cost.get(), nullptr, out.parameters.data());
  if (bounded)
    for (int i = 0; i < problem.num_parameters; ++i) {
      ceres_problem.SetParameterLowerBound(out.parameters.data(), i, problem.lower(i));
      ceres_problem.SetParameterUpperBound(out.parameters.data(), i, problem.upper(i));
    }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &ceres_problem, &summary);
  out.cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.message = summary.BriefReport();
  return out;
}

}  // namespace lookahead
