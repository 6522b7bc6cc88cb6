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
  std::string targets = "solves";
  std::string dp_grid = "512x321";
  int dp_torques = 5;
  double dp_tolerance = 1e-6;
  double expectile = 0.5;
  double upright_weight = 10.0;
  // Which basis flags were given: with --targets dp the others take
  // PendulumTerminalValueOptions' defaults.
  bool basis_given = false, theta_given = false, speed_given = false, ridge_given = false,
       expectile_given = false, upright_given = false;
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

// The most DP nodes x torques: one sweep over them takes about a second here.
constexpr long long kMaxDpNodeTorques = 50000000;

// ANGLESxSPEEDS, each a whole number in [lo, hi], their product within `most`.
std::pair<int, int> parse_grid(const std::string& grid, const std::string& flag, long long lo = 1,
                               long long hi = kMaxStarts, long long most = kMaxStarts,
                               const char* what = "start states") {
  const auto x = grid.find('x');
  if (x == std::string::npos)
    throw make_error(flag, ": '", grid, "' is not ANGLESxSPEEDS, e.g. 16x9");
  const auto n_theta = parse_integer(grid.substr(0, x), flag + " angles", lo, hi);
  const auto n_speed = parse_integer(grid.substr(x + 1), flag + " speeds", lo, hi);
  if (n_theta * n_speed > most)
    throw make_error(flag, ": '", grid, "' is ", n_theta * n_speed, " ", what,
                     ", more than the limit of ", most);
  return {static_cast<int>(n_theta), static_cast<int>(n_speed)};
}

// What the sparse fit holds: the features (16 entries a row for B-splines,
// every weight for Fourier-Legendre) and the factor of the normal equations
// (banded over a few angle rows of weights for B-splines, dense otherwise).
void check_fit_memory(double samples, const ValueBasis& basis, double limit_gib) {
  const double weights = basis.size();
  const bool spline = basis.kind == ValueBasisKind::BSpline;
  const double per_row = spline ? 16.0 : weights;
  const double factor = spline ? weights * 10.0 * (basis.speed_cells + 3) : weights * weights;
  std::ostringstream what;
  what << "value-fit: " << basis.size() << " weights x " << samples << " samples (sparse features "
       << "and the factor of the normal equations)";
  check_memory(48.0 * samples * per_row + 16.0 * factor, limit_gib, what.str(), "--max-memory");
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
  check_fit_memory(samples, basis, a.max_memory_gib);
}

// A DP whose nodes are the value (--basis grid): its sweeps bounded; the
// grid's size is checked by ValueBasis::validate.
void check_dp_nodes(const ValueFitArgs& a, const PendulumDpOptions& dp) {
  const long long nodes = static_cast<long long>(dp.angles) * dp.speeds;
  if (nodes * dp.torques > kMaxDpNodeTorques)
    throw make_error("value-fit: --dp-grid ", a.dp_grid, " (", nodes, " nodes) x --dp-torques ",
                     dp.torques, " is ", nodes * dp.torques,
                     " node-torques per sweep, more than the limit of ", kMaxDpNodeTorques);
  if (nodes > ValueBasis::kMaxGridWeights)
    throw make_error("value-fit: --dp-grid ", a.dp_grid, " is ", nodes,
                     " nodes, more than a grid value holds (", ValueBasis::kMaxGridWeights, ")");
}

// The same for DP targets: one sample per node.
void check_dp_fit(const ValueFitArgs& a, const PendulumDpOptions& dp, const ValueBasis& basis) {
  // The DP's own nodes are the samples; the upright ones are few.
  const long long nodes = static_cast<long long>(dp.angles) * dp.speeds;
  if (nodes * dp.torques > kMaxDpNodeTorques)
    throw make_error("value-fit: --dp-grid ", a.dp_grid, " (", nodes, " nodes) x --dp-torques ",
                     dp.torques, " is ", nodes * dp.torques,
                     " node-torques per sweep, more than the limit of ", kMaxDpNodeTorques);
  if (nodes < basis.size())
    throw make_error("value-fit: --dp-grid ", a.dp_grid, " gives ", nodes,
                     " cost-to-go samples for ", basis.size(),
                     " weights: use a finer grid or a smaller basis");
  check_fit_memory(static_cast<double>(nodes), basis, a.max_memory_gib);
}

