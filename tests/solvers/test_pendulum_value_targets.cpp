// pendulum_value_grid and pendulum_value_targets: the grid's order and
// bounds, the remaining costs along a solved trajectory against sums of its
// stages, starts without a solution, the thread count, and bad inputs; the
// grid DP (Bellman's equation at its nodes, thread count, the optimum), the
// upright LQR samples and the terminal-value recipe.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/random.hpp>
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

BOOST_AUTO_TEST_CASE(the_grid_dp_satisfies_bellman_at_its_nodes) {
  PendulumDpOptions o;
  o.angles = 64;
  o.speeds = 41;
  o.torques = 5;
  const PendulumDpValue dp = pendulum_dp_value(o);
  BOOST_TEST(dp.converged);
  BOOST_TEST(dp.sweeps < o.max_sweeps);
  BOOST_REQUIRE_EQUAL(dp.values.size(), 64u * 41u);
  // Upright at rest is node (32, 20): it costs nothing and keeps itself.
  BOOST_TEST((dp.node(32, 20) == Vec::Zero(2)));
  BOOST_TEST(dp.values[32 * 41 + 20] == 0.0);
  const GymPendulumDynamics f;
  const QuadraticCost cost = pendulum_swingup_cost();
  for (int i = 0; i < 64; i += 7)
    for (int j = 0; j < 41; j += 5) {
      const Vec x = dp.node(i, j);
      const double v = dp.values[static_cast<std::size_t>(i) * 41 + j];
      BOOST_TEST(v >= 0.0);
      BOOST_TEST(std::abs(dp.value(x) - v) < 1e-9 * (1 + v), "a node's interpolation is its value");
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 5; ++k) {
        const Vec u = Vec::Constant(1, -2.0 + k);
        best = std::min(best, cost.value(0, x, u) + dp.value(f.step(x, u)));
      }
      BOOST_TEST(std::abs(best - v) <= 1e-4, "node (" << i << ", " << j << ")");
    }
  // Angles are periodic.
  BOOST_TEST(dp.value(Vec{{1.0, 2.0}}) == dp.value(Vec{{1.0 + 2 * std::numbers::pi, 2.0}}),
             boost::test_tools::tolerance(1e-9));
  o.threads = 3;
  BOOST_TEST(pendulum_dp_value(o).values == dp.values, boost::test_tools::per_element());
  const std::vector<ValueSample> samples = pendulum_dp_value_targets(dp);
  BOOST_REQUIRE_EQUAL(samples.size(), dp.values.size());
  BOOST_TEST((samples[41 * 5 + 3].x == dp.node(5, 3)));
  BOOST_TEST(samples[41 * 5 + 3].value == dp.values[41 * 5 + 3]);
}

BOOST_AUTO_TEST_CASE(the_grid_dp_finds_the_optimum_hanging_down) {
  // Cubic interpolation keeps the cliffs: on 256 x 161 nodes V(pi, 0) is
  // within 0.3 of the 295.30 that long-horizon solves find; bilinear
  // interpolation smears them and lands 10 above it.
  PendulumDpOptions o;
  o.angles = 256;
  o.speeds = 161;
  o.torques = 5;
  o.threads = 2;
  const double cubic = pendulum_dp_value(o).value(Vec{{std::numbers::pi, 0.0}});
  o.cubic = false;
  const double linear = pendulum_dp_value(o).value(Vec{{std::numbers::pi, 0.0}});
  BOOST_TEST_MESSAGE("V(pi, 0): cubic " << cubic << ", bilinear " << linear);
  BOOST_TEST(std::abs(cubic - 295.30) < 0.3);
  BOOST_TEST(linear > 300.0);
}

