#include <lookahead/solvers/pendulum_value_targets.hpp>

#include <cmath>
#include <numbers>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/solvers/cost.hpp>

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

}  // namespace lookahead
