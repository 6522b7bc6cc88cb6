// Uses the installed lookahead package: a Pendulum-v1 rollout from hanging
// down with a constant torque through the registry and the TimeLimit wrapper,
// then the same swing-up under box-constrained iLQR MPC.
#include <iostream>
#include <memory>
#include <numbers>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>

int main() {
  using namespace lookahead;
  try {
    auto env = make_environment(EnvSpec{.name = "pendulum"});
    env->reset(0);
    env->set_state(Vec{{std::numbers::pi, 0.0}});
    double total = 0.0;
    int steps = 0;
    for (;;) {
      const Step s = env->step(Vec::Constant(1, 1.0));
      total += s.reward;
      ++steps;
      if (s.terminated || s.truncated) break;
    }
    std::cout << "downstream: " << env->name() << " " << steps << " steps, total reward " << total
              << "\n";

    const ShootingProblem problem(std::make_shared<GymPendulumDynamics>(),
                                  std::make_shared<QuadraticCost>(pendulum_swingup_cost()), nullptr,
                                  10, Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
    MpcController mpc(problem, std::make_unique<BoxIlqr>());
    env->reset(0);
    env->set_state(Vec{{std::numbers::pi, 0.0}});
    const ClosedLoopResult r = run_closed_loop(*env, mpc, 200);
    std::cout << "downstream: iLQR MPC total reward " << r.total_reward << "\n";
    return steps == 200 && r.total_reward > -413.0 ? 0 : 1;
  } catch (const Error& e) {
    std::cerr << "downstream: " << e.what() << "\n";
    return 2;
  }
}
