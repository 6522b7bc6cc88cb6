#pragma once
/// \file
/// A terminal cost-to-go for short-horizon pendulum MPC, fitted by Ceres
/// from long-horizon solves: a 0.5 s horizon cannot see a whole swing-up,
/// but a value of the state at its end can.

#include <vector>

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

}  // namespace lookahead