int run_value_fit(const ValueFitArgs& a) {
  // The output first: an unusable target is found before an hour of solves.
  OutputSet outputs;
  const auto out = outputs.add("--out", a.out);
  if (a.folds == 1)
    throw make_error("--folds: 1 fold is no cross-validation; give 0 for none or 2 to 100");
  const bool dp_targets = a.targets == "dp";
  const auto [n_theta, n_speed] = parse_grid(a.grid, "--grid");
  ValueBasis basis;
  basis.fourier_order = a.fourier;
  basis.poly_degree = a.degree;
  basis.kind = parse_value_basis_kind(a.basis, "--basis");
  const bool grid = basis.kind == ValueBasisKind::Grid;
  if (grid && !dp_targets)
    throw make_error("--basis grid: only with --targets dp (the grid is the DP's nodes)");
  if (grid)
    for (const auto& [given, flag] :
         {std::pair{a.theta_given, "--theta-cells"}, std::pair{a.speed_given, "--speed-cells"},
          std::pair{a.ridge_given, "--ridge"}, std::pair{a.expectile_given, "--expectile"},
          std::pair{a.upright_given, "--upright-weight"}})
      if (given)
        throw make_error("--basis grid: ", flag,
                         " does not apply (nothing is fitted: the value is the --dp-grid nodes)");
  basis.theta_cells = a.theta_cells;
  basis.speed_cells = a.speed_cells;
  if (!grid) basis.validate();
  PendulumTerminalValueOptions tv;
  if (dp_targets) {
    if (a.basis_given && basis.kind == ValueBasisKind::FourierLegendre)
      throw make_error("--targets dp: --basis ", a.basis,
                       " is not supported (bspline or grid only)");
    const auto [dp_angles, dp_speeds] =
        parse_grid(a.dp_grid, "--dp-grid", 8, 4096, 4096LL * 4096, "nodes");
    if (dp_speeds < 3) throw make_error("--dp-grid: ", dp_speeds, " speeds, at least 3");
    tv.dp.angles = dp_angles;
    tv.dp.speeds = dp_speeds;
    tv.dp.torques = a.dp_torques;
    tv.dp.tolerance = a.dp_tolerance;
    tv.dp.threads = a.threads;
    if (grid) {
      tv.basis.kind = ValueBasisKind::Grid;
      tv.basis.theta_cells = dp_angles;
      tv.basis.speed_cells = dp_speeds - 1;
      tv.basis.speed_scale = PendulumParams{}.max_speed;
    }
    if (a.theta_given) tv.basis.theta_cells = a.theta_cells;
    if (a.speed_given) tv.basis.speed_cells = a.speed_cells;
    if (a.ridge_given) tv.fit.ridge = a.ridge;
    if (a.expectile_given) tv.fit.expectile = a.expectile;
    tv.fit.folds = a.folds;
    tv.upright_weight = a.upright_weight;
    tv.validate();
    basis = tv.basis;
    if (grid)
      check_dp_nodes(a, tv.dp);
    else
      check_dp_fit(a, tv.dp, basis);
  } else {
    if (a.expectile_given) throw make_error("--expectile: only with --targets dp");
    check_value_fit(a, static_cast<long long>(n_theta) * n_speed, basis);
  }
  const auto start = std::chrono::steady_clock::now();
  std::string source;
  ValueFitReport report;
  const PeriodicValueFunction v = [&] {
    if (dp_targets) {
      PendulumDpValue dp;
      PeriodicValueFunction fitted = fit_pendulum_terminal_value(tv, &report, &dp);
      std::ostringstream os;
      os << a.dp_grid << " DP nodes, " << tv.dp.torques << " torques, " << dp.sweeps << " sweeps";
      if (grid)
        os << "; the nodes are the value, nothing fitted";
      else
        os << "; upright LQR samples weight " << tv.upright_weight << "; expectile "
           << tv.fit.expectile << ", ridge " << tv.fit.ridge;
      source = os.str();
      return fitted;
    }
    source = a.grid + " grid, " + std::to_string(a.horizon) + "-step solves";
    const std::vector<ValueSample> samples = pendulum_value_targets(
        pendulum_value_grid(n_theta, n_speed), a.horizon, a.tail_stride, a.threads);
    return fit_value_function(samples, basis, pendulum_dynamics_tag(), a.ridge, a.folds, &report);
  }();
  if (!v.weights().allFinite())
    throw make_error("value-fit: the fit gave non-finite weights (", report.samples,
                     " samples); nothing was written");
  outputs.set(out, v.to_text());
  outputs.commit();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!a.quiet) {
    std::ostringstream os;
    os << "value-fit: " << report.samples << " cost-to-go samples (" << source << ") in " << seconds
       << " s\n"
       << "  basis   "
       << (basis.kind == ValueBasisKind::BSpline
               ? "cubic B-splines, " + std::to_string(basis.theta_cells) + " angle x " +
                     std::to_string(basis.speed_cells) + " speed cells"
           : basis.kind == ValueBasisKind::Grid
               ? "grid of the DP's nodes, " + std::to_string(basis.theta_cells) + " x " +
                     std::to_string(basis.speed_cells + 1) + ", Catmull-Rom between them"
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
  cmd->add_option("--targets", args->targets,
                  "solves (long-horizon BoxIlqr solves from --grid starts, default) or dp (value "
                  "iteration on a --dp-grid of states: every node a sample, cliffs included)")
      ->check(CLI::IsMember({"solves", "dp"}));
  cmd->add_option("--dp-grid", args->dp_grid,
                  "dp: ANGLESxSPEEDS nodes (default 512x321; each 8 to 4096, speeds >= 3)")
      ->check(refuse_empty);
  add_number(cmd, "--dp-torques", args->dp_torques, "dp: torques evenly over [-2, 2] (default 5)",
             2, 1001);
  add_number(cmd, "--dp-tolerance", args->dp_tolerance,
             "dp: stop the value iteration when no node moves more than this (default 1e-6; "
             "1e-3 stops a 2048x1025 grid after about 120 sweeps instead of about 700)",
             1e-12, 1e3);
  add_number(cmd, "--expectile", args->expectile,
             "dp: weight of samples the fit passes below (those above weigh 1 - it); 0.5 is "
             "least squares (default with dp 0.2)",
             0.001, 0.5);
  add_number(cmd, "--upright-weight", args->upright_weight,
             "dp: weight of the upright LQR samples (0: none; default 10)", 0.0, 1e6);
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
                  "fourier-legendre (global, default), bspline (local cubic splines, periodic "
                  "in the angle; follows the cliffs of the cost-to-go better) or grid (--targets "
                  "dp only: the DP's nodes themselves, Catmull-Rom between them; no fit)")
      ->check(CLI::IsMember({"fourier-legendre", "bspline", "grid"}));
  add_number(cmd, "--theta-cells", args->theta_cells, "bspline: cells over 2 pi (default 24)", 4,
             512);
  add_number(cmd, "--speed-cells", args->speed_cells,
             "bspline: cells over [-8, 8] rad/s (default 16; with --targets dp 64)", 1, 512);
  add_number(cmd, "--ridge", args->ridge,
             "Penalty per sample: on the weights (fourier-legendre) or on their second "
             "differences (bspline); default 1e-6, with --targets dp 1e-5",
             0.0, 1e6);
  add_number(cmd, "--folds", args->folds,
             "Cross-validation folds (default 5; 0 = none; 1 is refused)", 0, 100);
  add_number(cmd, "--threads", args->threads, "Threads for the solves (default 2)", 1, 256);
  add_number(cmd, "--max-memory", args->max_memory_gib,
             "GiB the fit may hold by its pre-flight estimate (default 4)", 0.001, 1024.0);
  cmd->add_option("--out", args->out, "Value file to write")->required()->check(refuse_empty);
  cmd->add_flag("--quiet", args->quiet, "No summary");
  return [args, cmd] {
    args->basis_given = cmd->count("--basis") > 0;
    args->theta_given = cmd->count("--theta-cells") > 0;
    args->speed_given = cmd->count("--speed-cells") > 0;
    args->ridge_given = cmd->count("--ridge") > 0;
    args->expectile_given = cmd->count("--expectile") > 0;
    args->upright_given = cmd->count("--upright-weight") > 0;
    return run_value_fit(*args);
  };
}

}  // namespace lookahead::cli
