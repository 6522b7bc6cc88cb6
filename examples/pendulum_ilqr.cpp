// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on box-constrained iLQR (BoxIlqr): the homework's setting, T = 10,
// lqr_iter = 5, eps = 1e-2, which reproduces mpc.pytorch's total reward -412.30.
//
//   pendulum_ilqr [HORIZON]   (default 10)
//
// Prints the total reward, the swing-up step and the median solve time per
// control step; exits 1 when the pendulum is not held upright at the end.
#include <charconv>
#include <iostream>
#include <memory>
#include <numbers>
#include <string_view>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>

int main(int argc, char** argv) {
  using namespace lookahead;
  int horizon = 10;
  if (argc > 1) {
    const std::string_view arg = argv[1];
    const auto [end, ec] = std::from_chars(arg.data(), arg.data() + arg.size(), horizon);
    if (ec != std::errc() || end != arg.data() + arg.size() || horizon < 1) {
      std::cerr << "pendulum_ilqr: horizon '" << arg << "' is not a positive integer\n";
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

    BoxIlqrOptions options;
    options.lqr_iter = 5;              // iterations per control step (the per-tick budget)
    options.eps = 1e-2;                // converged when no control moves more than this
    options.linesearch_decay = 0.2;    // step length factor after a rejected step
    options.max_linesearch_iter = 10;  // step lengths tried per iteration
    MpcController controller(problem, std::make_unique<BoxIlqr>(options));

    TimeLimit plant(std::make_unique<PendulumEnv>(), 200);
    plant.reset(0);
    plant.set_state(Vec{{std::numbers::pi, 0.0}});  // hanging down, at rest

    const EpisodeMetrics m = episode_metrics(run_closed_loop(plant, controller, 200));
    std::cout << "iLQR MPC, T = " << horizon << ": total reward " << m.total_reward
              << ", median solve " << m.step_us_median << " us per step\n";
    if (!m.held_upright) {
      std::cout << "never swung up and held (final angle " << m.final_angle << " rad)\n";
      return 1;
    }
    std::cout << "swing-up at step " << m.swing_up_step << "\n";
  } catch (const Error& e) {
    std::cerr << "pendulum_ilqr: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
