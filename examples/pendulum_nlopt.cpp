// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on NLopt (NloptShooting): L-BFGS over the 20 controls with the
// problem's exact adjoint gradient and the torque box as bounds.
//
//   pendulum_nlopt [HORIZON]   (default 20)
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
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/nlopt_shooting.hpp>

int main(int argc, char** argv) {
  using namespace lookahead;
  int horizon = 20;
  if (argc > 1) {
    const std::string_view arg = argv[1];
    const auto [end, ec] = std::from_chars(arg.data(), arg.data() + arg.size(), horizon);
    if (ec != std::errc() || end != arg.data() + arg.size() || horizon < 1) {
      std::cerr << "pendulum_nlopt: horizon '" << arg << "' is not a positive integer\n";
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

    NloptShootingOptions options;
    // The algorithm is chosen by name: derivative-free "LN_BOBYQA", "LN_COBYLA",
    // "LN_SBPLX", gradient-based "LD_SLSQP", "LD_MMA", ... work too
    // (nlopt_algorithm_names() lists them all; LN_BOBYQA with the same 50
    // evaluations also swings up, total reward -379.8 at about 190 us per step).
    options.algorithm = "LD_LBFGS";
    options.max_evaluations = 50;  // cost (+ gradient) evaluations per control step
    options.xtol_rel = 1e-8;       // stop when the controls change less than this, relative
    options.ftol_rel = 1e-12;      // stop when the cost changes less than this, relative
    MpcController controller(problem, std::make_unique<NloptShooting>(options));

    TimeLimit plant(std::make_unique<PendulumEnv>(), 200);
    plant.reset(0);
    plant.set_state(Vec{{std::numbers::pi, 0.0}});  // hanging down, at rest

    const EpisodeMetrics m = episode_metrics(run_closed_loop(plant, controller, 200));
    std::cout << "NLopt LD_LBFGS MPC, T = " << horizon << ": total reward " << m.total_reward
              << ", median solve " << m.step_us_median << " us per step\n";
    if (!m.held_upright) {
      std::cout << "never swung up and held (final angle " << m.final_angle << " rad)\n";
      return 1;
    }
    std::cout << "swing-up at step " << m.swing_up_step << "\n";
  } catch (const Error& e) {
    std::cerr << "pendulum_nlopt: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