BOOST_AUTO_TEST_CASE(upright_samples_are_lqr_costs_inside_the_box) {
  const std::vector<ValueSample> up = pendulum_upright_targets(11, 0.4, 1.5, 200, 7.0);
  BOOST_REQUIRE(up.size() > 10u);
  BOOST_TEST(up.size() < 121u);  // the far corners saturate the torque
  const GymPendulumDynamics f;
  const QuadraticCost cost = pendulum_swingup_cost();
  bool origin = false;
  for (const ValueSample& s : up) {
    BOOST_TEST(s.weight == 7.0);
    BOOST_TEST(s.value >= 0.0);
    BOOST_TEST(s.value >= cost.value(0, s.x, Vec::Zero(1)) - 1e-12);  // at least the first stage
    if (s.x.norm() < 1e-12) {
      origin = true;
      BOOST_TEST(s.value == 0.0);
    }
    // The law is symmetric: -x is a sample with the same cost.
    bool mirrored = false;
    for (const ValueSample& t : up)
      if ((t.x + s.x).norm() < 1e-12) mirrored = std::abs(t.value - s.value) < 1e-9 * (1 + s.value);
    BOOST_TEST(mirrored);
  }
  BOOST_TEST(origin);
  // Near the top the LQR cost is far below what any swing costs.
  for (const ValueSample& s : up) BOOST_TEST(s.value < 10.0);
}

BOOST_AUTO_TEST_CASE(the_terminal_value_recipe_and_its_bad_inputs) {
  PendulumTerminalValueOptions o;
  o.dp.angles = 64;
  o.dp.speeds = 41;
  o.basis.theta_cells = 16;
  o.basis.speed_cells = 12;
  ValueFitReport report;
  PendulumDpValue dp;
  const PeriodicValueFunction v = fit_pendulum_terminal_value(o, &report, &dp);
  BOOST_TEST(v.dynamics_tag() == pendulum_dynamics_tag());
  BOOST_TEST(
      report.samples ==
      static_cast<int>(dp.values.size() + pendulum_upright_targets(25, 0.4, 1.5, 200, 1).size()));
  BOOST_TEST(v.value(Vec::Zero(2)) < 1.0);
  BOOST_TEST(v.value(Vec{{std::numbers::pi, 0.0}}) > 200.0);
  o.dp.max_sweeps = 3;
  BOOST_TEST(contains(error_of([&] { fit_pendulum_terminal_value(o); }), "did not converge in 3"));
  o = PendulumTerminalValueOptions{};
  o.upright_weight = -1;
  BOOST_TEST(contains(error_of([&] { fit_pendulum_terminal_value(o); }), "upright_weight = -1"));
  PendulumDpOptions d;
  d.angles = 4;
  BOOST_TEST(contains(error_of([&] { pendulum_dp_value(d); }), "angles = 4"));
  d = PendulumDpOptions{};
  d.torques = 1;
  BOOST_TEST(contains(error_of([&] { pendulum_dp_value(d); }), "torques = 1"));
  d = PendulumDpOptions{};
  d.tolerance = 0;
  BOOST_TEST(contains(error_of([&] { pendulum_dp_value(d); }), "tolerance = 0"));
  BOOST_TEST(contains(error_of([] { pendulum_upright_targets(1); }), "n = 1"));
  BOOST_TEST(
      contains(error_of([] { pendulum_upright_targets(5, 0.4, 1.5, 200, 0.0); }), "weight = 0"));
  PendulumDpValue empty;
  BOOST_TEST(contains(error_of([&] { empty.value(Vec::Zero(2)); }), "values for"));
}

BOOST_AUTO_TEST_CASE(the_grid_value_is_the_dp_itself) {
  // With a Grid basis nothing is fitted: the value is the DP's interpolant,
  // equal to PendulumDpValue::value everywhere, not only at the nodes.
  PendulumTerminalValueOptions o;
  o.dp.angles = 64;
  o.dp.speeds = 41;
  o.basis.kind = ValueBasisKind::Grid;
  ValueFitReport report;
  PendulumDpValue dp;
  const PeriodicValueFunction v = fit_pendulum_terminal_value(o, &report, &dp);
  BOOST_TEST(v.basis().theta_cells == 64);
  BOOST_TEST(v.basis().speed_cells == 40);
  BOOST_TEST(v.basis().speed_scale == 8.0);
  BOOST_TEST(report.samples == 64 * 41);
  BOOST_TEST(report.train_rmse < 1e-9);
  Rng rng(11);
  for (int k = 0; k < 200; ++k) {
    const Vec x{{rng.uniform(-4.0, 4.0), rng.uniform(-9.0, 9.0)}};
    BOOST_TEST(std::abs(v.value(x) - dp.value(x)) < 1e-9 * (1 + dp.value(x)));
  }
}

BOOST_AUTO_TEST_SUITE_END()
