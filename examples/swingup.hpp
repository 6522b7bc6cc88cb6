// What the pendulum MPC examples share: their one integer argument, the
// swing-up problem, the closed-loop episode from hanging down and its printout.
// Each example keeps its own solver and options, the part a user copies.
#pragma once

#include <charconv>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>

#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/solvers/cost.hpp>

namespace lookahead::example {

/// argv[1] as an integer of at least `min_value` (`fallback` without one);
/// nullopt, after naming `what` and the value on stderr, when it is not one.
inline std::optional<int> int_argument(int argc, char** argv, std::string_view program,
                                       std::string_view what, int fallback, int min_value) {
  if (argc < 2) return fallback;
  const std::string_view arg = argv[1];
  int value = 0;
  const auto [end, ec] = std::from_chars(arg.data(), arg.data() + arg.size(), value);
  if (ec != std::errc() || end != arg.data() + arg.size() || value < min_value) {
    std::cerr << program << ": " << what << " '" << arg << "' is not an integer >= " << min_value
              << "\n";
    return std::nullopt;
  }
  return value;
}

/// Pendulum-v1 swing-up over `horizon` steps with `model` inside: the cost
/// theta^2 + 0.1 thetadot^2 + 0.001 u^2 (exactly minus Gym's reward) and the
/// torque box [-2, 2].
inline ShootingProblem swingup_problem(std::shared_ptr<const DiscreteDynamics> model, int horizon) {
  return ShootingProblem(std::move(model), std::make_shared<QuadraticCost>(pendulum_swingup_cost()),
                         /*terminal=*/nullptr, horizon, Vec::Constant(1, -2.0),
                         Vec::Constant(1, 2.0));
}

/// The same with the plant's own step inside the controller: no model mismatch.
inline ShootingProblem swingup_problem(int horizon) {
  return swingup_problem(std::make_shared<GymPendulumDynamics>(), horizon);
}

/// 200 steps of MPC on a fresh Pendulum-v1 plant started hanging down, at rest.
inline EpisodeMetrics swing_up(const ShootingProblem& problem,
                               std::unique_ptr<TrajectorySolver> solver) {
  MpcController controller(problem, std::move(solver));
  TimeLimit plant(std::make_unique<PendulumEnv>(), 200);
  plant.reset(0);
  plant.set_state(Vec{{std::numbers::pi, 0.0}});
  return episode_metrics(run_closed_loop(plant, controller, 200));
}

/// Prints the total reward, median solve time and swing-up step; the exit
/// code: 0 when the pendulum ends held upright, 1 when it does not.
inline int print_result(const std::string& label, int horizon, const EpisodeMetrics& m) {
  std::cout << label << ", T = " << horizon << ": total reward " << m.total_reward
            << ", median solve " << m.step_us_median << " us per step\n";
  if (!m.held_upright) {
    std::cout << "never swung up and held (final angle " << m.final_angle << " rad)\n";
    return 1;
  }
  std::cout << "swing-up at step " << m.swing_up_step << "\n";
  return 0;
}

}  // namespace lookahead::example
