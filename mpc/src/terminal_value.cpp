#include <lookahead/mpc/terminal_value.hpp>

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

}  // namespace lookahead
