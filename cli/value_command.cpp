// `lookahead value-fit`: fit a terminal cost-to-go for Pendulum-v1 MPC from
// long-horizon solves and save it for `lookahead mpc --terminal-value`.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/mpc/terminal_value.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace lookahead::cli {

namespace {

struct ValueFitArgs {
  std::string grid = "16x9";
  int horizon = 100;
  int tail_stride = 5;
  int fourier = 4;
  int degree = 6;
  std::string basis = "fourier-legendre";
  int theta_cells = 24;
  int speed_cells = 16;
  double ridge = 1e-6;
  int folds = 5;
  int threads = 2;
  std::string out;
  bool quiet = false;
};

int run_value_fit(const ValueFitArgs& a) {
  const auto x = a.grid.find('x');
  if (x == std::string::npos)
    throw make_error("--grid: '", a.grid, "' is not ANGLESxSPEEDS, e.g. 16x9");
  const double n_theta = parse_number(a.grid.substr(0, x), "--grid angles");
  const double n_speed = parse_number(a.grid.substr(x + 1), "--grid speeds");
  if (n_theta < 1 || n_speed < 1 || n_theta != static_cast<int>(n_theta) ||
      n_speed != static_cast<int>(n_speed))
    throw make_error("--grid: '", a.grid, "' needs two positive integers");
  if (a.threads < 1) throw make_error("--threads: ", a.threads, " must be >= 1");
  ValueBasis basis;
  basis.fourier_order = a.fourier;
  basis.poly_degree = a.degree;
  basis.kind = parse_value_basis_kind(a.basis, "--basis");
  basis.theta_cells = a.theta_cells;
  basis.speed_cells = a.speed_cells;
  basis.validate();
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ValueSample> samples = pendulum_value_targets(
      pendulum_value_grid(static_cast<int>(n_theta), static_cast<int>(n_speed)), a.horizon,
      a.tail_stride, a.threads);
  ValueFitReport report;
  const PeriodicValueFunction v =
      fit_value_function(samples, basis, pendulum_dynamics_tag(), a.ridge, a.folds, &report);
  const std::filesystem::path parent = std::filesystem::path(a.out).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  v.save(a.out);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!a.quiet) {
    std::ostringstream os;
    os << "value-fit: " << report.samples << " cost-to-go samples (" << a.grid << " grid, "
       << a.horizon << "-step solves) in " << seconds << " s\n"
       << "  basis   "
       << (basis.kind == ValueBasisKind::BSpline
               ? "cubic B-splines, " + std::to_string(a.theta_cells) + " angle x " +
                     std::to_string(a.speed_cells) + " speed cells"
               : "Fourier order " + std::to_string(a.fourier) + " x Legendre degree " +
                     std::to_string(a.degree))
       << " (" << basis.size() << " weights)\n"
       << "  RMSE    train " << report.train_rmse << ", " << report.folds << "-fold CV "
       << report.cv_rmse << "\n"
       << "  V(pi, 0) = " << v.value(Vec{{3.141592653589793, 0.0}}) << "\n"
       << "  saved   " << a.out << "\n";
    std::cout << os.str();
  }
  return 0;
}

}  // namespace

Runner add_value_fit_command(CLI::App& app) {
  auto args = std::make_shared<ValueFitArgs>();
  auto* cmd = app.add_subcommand(
      "value-fit",
      "Fit a terminal cost-to-go V(theta, thetadot) for Pendulum-v1 MPC by Ceres least squares "
      "to the costs of long-horizon BoxIlqr solves from a grid of start states, and save it for "
      "`lookahead mpc --terminal-value`");
  cmd->add_option("--grid", args->grid, "Start states: ANGLESxSPEEDS (default 16x9)");
  cmd->add_option("--horizon", args->horizon, "Steps of each long-horizon solve (default 100)");
  cmd->add_option(
      "--tail-stride", args->tail_stride,
      "Also use every N-th state of each solved trajectory (0: starts only; default 5)");
  cmd->add_option("--fourier", args->fourier, "Fourier order in theta (default 4)");
  cmd->add_option("--degree", args->degree, "Legendre degree in thetadot (default 6)");
  cmd->add_option("--basis", args->basis,
                  "fourier-legendre (global, default) or bspline (local cubic splines, periodic "
                  "in the angle; follows the cliffs of the cost-to-go better)")
      ->check(CLI::IsMember({"fourier-legendre", "bspline"}));
  cmd->add_option("--theta-cells", args->theta_cells, "bspline: cells over 2 pi (default 24)");
  cmd->add_option("--speed-cells", args->speed_cells,
                  "bspline: cells over [-8, 8] rad/s (default 16)");
  cmd->add_option("--ridge", args->ridge,
                  "Penalty per sample: on the weights (fourier-legendre) or on their second "
                  "differences (bspline); default 1e-6");
  cmd->add_option("--folds", args->folds, "Cross-validation folds (default 5; 0 = none)");
  cmd->add_option("--threads", args->threads, "Threads for the solves (default 2)");
  cmd->add_option("--out", args->out, "Value file to write")->required();
  cmd->add_flag("--quiet", args->quiet, "No summary");
  return [args] { return run_value_fit(*args); };
}

}  // namespace lookahead::cli
