// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on the cross-entropy method (Cem): sampling only, no derivatives,
// so the same code plans with a learned or non-smooth model.
//
//   pendulum_cem [HORIZON]   (default 20)
//
// Prints the total reward, the swing-up step and the median solve time per
// control step; exits 1 when the pendulum is not held upright at the end.
#include <charconv>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string_view>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/sampling.hpp>

int main(int argc, char** argv) {
  using namespace lookahead;
  int horizon = 20;
  if (argc > 1) {
    const std::string_view arg = argv[1];
    const auto [end, ec] = std::from_chars(arg.data(), arg.data() + arg.size(), horizon);
    if (ec != std::errc() || end != arg.data() + arg.size() || horizon < 1) {
      std::cerr << "pendulum_cem: horizon '" << arg << "' is not a positive integer\n";
      return 2;
    }
  }
  try {
    // The model inside the controller is the plant's own step: no model mismatch.
    const auto model = std::make_shared<GymPendulumDynamics>();
    // theta^2 + 0.1 thetadot^2 + 0.001 u^2: exactly minus Pendulum-v1's reward.
    const auto cost = std::make_shared<QuadraticCost>(pendulum_swingup_cost());
    const ShootingProblem problem(model, cost, /*terminal=*/nullptr, horizon,
                                  Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));

    CemOptions options;               // the defaults, written out
    options.iterations = 5;           // Gaussian refits per control step
    options.samples = 500;            // control sequences drawn per iteration
    options.elite_fraction = 0.1;     // best 10% refit the Gaussian
    options.smoothing = 0.1;          // new = 0.1 old + 0.9 elite statistics
    options.init_std = std::nullopt;  // unset: half the box width (2 N m here)
    options.min_std = 1e-3;           // floor so the search never collapses
    options.seed = 0;                 // same seed, same numbers
    options.threads = 1;              // rollout threads; results do not depend on it
    MpcController controller(problem, std::make_unique<Cem>(options));

    TimeLimit plant(std::make_unique<PendulumEnv>(), 200);
    plant.reset(0);
    plant.set_state(Vec{{std::numbers::pi, 0.0}});  // hanging down, at rest

    const EpisodeMetrics m = episode_metrics(run_closed_loop(plant, controller, 200));
    std::cout << "CEM MPC, T = " << horizon << ": total reward " << m.total_reward
              << ", median solve " << m.step_us_median << " us per step\n";
    if (!m.held_upright) {
      std::cout << "never swung up and held (final angle " << m.final_angle << " rad)\n";
      return 1;
    }
    std::cout << "swing-up at step " << m.swing_up_step << "\n";
  } catch (const Error& e) {
    std::cerr << "pendulum_cem: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
