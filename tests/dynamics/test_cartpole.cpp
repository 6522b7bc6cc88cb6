// CartPole-v1 against Gymnasium's recorded trajectories, and its Jacobians.
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>

#include <cmath>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/error.hpp>

#include "../test_support.hpp"

namespace bdata = boost::unit_test::data;
using namespace lookahead;

namespace {

const char* const kCartPoleFiles[] = {"cartpole_1_all_right.csv", "cartpole_2_alternate.csv",
                                      "cartpole_3_x_limit.csv", "cartpole_4_truncation_500.csv",
                                      "cartpole_5_start_outside_threshold.csv"};

Vec state_of(const std::vector<double>& row) {
  Vec x(4);
  x << row[1], row[2], row[3], row[4];
  return x;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(cartpole)

// Teacher forcing: from each recorded state, one step reproduces the next row exactly.
BOOST_DATA_TEST_CASE(per_step_bit_exact, bdata::make(kCartPoleFiles), file) {
  const CsvTable t = test::reference_table(file);
  CartPoleEnv env;
  env.reset(0);
  for (std::size_t k = 1; k < t.rows.size(); ++k) {
    env.set_state(state_of(t.rows[k - 1]));
    const Step s = env.step(Vec::Constant(1, t.rows[k][5]));
    BOOST_TEST_CONTEXT(file << " step " << k) {
      for (int i = 0; i < 4; ++i) BOOST_TEST(env.state()(i) == t.rows[k][1 + i]);
      for (int i = 0; i < 4; ++i)
        BOOST_TEST(s.observation(i) == static_cast<double>(static_cast<float>(t.rows[k][1 + i])));
      BOOST_TEST(s.reward == t.rows[k][6]);
      BOOST_TEST(s.terminated == (t.rows[k][7] == 1.0));
    }
  }
}

// Open loop through TimeLimit(500): bit-identical arithmetic lets even the
// 500-step unstable run replay to the end (the README warns that 1 ulp grows).
BOOST_DATA_TEST_CASE(full_replay_with_time_limit, bdata::make(kCartPoleFiles), file) {
  const CsvTable t = test::reference_table(file);
  TimeLimit env(std::make_unique<CartPoleEnv>(), 500);
  env.reset(0);
  env.set_state(state_of(t.rows[0]));
  double worst = 0.0;
  for (std::size_t k = 1; k < t.rows.size(); ++k) {
    const Step s = env.step(Vec::Constant(1, t.rows[k][5]));
    for (int i = 0; i < 4; ++i)
      worst = std::max(worst, std::abs(env.state()(i) - t.rows[k][1 + i]));
    BOOST_TEST_CONTEXT(file << " step " << k) {
      BOOST_TEST(s.terminated == (t.rows[k][7] == 1.0));
      BOOST_TEST(s.truncated == (t.rows[k][8] == 1.0));
    }
  }
  BOOST_TEST_MESSAGE(file << ": largest open-loop deviation " << worst);
  BOOST_TEST(worst <= 1e-12);
}

BOOST_AUTO_TEST_CASE(reward_after_termination_is_zero) {
  CartPoleEnv env;
  env.reset(0);
  env.set_state(Vec{{0.0, 0.0, 0.2, 2.0}});
  const Step first = env.step(Vec::Constant(1, 1));
  BOOST_TEST(first.terminated);
  BOOST_TEST(first.reward == 1.0);
  const Step after = env.step(Vec::Constant(1, 1));
  BOOST_TEST(after.terminated);
  BOOST_TEST(after.reward == 0.0);
  BOOST_TEST(*env.steps_beyond_terminated() == 1);
}

BOOST_AUTO_TEST_CASE(reset_is_seeded_and_in_range) {
  CartPoleEnv a, b;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    a.reset(seed);
    b.reset(seed);
    BOOST_TEST(a.state() == b.state());
    BOOST_TEST(a.state().cwiseAbs().maxCoeff() <= 0.05);
  }
  a.reset(1);
  b.reset(2);
  BOOST_TEST(a.state() != b.state());
}

BOOST_AUTO_TEST_CASE(jacobians_match_finite_differences) {
  const CartPoleDynamics f;
  const std::vector<std::pair<Vec, double>> cases = {{Vec{{0.0, 0.0, 0.0, 0.0}}, 10.0},
                                                     {Vec{{0.5, -1.0, 0.15, 1.5}}, -10.0},
                                                     {Vec{{-1.0, 2.0, -2.5, -3.0}}, 3.0},
                                                     {Vec{{0.1, 0.2, 3.1, 0.0}}, 0.0}};
  for (const auto& [x, u] : cases) {
    const JacobianCheck c = check_jacobians(f, x, Vec::Constant(1, u));
    BOOST_TEST(c.ok(1e-8), "scaled error " << c.max_scaled_error);
  }
}

BOOST_AUTO_TEST_CASE(bad_input_is_a_clear_error) {
  CartPoleEnv env;
  BOOST_CHECK_THROW(env.step(Vec::Constant(1, 0)), Error);  // before reset
  env.reset(0);
  for (double a : {2.0, -1.0, 0.5, std::numeric_limits<double>::quiet_NaN()})
    BOOST_CHECK_THROW(env.step(Vec::Constant(1, a)), Error);
  BOOST_CHECK_THROW(env.step(Vec::Zero(2)), Error);
  BOOST_CHECK_THROW(env.set_state(Vec::Zero(3)), Error);
  CartPoleParams p;
  p.tau = -0.02;
  try {
    CartPoleEnv bad(p);
    BOOST_FAIL("negative tau accepted");
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()).find("tau") != std::string::npos);
  }
}

BOOST_AUTO_TEST_SUITE_END()
