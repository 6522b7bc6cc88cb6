// MPC on BoxIlqr's fixed-size kernel: the homework's closed loops give the
// dynamic kernel's actions and rewards to the last bit, and after warm-up a
// control tick (shift, solve, first control) makes no heap allocation.
// Counted by interposing malloc, so that check is skipped under the
// sanitizers, which own malloc.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstddef>
#include <memory>
#include <numbers>

#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>

#include "../malloc_counter.hpp"

using namespace lookahead;

namespace {

ShootingProblem pendulum_problem(int horizon) {
  return ShootingProblem(std::make_shared<GymPendulumDynamics>(),
                         std::make_shared<QuadraticCost>(pendulum_swingup_cost()), nullptr, horizon,
                         Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
}

// The homework's iLQR: lqr_iter = 5, eps = 1e-2.
std::unique_ptr<BoxIlqr> homework_ilqr(bool fixed) {
  BoxIlqrOptions o;
  o.lqr_iter = 5;
  o.eps = 1e-2;
  o.fixed_size = fixed;
  return std::make_unique<BoxIlqr>(o);
}

ClosedLoopResult swing_up(int horizon, bool fixed) {
  TimeLimit env(std::make_unique<PendulumEnv>(), 200);
  env.reset(0);
  env.set_state(Vec{{std::numbers::pi, 0.0}});
  MpcController ctl(pendulum_problem(horizon), homework_ilqr(fixed));
  return run_closed_loop(env, ctl, 200);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(mpc_fixed_size)

BOOST_AUTO_TEST_CASE(closed_loops_are_bit_identical_to_the_dynamic_kernel) {
  for (int horizon : {10, 30}) {
    const ClosedLoopResult a = swing_up(horizon, true), b = swing_up(horizon, false);
    BOOST_TEST_REQUIRE(a.steps == b.steps);
    // Bit for bit in the portable build; with FMA (LOOKAHEAD_NATIVE) Eigen's
    // dynamic-size products fuse multiply-adds the fixed kernel's do not.
#if defined(__FMA__)
    const double tolerance = 1e-9;
#else
    const double tolerance = 0.0;
#endif
    BOOST_TEST(std::fabs(a.total_reward - b.total_reward) <= tolerance * std::fabs(b.total_reward));
    int differences = 0;
    for (int k = 0; k < a.steps; ++k) {
      differences += std::fabs(a.actions[k](0) - b.actions[k](0)) > tolerance;
      differences += a.iterations[k] != b.iterations[k];
    }
    BOOST_TEST(differences == 0);
    BOOST_TEST_MESSAGE("T = " << horizon << ": total reward " << a.total_reward);
  }
}

BOOST_AUTO_TEST_CASE(a_control_tick_does_not_allocate) {
#if LOOKAHEAD_COUNT_MALLOC
  for (int horizon : {10, 30}) {
    MpcController ctl(pendulum_problem(horizon), homework_ilqr(true));
    const GymPendulumDynamics plant;
    Vec x{{std::numbers::pi, 0.0}}, next(2), u(1);
    // Warm-up: the first ticks size the workspace, the result and its log.
    for (int k = 0; k < 20; ++k) {
      ctl.act(x, u);
      plant.step_into(x, u, next);
      std::swap(x, next);
    }
    const std::size_t before = g_mallocs;
    int iterations = 0;
    for (int k = 0; k < 180; ++k) {
      ctl.act(x, u);
      iterations += ctl.last_result().iterations;
      plant.step_into(x, u, next);
      std::swap(x, next);
    }
    const std::size_t allocations = g_mallocs - before;
    BOOST_TEST_MESSAGE("T = " << horizon << ": mallocs in 180 ticks (" << iterations
                              << " iLQR iterations): " << allocations);
    BOOST_TEST(allocations == 0u);
    BOOST_TEST(ctl.failures() == 0);
  }
  // The counter works: the dynamic kernel re-sizes its workspace every solve.
  MpcController dynamic(pendulum_problem(10), homework_ilqr(false));
  Vec x{{std::numbers::pi, 0.0}}, u(1);
  dynamic.act(x, u);
  const std::size_t probe = g_mallocs;
  dynamic.act(x, u);
  BOOST_TEST(g_mallocs > probe);
#else
  BOOST_TEST_MESSAGE("malloc counting skipped under the sanitizers");
  BOOST_TEST(LOOKAHEAD_COUNT_MALLOC == 0);
#endif
}

BOOST_AUTO_TEST_SUITE_END()
