#include <lookahead/solvers/pendulum_value_targets.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/lqr.hpp>

namespace lookahead {

std::vector<Vec> pendulum_value_grid(int n_theta, int n_speed) {
  if (n_theta < 1 || n_speed < 1)
    throw make_error("pendulum_value_grid: ", n_theta, " x ", n_speed, " must both be >= 1");
  std::vector<Vec> out;
  for (int i = 0; i < n_theta; ++i)
    for (int j = 0; j < n_speed; ++j) {
      const double th = -std::numbers::pi + 2.0 * std::numbers::pi * i / n_theta;
      const double w = n_speed == 1 ? 0.0 : -8.0 + 16.0 * j / (n_speed - 1);
      out.push_back(Vec{{th, w}});
    }
  return out;
}

std::vector<ValueSample> pendulum_value_targets(const std::vector<Vec>& starts, int horizon,
                                                int tail_stride, int threads,
                                                const PendulumStartSolve& solve) {
  if (horizon < 1) throw make_error("pendulum_value_targets: horizon = ", horizon, " must be >= 1");
  if (tail_stride < 0)
    throw make_error("pendulum_value_targets: tail_stride = ", tail_stride, " must be >= 0");
  if (threads < 1) throw make_error("pendulum_value_targets: threads = ", threads, " must be >= 1");
  if (!solve) throw make_error("pendulum_value_targets: no solve function");
  std::vector<std::vector<ValueSample>> per_start(starts.size());
  const QuadraticCost cost = pendulum_swingup_cost();
  parallel_for(static_cast<int>(starts.size()), threads, [&](int i) {
    const Vec& x0 = starts[static_cast<std::size_t>(i)];
    const SolveResult best = solve(x0);
    if (!std::isfinite(best.cost)) return;
    const auto steps = static_cast<std::size_t>(horizon);
    if (best.trajectory.u.size() != steps || best.trajectory.x.size() != steps + 1)
      throw make_error("pendulum_value_targets: the solve from (", x0(0), ", ", x0(1), ") has ",
                       best.trajectory.u.size(), " controls and ", best.trajectory.x.size(),
                       " states; expected ", horizon, " and ", horizon + 1);
    auto& out = per_start[static_cast<std::size_t>(i)];
    out.push_back({x0, best.cost});
    if (tail_stride == 0) return;
    // Remaining cost from step k: the total minus the stages already paid.
    double paid = 0.0;
    for (int k = 0; k <= horizon / 2; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (k > 0 && k % tail_stride == 0) out.push_back({best.trajectory.x[kk], best.cost - paid});
      paid += cost.value(k, best.trajectory.x[kk], best.trajectory.u[kk]);
    }
  });
  std::vector<ValueSample> all;
  for (auto& v : per_start) all.insert(all.end(), v.begin(), v.end());
  return all;
}

void PendulumDpOptions::validate() const {
  if (angles < 8 || angles > 4096)
    throw make_error("PendulumDpOptions: angles = ", angles, " must be in [8, 4096]");
  if (speeds < 3 || speeds > 4096)
    throw make_error("PendulumDpOptions: speeds = ", speeds, " must be in [3, 4096]");
  if (torques < 2 || torques > 1001)
    throw make_error("PendulumDpOptions: torques = ", torques, " must be in [2, 1001]");
  if (max_sweeps < 1 || max_sweeps > 100000)
    throw make_error("PendulumDpOptions: max_sweeps = ", max_sweeps, " must be in [1, 100000]");
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw make_error("PendulumDpOptions: tolerance = ", tolerance, " must be > 0");
  if (threads < 1) throw make_error("PendulumDpOptions: threads = ", threads, " must be >= 1");
}

Vec PendulumDpValue::node(int i, int j) const {
  const PendulumParams p;
  return Vec{{-std::numbers::pi + 2.0 * std::numbers::pi * i / options.angles,
              -p.max_speed + 2.0 * p.max_speed * j / (options.speeds - 1)}};
}

namespace {

// Interpolation of node values `v` (angles x speeds, angle-major) at
// (theta, thetadot), the angle wrapped, the speed clamped to the grid:
// bilinear, or Catmull-Rom cubic in both axes (exact for cubics, so far less
// of the smearing that every sweep adds to the cliffs, limited to the range
// of the surrounding nodes; the speed's end cells reuse the end node).
double interpolate(const std::vector<double>& v, int na, int ns, double max_speed, bool cubic,
                   double theta, double speed) {
  double a = (theta + std::numbers::pi) / (2.0 * std::numbers::pi) * na;
  a -= na * std::floor(a / na);
  int i = static_cast<int>(a);
  if (i >= na) i = na - 1;  // a rounded up to na
  const double fa = a - i;
  const double s = std::clamp((speed + max_speed) / (2.0 * max_speed), 0.0, 1.0) * (ns - 1);
  const int j = std::min(static_cast<int>(s), ns - 2);
  const double fs = s - j;
  const auto at = [&](int ii, int jj) {
    ii = ((ii % na) + na) % na;
    jj = std::clamp(jj, 0, ns - 1);
    return v[static_cast<std::size_t>(ii) * ns + static_cast<std::size_t>(jj)];
  };
  if (!cubic)
    return (1 - fa) * ((1 - fs) * at(i, j) + fs * at(i, j + 1)) +
           fa * ((1 - fs) * at(i + 1, j) + fs * at(i + 1, j + 1));
  const auto weights = [](double t, double w[4]) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2 * t2 - t);
    w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
    w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
  };
  double wa[4], ws[4];
  weights(fa, wa);
  weights(fs, ws);
  double out = 0.0;
  for (int p = 0; p < 4; ++p) {
    double row = 0.0;
    for (int q = 0; q < 4; ++q) row += ws[q] * at(i - 1 + p, j - 1 + q);
    out += wa[p] * row;
  }
  // Limited to the four surrounding nodes: an overshoot below them would be
  // picked by every min and drift down without end.
  const double c00 = at(i, j), c01 = at(i, j + 1), c10 = at(i + 1, j), c11 = at(i + 1, j + 1);
  return std::clamp(out, std::min({c00, c01, c10, c11}), std::max({c00, c01, c10, c11}));
}

}  // namespace

