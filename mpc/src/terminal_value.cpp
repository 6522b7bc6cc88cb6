#include <lookahead/mpc/terminal_value.hpp>

#include <algorithm>
#include <cmath>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>

namespace lookahead {

std::vector<ValueSample> pendulum_value_targets(const std::vector<Vec>& starts, int horizon,
                                                int tail_stride, int threads) {
  if (horizon < 10)
    throw make_error("pendulum_value_targets: horizon = ", horizon, " must be >= 10");
  return pendulum_value_targets(starts, horizon, tail_stride, threads, [horizon](const Vec& x0) {
    return best_swingup_trajectory(x0, horizon);
  });
}

SwingupValueCheck check_value_along_swingup(const TerminalCost& value, const Vec& init, int steps) {
  if (steps < 2) throw make_error("check_value_along_swingup: steps = ", steps, " must be >= 2");
  if (init.size() != 2 || !init.allFinite())
    throw make_error("check_value_along_swingup: init has ", init.size(),
                     " entries or is not finite; expected (theta, thetadot)");
  const SolveResult best = best_swingup_trajectory(init, steps);
  const QuadraticCost cost = pendulum_swingup_cost();
  SwingupValueCheck out;
  out.optimal_cost = best.cost;
  double paid = 0.0, sq = 0.0;
  for (int k = 0; k <= steps / 2; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double e = value.value(best.trajectory.x[kk]) - (best.cost - paid);
    sq += e * e;
    out.bias += e;
    out.max_abs_error = std::max(out.max_abs_error, std::abs(e));
    ++out.states;
    paid += cost.value(k, best.trajectory.x[kk], best.trajectory.u[kk]);
  }
  out.rmse = std::sqrt(sq / out.states);
  out.bias /= out.states;
  return out;
}

}  // namespace lookahead
