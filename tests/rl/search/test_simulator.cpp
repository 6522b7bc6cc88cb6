// SimulatorModel: clones in an arena leave the root alone, rollouts are
// seeded and discounted, value functions replace them, misuse is an Error.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

#include "search_test_support.hpp"

using namespace lookahead;
using namespace lookahead::search;
using namespace lookahead::search::test;

BOOST_AUTO_TEST_SUITE(rl_search_simulator)

BOOST_AUTO_TEST_CASE(transitions_clone_and_leave_the_root_alone) {
  auto env = make_cartpole();
  env->reset(3);
  const Vec before = env->state();
  SimulatorModel model(*env, {.rollout_depth = 10, .seed = 1});
  Inference root, child;
  model.begin_search();
  model.initial_inference(*env, root);
  BOOST_TEST(root.state == 0);
  BOOST_TEST(root.prior.size() == 2u);
  BOOST_TEST(root.prior[0] == 0.5);
  model.recurrent_inference(root.state, 1, child);
  BOOST_TEST(child.state == 1);
  BOOST_TEST(child.reward == 1.0);
  BOOST_TEST(!child.terminal);
  BOOST_TEST(child.value >= 1.0);   // at least one more step survives
  BOOST_TEST(child.value <= 10.0);  // rollout depth 10, γ = 1
  BOOST_TEST((env->state() == before));
  // The child is the root stepped once with action 1.
  auto copy = env->clone();
  copy->step(Vec::Constant(1, 1.0));
  BOOST_TEST((model.environment(child.state).state() == copy->state()));
  BOOST_TEST(model.environment(child.state).elapsed_steps() == 1);
  BOOST_TEST(model.arena_size() == 2);
  model.begin_search();
  BOOST_TEST(model.arena_size() == 0);
  BOOST_CHECK_THROW(model.environment(1), Error);
}

BOOST_AUTO_TEST_CASE(rollouts_are_seeded_and_discounted) {
  auto env = make_cartpole();
  env->reset(3);
  auto value_with = [&](std::uint64_t seed, double discount) {
    SimulatorModel model(*env,
                         {.discount = discount, .rollout_depth = kToEpisodeEnd, .seed = seed});
    Inference out;
    model.begin_search();
    model.initial_inference(*env, out);
    return out.value;
  };
  BOOST_TEST(value_with(4, 1.0) == value_with(4, 1.0));
  // γ = 1: the rollout return is the number of steps until the pole falls
  // (reward 1 on every step, the terminating one included).
  const double v = value_with(4, 1.0);
  BOOST_TEST(v == std::floor(v));
  BOOST_TEST(v >= 8.0);
  // Same actions discounted: sum_{k<T} γ^k = (1 - γ^T) / (1 - γ).
  const double vd = value_with(4, 0.9);
  BOOST_TEST(std::fabs(vd - (1.0 - std::pow(0.9, v)) / 0.1) < 1e-12);
}

BOOST_AUTO_TEST_CASE(terminal_transitions_are_worth_zero) {
  auto env = make_cartpole();
  env->reset(0);
  // Tilt the pole just inside the threshold and falling: one step ends it.
  env->set_state(Vec{{0.0, 0.0, 0.2094, 3.0}});
  SimulatorModel model(*env, {.seed = 1});
  Inference root, child;
  model.begin_search();
  model.initial_inference(*env, root);
  model.recurrent_inference(root.state, 1, child);
  BOOST_TEST(child.terminal);
  BOOST_TEST(child.value == 0.0);
  BOOST_TEST(child.reward == 1.0);
}

BOOST_AUTO_TEST_CASE(value_function_replaces_rollouts) {
  auto env = make_cartpole();
  env->reset(1);
  int calls = 0;
  SimulatorModel model(*env, {.value_function = [&calls](const Environment& e) {
    ++calls;
    return -std::fabs(e.state()(2));
  }});
  Inference out;
  model.begin_search();
  model.initial_inference(*env, out);
  BOOST_TEST(out.value == -std::fabs(env->state()(2)));
  BOOST_TEST(calls == 1);
  BOOST_TEST(model.env_steps() == 0);
  SimulatorModel bad(*env, {.value_function = [](const Environment&) { return NAN; }});
  BOOST_CHECK_THROW(bad.initial_inference(*env, out), Error);
}

BOOST_AUTO_TEST_CASE(misuse_is_an_error) {
  auto cart = make_cartpole();
  auto pendulum = make_named("pendulum");
  BOOST_CHECK_THROW(SimulatorModel{*pendulum}, Error);  // Box actions
  auto throws_naming = [](SimulatorModelOptions o, const std::string& field) {
    try {
      o.validate();
    } catch (const Error& e) {
      return std::string(e.what()).find(field) != std::string::npos;
    }
    return false;
  };
  BOOST_TEST(throws_naming({.discount = 2.0}, "discount = 2"));
  BOOST_TEST(throws_naming({.rollout_depth = 0}, "rollout_depth = 0"));
  BOOST_TEST(throws_naming({.rollouts_per_leaf = 0}, "rollouts_per_leaf = 0"));
  SimulatorModel model(*cart);
  Inference out;
  BOOST_CHECK_THROW(model.initial_inference_from_observation(Vec::Zero(4), out), Error);
  auto lake = make_named("frozenlake");
  lake->reset(0);
  BOOST_CHECK_THROW(model.initial_inference(*lake, out), Error);  // 4 actions, not 2
  cart->reset(0);
  model.begin_search();
  model.initial_inference(*cart, out);
  BOOST_CHECK_THROW(model.recurrent_inference(out.state, 2, out), Error);
  BOOST_CHECK_THROW(model.recurrent_inference(7, 0, out), Error);
}

BOOST_AUTO_TEST_SUITE_END()
