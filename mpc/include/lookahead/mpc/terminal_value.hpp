#pragma once
/// \file
/// A terminal cost-to-go for short-horizon pendulum MPC, fitted by Ceres
/// from long-horizon solves: a 0.5 s horizon cannot see a whole swing-up,
/// but a value of the state at its end can.

#include <vector>

#include <lookahead/solvers/cost.hpp>

#include <lookahead/dynamics/pendulum.hpp>               // pendulum_dynamics_tag
#include <lookahead/solvers/pendulum_value_targets.hpp>  // pendulum_value_grid
#include <lookahead/solvers/value_function.hpp>

namespace lookahead {

/// Cost-to-go samples (solvers' pendulum_value_targets) with each start
/// solved by best_swingup_trajectory: the best `horizon`-step open-loop cost
/// of the swing-up problem, and, every `tail_stride` steps along that
/// trajectory up to half the horizon, the states it visits with their
/// remaining costs (0 = no tails). Starts run on `threads` threads; the
/// result does not depend on the thread count.
std::vector<ValueSample> pendulum_value_targets(const std::vector<Vec>& starts, int horizon,
                                                int tail_stride, int threads);

/// How a value predicts the cost still to pay along the best swing-up from
/// one start (best_swingup_trajectory over `steps`): at every state of its
/// first half, V against the trajectory's remaining cost. These are the
/// states an optimal closed loop rides — on the cliffs of the cost-to-go —
/// and none of them is a grid node or grid start, so it is a held-out check.
struct SwingupValueCheck {
  int states = 0;
  double rmse = 0.0;
  double bias = 0.0;  ///< mean of V - remaining cost
  double max_abs_error = 0.0;
  double optimal_cost = 0.0;  ///< of the trajectory checked against
};
/// Error for steps < 2 or an init that is not a finite (theta, thetadot).
SwingupValueCheck check_value_along_swingup(const TerminalCost& value, const Vec& init, int steps);

}  // namespace lookahead
