// Pendulum-v1 against Gymnasium's recorded trajectories, and its Jacobians.
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <numbers>
#include <set>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>

#include "../test_support.hpp"

namespace bdata = boost::unit_test::data;
using namespace lookahead;

namespace {

const char* const kPendulumFiles[] = {
    "pendulum_a_sin_from_pi.csv",          "pendulum_a_sin_from_pi_float32action.csv",
    "pendulum_b_seed0_uniform.csv",        "pendulum_c_clip_torque.csv",
    "pendulum_d_speed_clip.csv",           "pendulum_d2_start_above_max_speed.csv",
    "pendulum_e_reset_options_seed123.csv"};

Vec state_of(const std::vector<double>& row) {
  Vec x(2);
  x << row[1], row[2];
  return x;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(pendulum)

// Teacher forcing: from each recorded state, one step must give the next row bit for bit.
BOOST_DATA_TEST_CASE(per_step_bit_exact, bdata::make(kPendulumFiles), file) {
  const CsvTable t = test::reference_table(file);
  BOOST_REQUIRE_EQUAL(t.rows.size(), 201u);
  PendulumEnv env;
  env.reset(0);
  for (std::size_t k = 1; k < t.rows.size(); ++k) {
    env.set_state(state_of(t.rows[k - 1]));
    const Step s = env.step(Vec::Constant(1, t.rows[k][3]));
    BOOST_TEST_CONTEXT(file << " step " << k) {
      BOOST_TEST(env.state()(0) == t.rows[k][1]);
      BOOST_TEST(env.state()(1) == t.rows[k][2]);
      BOOST_TEST(s.reward == t.rows[k][4]);
      for (int i = 0; i < 3; ++i) BOOST_TEST(s.observation(i) == t.rows[k][5 + i]);
      BOOST_TEST(!s.terminated);
    }
  }
}

// Open loop: replay all actions from row 0 through TimeLimit(200); within 1e-12 and truncated at
// 200.
BOOST_DATA_TEST_CASE(full_replay_with_time_limit, bdata::make(kPendulumFiles), file) {
  const CsvTable t = test::reference_table(file);
  TimeLimit env(std::make_unique<PendulumEnv>(), 200);
  env.reset(0);
  env.set_state(state_of(t.rows[0]));
  const Vec o0 = env.observation();
  for (int i = 0; i < 3; ++i) BOOST_TEST(o0(i) == t.rows[0][5 + i]);
  double worst = 0.0;
  for (std::size_t k = 1; k < t.rows.size(); ++k) {
    const Step s = env.step(Vec::Constant(1, t.rows[k][3]));
    worst = std::max({worst, std::abs(env.state()(0) - t.rows[k][1]),
                      std::abs(env.state()(1) - t.rows[k][2]), std::abs(s.reward - t.rows[k][4])});
    BOOST_TEST(s.truncated == (k == 200));
    BOOST_TEST(!s.terminated);
  }
  BOOST_TEST_MESSAGE(file << ": largest open-loop deviation " << worst);
  BOOST_TEST(worst <= 1e-12);
}

BOOST_AUTO_TEST_CASE(reward_uses_state_before_speed_clip) {
  // Case d2 of the reference README: -(0.3^2 + 0.1 * 12^2) = -14.49 on the first step.
  PendulumEnv env;
  env.reset(0);
  env.set_state(Vec{{0.3, 12.0}});
  const Step s = env.step(Vec::Zero(1));
  BOOST_TEST(s.reward == -(0.09 + 14.4), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(env.state()(1) == 8.0);
}

BOOST_AUTO_TEST_CASE(angle_normalize_is_floor_mod) {
  BOOST_TEST(angle_normalize(std::numbers::pi) == -std::numbers::pi);
  BOOST_TEST(angle_normalize(-std::numbers::pi) == -std::numbers::pi);
  BOOST_TEST(angle_normalize(0.0) == 0.0);
  BOOST_TEST(angle_normalize(3 * std::numbers::pi / 2) == -std::numbers::pi / 2,
             boost::test_tools::tolerance(1e-15));
  BOOST_TEST(angle_normalize(-7.0) == -7.0 + 2 * std::numbers::pi,
             boost::test_tools::tolerance(1e-15));
}

BOOST_AUTO_TEST_CASE(reset_is_seeded_and_in_range) {
  PendulumEnv a, b;
  std::set<double> distinct;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    a.reset(seed);
    b.reset(seed);
    BOOST_TEST(a.state() == b.state());
    BOOST_TEST(std::abs(a.state()(0)) <= std::numbers::pi);
    BOOST_TEST(std::abs(a.state()(1)) <= 1.0);
    distinct.insert(a.state()(0));
  }
  BOOST_TEST(distinct.size() == 500u);
  // Reset options narrow the draw, as Gymnasium's x_init / y_init do.
  a.reset(7, PendulumResetBounds{0.1, 0.01});
  BOOST_TEST(std::abs(a.state()(0)) <= 0.1);
  BOOST_TEST(std::abs(a.state()(1)) <= 0.01);
}

BOOST_AUTO_TEST_CASE(clone_continues_identically) {
  PendulumEnv env;
  env.reset(3);
  for (int k = 0; k < 10; ++k) env.step(Vec::Constant(1, 1.5));
  auto copy = env.clone();
  for (int k = 0; k < 50; ++k) {
    const Vec u = Vec::Constant(1, std::sin(0.2 * k) * 2.5);
    const Step a = env.step(u);
    const Step b = copy->step(u);
    BOOST_TEST(a.reward == b.reward);
    BOOST_TEST(env.state() == copy->state());
  }
}

BOOST_AUTO_TEST_CASE(jacobians_match_finite_differences) {
  const GymPendulumDynamics f;
  // Interior points, a clipped torque, and points where the speed clips.
  const std::vector<std::pair<Vec, double>> cases = {{Vec{{std::numbers::pi, 0.0}}, 0.5},
                                                     {Vec{{0.3, -1.2}}, -1.9},
                                                     {Vec{{-2.0, 4.0}}, 1.0},
                                                     {Vec{{1.0, 0.5}}, 3.0},
                                                     {Vec{{0.5, 7.99}}, 2.0 - 1e-3},
                                                     {Vec{{0.0, 7.9}}, 1.9},
                                                     {Vec{{-0.7, -7.95}}, -1.5}};
  for (const auto& [x, u] : cases) {
    const JacobianCheck c = check_jacobians(f, x, Vec::Constant(1, u));
    BOOST_TEST_CONTEXT("x = (" << x(0) << ", " << x(1) << "), u = " << u) {
      BOOST_TEST(c.ok(1e-7), "scaled error " << c.max_scaled_error);
    }
  }
  // Through a clipped torque the control has no effect.
  Mat Fx, Fu;
  f.jacobians(Vec{{0.2, 0.1}}, Vec::Constant(1, 5.0), Fx, Fu);
  BOOST_TEST(Fu.norm() == 0.0);
  // At the speed clip the speed no longer depends on anything.
  f.jacobians(Vec{{1.0, 7.9}}, Vec::Constant(1, 2.0), Fx, Fu);
  BOOST_TEST(Fx(1, 0) == 0.0);
  BOOST_TEST(Fx(1, 1) == 0.0);
  BOOST_TEST(Fx(0, 0) == 1.0);
}

BOOST_AUTO_TEST_CASE(bad_input_is_a_clear_error) {
  PendulumEnv env;
  BOOST_CHECK_THROW(env.step(Vec::Zero(1)), Error);  // before reset
  env.reset(0);
  auto message_of = [&](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string nan_msg =
      message_of([&] { env.step(Vec::Constant(1, std::numeric_limits<double>::quiet_NaN())); });
  BOOST_TEST(nan_msg.find("not finite") != std::string::npos, nan_msg);
  const std::string size_msg = message_of([&] { env.step(Vec::Zero(2)); });
  BOOST_TEST(size_msg.find("2 entries") != std::string::npos, size_msg);
  BOOST_CHECK_THROW(env.set_state(Vec::Zero(3)), Error);
  BOOST_CHECK_THROW(env.set_state(Vec{{0.0, std::numeric_limits<double>::infinity()}}), Error);
  PendulumParams bad;
  bad.dt = 0.0;
  const std::string dt_msg = message_of([&] { PendulumEnv e(bad); });
  BOOST_TEST(dt_msg.find("dt = 0") != std::string::npos, dt_msg);
  const GymPendulumDynamics f;
  BOOST_CHECK_THROW(f.step(Vec::Zero(2), Vec::Zero(2)), Error);
}

BOOST_AUTO_TEST_SUITE_END()