double PendulumDpValue::value(const Vec& x) const {
  if (x.size() != 2 || !x.allFinite())
    throw make_error("PendulumDpValue: state has ", x.size(),
                     " entries or is not finite; expected (theta, thetadot)");
  if (values.size() != static_cast<std::size_t>(options.angles) * options.speeds)
    throw make_error("PendulumDpValue: ", values.size(), " values for ", options.angles, " x ",
                     options.speeds, " nodes");
  return interpolate(values, options.angles, options.speeds, PendulumParams{}.max_speed,
                     options.cubic, x(0), x(1));
}

PendulumDpValue pendulum_dp_value(const PendulumDpOptions& options) {
  options.validate();
  const PendulumParams params;
  const GymPendulumDynamics f(params);
  const QuadraticCost cost = pendulum_swingup_cost();
  const int na = options.angles, ns = options.speeds, nu = options.torques;
  std::vector<Vec> torques;
  for (int k = 0; k < nu; ++k)
    torques.push_back(
        Vec::Constant(1, -params.max_torque + 2.0 * params.max_torque * k / (nu - 1)));
  PendulumDpValue out;
  out.options = options;
  out.values.assign(static_cast<std::size_t>(na) * ns, 0.0);
  std::vector<double> next(out.values.size());
  std::vector<double> row_change(static_cast<std::size_t>(na));
  // Jacobi sweeps (every node from the previous sweep's values), one angle
  // row per task, so the result does not depend on the thread count.
  for (out.sweeps = 0; out.sweeps < options.max_sweeps;) {
    parallel_for(na, options.threads, [&](int i) {
      Vec x(2), x1(2);
      double change = 0.0;
      for (int j = 0; j < ns; ++j) {
        x = out.node(i, j);
        double best = std::numeric_limits<double>::infinity();
        for (const Vec& u : torques) {
          f.step_into(x, u, x1);
          best =
              std::min(best, cost.value(0, x, u) + interpolate(out.values, na, ns, params.max_speed,
                                                               options.cubic, x1(0), x1(1)));
        }
        const std::size_t at = static_cast<std::size_t>(i) * ns + j;
        change = std::max(change, std::abs(best - out.values[at]));
        next[at] = best;
      }
      row_change[static_cast<std::size_t>(i)] = change;
    });
    out.values.swap(next);
    ++out.sweeps;
    out.last_change = *std::max_element(row_change.begin(), row_change.end());
    if (out.last_change <= options.tolerance) {
      out.converged = true;
      break;
    }
  }
  return out;
}

std::vector<ValueSample> pendulum_dp_value_targets(const PendulumDpValue& dp) {
  std::vector<ValueSample> out;
  out.reserve(dp.values.size());
  for (int i = 0; i < dp.options.angles; ++i)
    for (int j = 0; j < dp.options.speeds; ++j)
      out.push_back(
          {dp.node(i, j), dp.values[static_cast<std::size_t>(i) * dp.options.speeds + j]});
  return out;
}

