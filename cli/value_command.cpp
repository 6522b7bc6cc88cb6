// `lookahead value-fit`: fit a terminal cost-to-go for Pendulum-v1 MPC from
// long-horizon solves and save it for `lookahead mpc --terminal-value`.
#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>
#include <utility>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/mpc/terminal_value.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"

namespace lookahead::cli {

namespace {

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The most start states of --grid, and of start states x --horizon steps:
// one start at horizon 100 takes about 0.14 s here, so the limit is about
// 25 minutes of solving on one thread.
constexpr long long kMaxStarts = 10000;
constexpr long long kMaxStartSteps = 1000000;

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
  double max_memory_gib = 4.0;
  std::string out;
  bool quiet = false;
};

// ANGLESxSPEEDS, each a whole number, their product within kMaxStarts.
std::pair<int, int> parse_grid(const std::string& grid) {
  const auto x = grid.find('x');
  if (x == std::string::npos)
    throw make_error("--grid: '", grid, "' is not ANGLESxSPEEDS, e.g. 16x9");
  const auto n_theta = parse_integer(grid.substr(0, x), "--grid angles", 1, kMaxStarts);
  const auto n_speed = parse_integer(grid.substr(x + 1), "--grid speeds", 1, kMaxStarts);
  if (n_theta * n_speed > kMaxStarts)
    throw make_error("--grid: '", grid, "' is ", n_theta * n_speed,
                     " start states, more than the limit of ", kMaxStarts);
  return {static_cast<int>(n_theta), static_cast<int>(n_speed)};
}

// Every problem the fit would meet after the solves, found before them: too
// long a run, fewer samples than weights, more memory than allowed.
void check_value_fit(const ValueFitArgs& a, long long starts, const ValueBasis& basis) {
  if (starts * a.horizon > kMaxStartSteps)
    throw make_error("value-fit: --grid ", a.grid, " (", starts, " starts) x --horizon ", a.horizon,
                     " is ", starts * a.horizon, " start-steps, more than the limit of ",
                     kMaxStartSteps);
  // Samples at most: each start, plus its tail states every tail_stride steps
  // up to half the horizon.
  const long long per_start = 1 + (a.tail_stride > 0 ? (a.horizon / 2) / a.tail_stride : 0);
  const double samples = static_cast<double>(starts * per_start);
  const double weights = basis.size();
  if (samples < weights)
    throw make_error("value-fit: at most ", samples, " cost-to-go samples (--grid ", a.grid,
                     ", --horizon ", a.horizon, ", --tail-stride ", a.tail_stride, ") for ",
                     basis.size(), " weights: use more starts or a smaller basis");
  // The fit holds the features (samples x weights), the penalty rows and the
  // Jacobian Ceres factorises densely (rows x weights, twice over).
  const double penalty_rows =
      basis.kind == ValueBasisKind::BSpline
          ? static_cast<double>(basis.theta_cells) * (2.0 * basis.speed_cells + 4.0)
          : weights;
  std::ostringstream what;
  what << "value-fit: " << basis.size() << " weights x " << samples + penalty_rows
       << " rows (samples and penalty)";
  check_memory(32.0 * weights * (samples + penalty_rows), a.max_memory_gib, what.str(),
               "--max-memory");
}

int run_value_fit(const ValueFitArgs& a) {
  // The output first: an unusable target is found before an hour of solves.
  OutputSet outputs;
  const auto out = outputs.add("--out", a.out);
  if (a.folds == 1)
    throw make_error("--folds: 1 fold is no cross-validation; give 0 for none or 2 to 100");
  const auto [n_theta, n_speed] = parse_grid(a.grid);
  ValueBasis basis;
  basis.fourier_order = a.fourier;
  basis.poly_degree = a.degree;
  basis.kind = parse_value_basis_kind(a.basis, "--basis");
  basis.theta_cells = a.theta_cells;
  basis.speed_cells = a.speed_cells;
  basis.validate();
  check_value_fit(a, static_cast<long long>(n_theta) * n_speed, basis);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ValueSample> samples = pendulum_value_targets(
      pendulum_value_grid(n_theta, n_speed), a.horizon, a.tail_stride, a.threads);
  ValueFitReport report;
  const PeriodicValueFunction v =
      fit_value_function(samples, basis, pendulum_dynamics_tag(), a.ridge, a.folds, &report);
  if (!v.weights().allFinite())
    throw make_error("value-fit: the fit gave non-finite weights (", report.samples,
                     " samples); nothing was written");
  outputs.set(out, v.to_text());
  outputs.commit();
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
       << "  RMSE    train " << report.train_rmse << ", "
       << (report.folds > 1 ? std::to_string(report.folds) + "-fold CV " + number(report.cv_rmse)
                            : std::string("no cross-validation (--folds 0)"))
       << "\n"
       << "  V(pi, 0) = " << v.value(Vec{{3.141592653589793, 0.0}}) << "\n"
       << "  saved   " << a.out << "\n";
    (a.out == "-" ? std::cerr : std::cout) << os.str();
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
  cmd->add_option("--grid", args->grid,
                  "Start states: ANGLESxSPEEDS (default 16x9; at most 10000 starts, and starts x "
                  "--horizon at most 1000000)")
      ->check(refuse_empty);
  add_number(cmd, "--horizon", args->horizon, "Steps of each long-horizon solve (default 100)", 10,
             1000);
  add_number(cmd, "--tail-stride", args->tail_stride,
             "Also use every N-th state of each solved trajectory (0: starts only; default 5)", 0,
             1000);
  add_number(cmd, "--fourier", args->fourier, "Fourier order in theta (default 4)", 0, 50);
  add_number(cmd, "--degree", args->degree, "Legendre degree in thetadot (default 6)", 0, 50);
  cmd->add_option("--basis", args->basis,
                  "fourier-legendre (global, default) or bspline (local cubic splines, periodic "
                  "in the angle; follows the cliffs of the cost-to-go better)")
      ->check(CLI::IsMember({"fourier-legendre", "bspline"}));
  add_number(cmd, "--theta-cells", args->theta_cells, "bspline: cells over 2 pi (default 24)", 4,
             512);
  add_number(cmd, "--speed-cells", args->speed_cells,
             "bspline: cells over [-8, 8] rad/s (default 16)", 1, 512);
  add_number(cmd, "--ridge", args->ridge,
             "Penalty per sample: on the weights (fourier-legendre) or on their second "
             "differences (bspline); default 1e-6",
             0.0, 1e6);
  add_number(cmd, "--folds", args->folds,
             "Cross-validation folds (default 5; 0 = none; 1 is refused)", 0, 100);
  add_number(cmd, "--threads", args->threads, "Threads for the solves (default 2)", 1, 256);
  add_number(cmd, "--max-memory", args->max_memory_gib,
             "GiB the fit may hold by its pre-flight estimate (default 4)", 0.001, 1024.0);
  cmd->add_option("--out", args->out, "Value file to write")->required()->check(refuse_empty);
  cmd->add_flag("--quiet", args->quiet, "No summary");
  return [args] { return run_value_fit(*args); };
}

}  // namespace lookahead::cli
