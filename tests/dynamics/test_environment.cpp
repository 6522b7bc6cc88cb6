// The Environment face: action spaces, the TimeLimit wrapper, the registry, Rng.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <functional>
#include <limits>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/dynamics_environment.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/dynamics/registry.hpp>

#include "../test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;

namespace {}  // namespace

BOOST_AUTO_TEST_SUITE(environment)

BOOST_AUTO_TEST_CASE(action_space_validation) {
  const ActionSpace d = ActionSpace::discrete(3);
  BOOST_TEST(d.describe() == "Discrete(3)");
  d.validate(Vec::Constant(1, 2.0), "test");
  BOOST_TEST(contains(error_of([&] { d.validate(Vec::Constant(1, 3.0), "test"); }), "[0, 3)"));
  BOOST_TEST(contains(error_of([&] { d.validate(Vec::Constant(1, 0.5), "test"); }), "integer"));
  BOOST_TEST(contains(error_of([&] { d.validate(Vec::Zero(2), "test"); }), "2 entries"));
  const ActionSpace b = ActionSpace::box(Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
  BOOST_TEST(b.describe() == "Box([-2], [2])");
  b.validate(Vec::Constant(1, 5.0), "test");  // out of range is clipped by the env, not an error
  BOOST_TEST(contains(
      error_of([&] { b.validate(Vec::Constant(1, std::numeric_limits<double>::infinity()), "t"); }),
      "not finite"));
  BOOST_CHECK_THROW(ActionSpace::discrete(0), Error);
  BOOST_CHECK_THROW(ActionSpace::box(Vec::Constant(1, 1.0), Vec::Constant(1, 0.0)), Error);
}

BOOST_AUTO_TEST_CASE(time_limit_truncates_separately_from_termination) {
  TimeLimit env(std::make_unique<CartPoleEnv>(), 5);
  env.reset(0);
  for (int k = 1; k <= 5; ++k) {
    const Step s = env.step(Vec::Constant(1, k % 2));
    BOOST_TEST(s.truncated == (k == 5));
    BOOST_TEST(!s.terminated);
    BOOST_TEST(env.elapsed_steps() == k);
  }
  // A clone carries the step count; reset clears it.
  env.reset(1);
  env.step(Vec::Constant(1, 0));
  auto copy = env.clone();
  BOOST_TEST(copy->elapsed_steps() == 1);
  for (int k = 0; k < 3; ++k) BOOST_TEST(!copy->step(Vec::Constant(1, k % 2)).truncated);
  BOOST_TEST(copy->step(Vec::Constant(1, 1)).truncated);
  BOOST_CHECK_THROW(TimeLimit(std::make_unique<CartPoleEnv>(), 0), Error);
}

BOOST_AUTO_TEST_CASE(registry_builds_worlds_with_registered_limits) {
  for (const auto& name : environment_names()) {
    EnvSpec spec;
    spec.name = name;
    auto env = make_environment(spec);
    auto* limited = dynamic_cast<TimeLimit*>(env.get());
    BOOST_REQUIRE(limited);
    BOOST_TEST(limited->max_steps() == registered_time_limit(name));
  }
  BOOST_TEST(registered_time_limit("frozenlake") == 100);
  BOOST_TEST(registered_time_limit("frozenlake8x8") == 200);
  BOOST_TEST(registered_time_limit("cartpole-v0") == 200);
  EnvSpec spec;
  spec.name = "frozenlake";
  spec.map = "8x8";
  auto lake = make_environment(spec);
  BOOST_TEST(dynamic_cast<TimeLimit&>(*lake).max_steps() == 100);  // FrozenLake-v1 even on 8x8
  spec.time_limit = 0;
  BOOST_TEST(dynamic_cast<TimeLimit*>(make_environment(spec).get()) == nullptr);
  EnvSpec pend;
  pend.params = {{"g", 9.81}, {"max_torque", 3.0}};
  auto p = make_environment(pend);
  BOOST_TEST(p->action_space().high(0) == 3.0);
}

BOOST_AUTO_TEST_CASE(one_hot_frozenlake_observations_follow_the_index) {
  EnvSpec spec;
  spec.name = "frozenlake8x8";
  spec.one_hot = true;
  auto env = make_environment(spec);
  BOOST_TEST(env->observation_dim() == 64);
  BOOST_TEST(dynamic_cast<TimeLimit*>(env.get()) != nullptr);  // the limit stays outermost
  const Vec o0 = env->reset(3);
  BOOST_TEST(o0.sum() == 1.0);
  BOOST_TEST(o0(0) == 1.0);  // the start is state 0
  // Non-slippery: right moves to state 1, down from there to state 9.
  Step s = env->step(Vec::Constant(1, 2.0));
  BOOST_TEST(s.observation(1) == 1.0);
  BOOST_TEST(s.observation.sum() == 1.0);
  s = env->step(Vec::Constant(1, 1.0));
  BOOST_TEST(s.observation(9) == 1.0);
  BOOST_TEST(env->state()(0) == 9.0);  // the state is still the index
  auto copy = env->clone();
  BOOST_TEST(copy->observation() == env->observation());
  env->set_state(Vec::Constant(1, 20.0));
  BOOST_TEST(env->observation()(20) == 1.0);

  OneHotObservation wrap(std::make_unique<FrozenLakeEnv>(FrozenLakeMap::named("4x4")), 16);
  BOOST_CHECK_THROW(wrap.encode(Vec::Constant(1, 16.0)), Error);
  BOOST_CHECK_THROW(wrap.encode(Vec::Constant(1, 2.5)), Error);
  BOOST_CHECK_THROW(OneHotObservation(std::make_unique<CartPoleEnv>(), 4), Error);
  EnvSpec cart;
  cart.name = "cartpole";
  cart.one_hot = true;
  BOOST_CHECK_THROW(make_environment(cart), Error);
}

BOOST_AUTO_TEST_CASE(registry_errors_name_the_problem) {
  EnvSpec spec;
  spec.name = "acrobot";
  const std::string unknown = error_of([&] { make_environment(spec); });
  BOOST_TEST(contains(unknown, "acrobot"));
  BOOST_TEST(contains(unknown, "pendulum, cartpole"));
  spec.name = "pendulum";
  spec.params = {{"gravity", 9.8}};
  const std::string param = error_of([&] { make_environment(spec); });
  BOOST_TEST(contains(param, "'gravity'"));
  BOOST_TEST(contains(param, "max_torque"));
  spec.params = {{"m", -1.0}};
  BOOST_TEST(contains(error_of([&] { make_environment(spec); }), "m = -1"));
  spec.params.clear();
  spec.slippery = true;
  BOOST_TEST(contains(error_of([&] { make_environment(spec); }), "frozenlake only"));
  EnvSpec lake;
  lake.name = "frozenlake";
  lake.map = "/nonexistent/map.txt";
  BOOST_TEST(contains(error_of([&] { make_environment(lake); }), "/nonexistent/map.txt"));
  lake.map.clear();
  lake.time_limit = -3;
  BOOST_TEST(contains(error_of([&] { make_environment(lake); }), "-3"));
}

BOOST_AUTO_TEST_CASE(cvode_pendulum_plant_steps_the_ode_with_gym_rewards) {
  auto plant = make_cvode_pendulum_plant(1e-10);
  auto again = make_cvode_pendulum_plant(1e-10);
  BOOST_TEST(plant->reset(5) == again->reset(5));  // seeded start
  BOOST_TEST(std::abs(plant->state()(0)) <= 3.1416);
  plant->set_state(Vec{{3.0, 0.5}});
  const CvodeDynamics ode(std::make_shared<GymPendulumOde>(), 0.05,
                          CvodeOptions{.rtol = 1e-10, .atol = 1e-10});
  const Step s = plant->step(Vec::Constant(1, 5.0));  // clipped to 2
  BOOST_TEST(s.reward == pendulum_reward(PendulumParams{}, Vec{{3.0, 0.5}}, 2.0));
  BOOST_TEST((plant->state() - ode.step(Vec{{3.0, 0.5}}, Vec::Constant(1, 2.0))).norm() == 0.0);
  BOOST_TEST(plant->action_space().high(0) == 2.0);
  auto copy = plant->clone();
  BOOST_TEST(copy->step(Vec::Constant(1, 1.0)).reward == plant->step(Vec::Constant(1, 1.0)).reward);
  BOOST_CHECK_THROW(plant->step(Vec::Constant(1, std::nan(""))), Error);
  BOOST_CHECK_THROW(plant->set_state(Vec::Zero(3)), Error);
}

BOOST_AUTO_TEST_CASE(rng_is_deterministic_and_uniform) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const auto va = a();
    BOOST_TEST(va == b());
    (void)c();
  }
  BOOST_TEST(Rng(42)() != Rng(43)());
  Rng r(7);
  double sum = 0, sum_sq = 0;
  const int n = 200000;
  std::vector<int> buckets(5, 0);
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    BOOST_REQUIRE(u >= 0.0);
    BOOST_REQUIRE(u < 1.0);
    sum += u;
    sum_sq += u * u;
    ++buckets[r.below(5)];
  }
  BOOST_TEST(std::abs(sum / n - 0.5) < 0.005);
  BOOST_TEST(std::abs(sum_sq / n - 1.0 / 3.0) < 0.005);
  for (int k : buckets) BOOST_TEST(std::abs(k / double(n) - 0.2) < 0.005);
  // State save/restore continues the same stream.
  const Rng::State st = r.state();
  const auto next = r();
  r.set_state(st);
  BOOST_TEST(r() == next);
}

BOOST_AUTO_TEST_CASE(rng_normal_has_unit_moments_and_replays_from_a_state) {
  Rng rng(11);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond_2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    if (std::abs(x) > 2.0) ++beyond_2;
  }
  // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for
  // the variance, sqrt(96/n) = 0.022 for the fourth moment (3 for a normal).
  BOOST_TEST(std::abs(sum / n) < 0.01);
  BOOST_TEST(std::abs(sum2 / n - 1.0) < 0.015);
  BOOST_TEST(std::abs(sum4 / n - 3.0) < 0.1);
  // P(|x| > 2) = 0.0455 for a standard normal; standard error 0.00047.
  BOOST_TEST(std::abs(beyond_2 / double(n) - 0.0455) < 0.002);
  // No hidden spare: a restored state replays the same normals.
  const Rng::State st = rng.state();
  const double a = rng.normal(), b = rng.normal(3.0, 0.5);
  rng.set_state(st);
  BOOST_TEST(rng.normal() == a);
  BOOST_TEST(rng.normal(3.0, 0.5) == b);
}

BOOST_AUTO_TEST_SUITE_END()