std::vector<ValueSample> pendulum_upright_targets(int n, double max_angle, double max_speed,
                                                  int steps, double weight) {
  if (n < 2 || n > 1000)
    throw make_error("pendulum_upright_targets: n = ", n, " must be in [2, 1000]");
  if (!(max_angle > 0) || !std::isfinite(max_angle))
    throw make_error("pendulum_upright_targets: max_angle = ", max_angle, " must be > 0");
  if (!(max_speed > 0) || !std::isfinite(max_speed))
    throw make_error("pendulum_upright_targets: max_speed = ", max_speed, " must be > 0");
  if (steps < 1) throw make_error("pendulum_upright_targets: steps = ", steps, " must be >= 1");
  if (!(weight > 0) || !std::isfinite(weight))
    throw make_error("pendulum_upright_targets: weight = ", weight, " must be > 0");
  const PendulumParams params;
  const GymPendulumDynamics f(params);
  const QuadraticCost cost = pendulum_swingup_cost();
  Mat A, B;
  f.jacobians(Vec::Zero(2), Vec::Zero(1), A, B);
  // A long finite horizon: K_0 is the infinite-horizon gain to many digits.
  Mat Q = Mat::Zero(2, 2);
  Q.diagonal() << 1.0, 0.1;
  const LqrSolution lqr = solve_lqr(A, B, Q, Mat::Constant(1, 1, 0.001), Q, 400, Vec::Zero(2));
  const Mat& K = lqr.K.front();
  std::vector<ValueSample> out;
  Vec x(2), next(2), u(1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec x0{
          {-max_angle + 2.0 * max_angle * i / (n - 1), -max_speed + 2.0 * max_speed * j / (n - 1)}};
      x = x0;
      double total = 0.0;
      bool inside = true;
      for (int k = 0; k < steps && inside; ++k) {
        u = K * Vec{{angle_normalize(x(0)), x(1)}};
        inside = std::abs(u(0)) <= params.max_torque;
        total += cost.value(k, x, u);
        f.step_into(x, u, next);
        x = next;
      }
      if (inside) out.push_back({x0, total, weight});
    }
  return out;
}

void PendulumTerminalValueOptions::validate() const {
  dp.validate();
  basis.validate();
  fit.validate();
  if (!(upright_weight >= 0) || !std::isfinite(upright_weight))
    throw make_error("PendulumTerminalValueOptions: upright_weight = ", upright_weight,
                     " must be >= 0");
}

PeriodicValueFunction fit_pendulum_terminal_value(const PendulumTerminalValueOptions& options,
                                                  ValueFitReport* report, PendulumDpValue* dp) {
  options.validate();
  PendulumDpValue v = pendulum_dp_value(options.dp);
  if (!v.converged)
    throw make_error("fit_pendulum_terminal_value: the grid DP did not converge in ", v.sweeps,
                     " sweeps (last change ", v.last_change, ", tolerance ", options.dp.tolerance,
                     ")");
  if (options.basis.kind == ValueBasisKind::Grid) {
    // The DP's nodes are the weights: nothing is smoothed away.
    ValueBasis grid = options.basis;
    grid.theta_cells = options.dp.angles;
    grid.speed_cells = options.dp.speeds - 1;
    grid.speed_scale = PendulumParams{}.max_speed;
    grid.validate();
    PeriodicValueFunction out(
        grid, Eigen::Map<const Vec>(v.values.data(), static_cast<Eigen::Index>(v.values.size())),
        pendulum_dynamics_tag());
    if (report) {
      double sq = 0.0;
      for (int i = 0; i < options.dp.angles; ++i)
        for (int j = 0; j < options.dp.speeds; ++j)
          sq += std::pow(out.value(v.node(i, j)) -
                             v.values[static_cast<std::size_t>(i) * options.dp.speeds + j],
                         2);
      *report = {};
      report->samples = static_cast<int>(v.values.size());
      report->train_rmse = std::sqrt(sq / static_cast<double>(v.values.size()));
      report->converged = true;
    }
    if (dp) *dp = std::move(v);
    return out;
  }
  std::vector<ValueSample> samples = pendulum_dp_value_targets(v);
  if (options.upright_weight > 0) {
    const std::vector<ValueSample> up =
        pendulum_upright_targets(25, 0.4, 1.5, 200, options.upright_weight);
    samples.insert(samples.end(), up.begin(), up.end());
  }
  PeriodicValueFunction out =
      fit_value_function(samples, options.basis, pendulum_dynamics_tag(), options.fit, report);
  if (dp) *dp = std::move(v);
  return out;
}

}  // namespace lookahead
