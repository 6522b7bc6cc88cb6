// pendulum_value_grid and pendulum_value_targets: the grid's order and
// bounds, the remaining costs along a solved trajectory against sums of its
// stages, starts without a solution, the thread count, and bad inputs.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/pendulum_value_targets.hpp>

#include "../test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;

namespace {

// A stand-in for a solver: the swing-up cost of a fixed torque held for
// `horizon` steps, so every remaining cost is a plain sum of stages.
SolveResult constant_torque(const Vec& x0, int horizon, double torque) {
  const GymPendulumDynamics f;
  const QuadraticCost cost = pendulum_swingup_cost();
  SolveResult r;
  r.trajectory.x.push_back(x0);
  for (int k = 0; k < horizon; ++k) {
    r.trajectory.u.push_back(Vec::Constant(1, torque));
    r.cost += cost.value(k, r.trajectory.x.back(), r.trajectory.u.back());
    r.trajectory.x.push_back(f.step(r.trajectory.x.back(), r.trajectory.u.back()));
  }
  return r;
}

// The stages from step k to the end of r's trajectory.
double stages_from(const SolveResult& r, int k) {
  const QuadraticCost cost = pendulum_swingup_cost();
  double sum = 0.0;
  for (std::size_t i = static_cast<std::size_t>(k); i < r.trajectory.u.size(); ++i)
    sum += cost.value(static_cast<int>(i), r.trajectory.x[i], r.trajectory.u[i]);
  return sum;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(pendulum_value_targets_suite)

BOOST_AUTO_TEST_CASE(the_grid_is_angle_major_over_the_whole_box) {
  const std::vector<Vec> g = pendulum_value_grid(4, 3);
  BOOST_REQUIRE_EQUAL(g.size(), 12u);
  BOOST_TEST(g[0](0) == -std::numbers::pi);
  BOOST_TEST(g[0](1) == -8.0);
  BOOST_TEST(g[1](1) == 0.0);
  BOOST_TEST(g[2](1) == 8.0);
  BOOST_TEST(g[3](0) == -std::numbers::pi / 2, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(g.back()(0) == std::numbers::pi / 2, boost::test_tools::tolerance(1e-15));
  for (const Vec& x : pendulum_value_grid(5, 1)) BOOST_TEST(x(1) == 0.0);
  BOOST_TEST(contains(error_of([] { pendulum_value_grid(0, 3); }), "pendulum_value_grid"));
  BOOST_CHECK_THROW(pendulum_value_grid(3, 0), Error);
}

BOOST_AUTO_TEST_CASE(tails_carry_the_cost_still_to_pay) {
  const int horizon = 21;
  const std::vector<Vec> starts{Vec{{std::numbers::pi, 0.0}}, Vec{{0.5, -1.0}}};
  const PendulumStartSolve solve = [&](const Vec& x0) { return constant_torque(x0, horizon, 1.0); };
  // Tails at steps 5 and 10 (up to half the horizon, 10).
  const std::vector<ValueSample> s = pendulum_value_targets(starts, horizon, 5, 1, solve);
  BOOST_REQUIRE_EQUAL(s.size(), 6u);
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const SolveResult r = solve(starts[i]);
    const ValueSample* at = &s[3 * i];
    BOOST_TEST((at[0].x == starts[i]));
    BOOST_TEST(at[0].value == r.cost);
    for (int j = 1; j <= 2; ++j) {
      BOOST_TEST((at[j].x == r.trajectory.x[static_cast<std::size_t>(5 * j)]));
      BOOST_TEST(at[j].value == stages_from(r, 5 * j), boost::test_tools::tolerance(1e-12));
      BOOST_TEST(at[j].value < at[j - 1].value);
    }
  }
  // No tails: the starts only.
  BOOST_TEST(pendulum_value_targets(starts, horizon, 0, 1, solve).size() == 2u);
}

BOOST_AUTO_TEST_CASE(starts_without_a_solution_give_no_sample) {
  const std::vector<Vec> starts = pendulum_value_grid(3, 2);
  const PendulumStartSolve solve = [](const Vec& x0) {
    SolveResult r = constant_torque(x0, 10, 0.0);
    if (x0(1) > 0) r.cost = std::numeric_limits<double>::infinity();
    return r;
  };
  const std::vector<ValueSample> s = pendulum_value_targets(starts, 10, 5, 1, solve);
  BOOST_REQUIRE_EQUAL(s.size(), 3u * 2u);
  for (const ValueSample& x : s) BOOST_TEST(std::isfinite(x.value));
}

BOOST_AUTO_TEST_CASE(the_thread_count_does_not_change_the_samples) {
  const std::vector<Vec> starts = pendulum_value_grid(5, 3);
  const PendulumStartSolve solve = [](const Vec& x0) { return constant_torque(x0, 12, -0.5); };
  const std::vector<ValueSample> one = pendulum_value_targets(starts, 12, 3, 1, solve);
  const std::vector<ValueSample> three = pendulum_value_targets(starts, 12, 3, 3, solve);
  BOOST_REQUIRE_EQUAL(one.size(), three.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    BOOST_TEST((one[i].x == three[i].x));
    BOOST_TEST(one[i].value == three[i].value);
  }
}

BOOST_AUTO_TEST_CASE(bad_inputs_are_errors_naming_them) {
  const std::vector<Vec> starts{Vec{{0.0, 0.0}}};
  const PendulumStartSolve solve = [](const Vec& x0) { return constant_torque(x0, 10, 0.0); };
  BOOST_TEST(
      contains(error_of([&] { pendulum_value_targets(starts, 0, 5, 1, solve); }), "horizon = 0"));
  BOOST_TEST(contains(error_of([&] { pendulum_value_targets(starts, 10, -1, 1, solve); }),
                      "tail_stride = -1"));
  BOOST_TEST(
      contains(error_of([&] { pendulum_value_targets(starts, 10, 5, 0, solve); }), "threads = 0"));
  BOOST_TEST(contains(error_of([&] { pendulum_value_targets(starts, 10, 5, 1, {}); }),
                      "no solve function"));
  // A trajectory of the wrong length.
  BOOST_TEST(
      contains(error_of([&] { pendulum_value_targets(starts, 12, 5, 1, solve); }), "expected 12"));
}

BOOST_AUTO_TEST_SUITE_END()
