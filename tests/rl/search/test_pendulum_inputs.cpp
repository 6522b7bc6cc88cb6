// Pendulum MCTS inputs: the discretised action set, the torque set, value
// files (round trip; another world's file, a missing one), bad options.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/rl/search/pendulum_search.hpp>

using namespace lookahead;
using namespace lookahead::search;

BOOST_AUTO_TEST_SUITE(rl_search_pendulum_inputs)

BOOST_AUTO_TEST_CASE(value_files_round_trip_and_foreign_ones_are_refused) {
  Vec w = Vec::Zero(ValueBasis{}.size());
  w(0) = 100.0;
  w(1) = -50.0;
  const PeriodicValueFunction v(ValueBasis{}, w, pendulum_dynamics_tag());
  const auto dir = std::filesystem::temp_directory_path() / "lookahead_search_value_test";
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "pendulum.value").string();
  v.save(good);
  BOOST_TEST(load_pendulum_value(good).value(Vec{{1.0, 0.5}}) == v.value(Vec{{1.0, 0.5}}));
  const std::string foreign = (dir / "foreign.value").string();
  PeriodicValueFunction(v.basis(), v.weights(), "Pendulum-v1 g=9.81").save(foreign);
  try {
    load_pendulum_value(foreign);
    BOOST_FAIL("a value file of other dynamics must throw");
  } catch (const Error& err) {
    BOOST_TEST(std::string(err.what()).find("foreign.value") != std::string::npos);
  }
  BOOST_CHECK_THROW(load_pendulum_value((dir / "missing.value").string()), Error);
  std::filesystem::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(pendulum_bad_inputs_are_errors) {
  const PeriodicValueFunction v(ValueBasis{}, Vec::Zero(ValueBasis{}.size()),
                                pendulum_dynamics_tag());
  PendulumSearchOptions po;
  po.simulations = 0;
  BOOST_CHECK_THROW(run_pendulum_search(v, Vec{{3.0, 0.0}}, 10, po), Error);
  po.simulations = 10;
  po.torques = 1;
  BOOST_CHECK_THROW(run_pendulum_search(v, Vec{{3.0, 0.0}}, 10, po), Error);
  po.torques = 3;
  BOOST_CHECK_THROW(run_pendulum_search(v, Vec{{3.0, 0.0, 1.0}}, 10, po), Error);
  BOOST_CHECK_THROW(run_pendulum_search(v, Vec{{3.0, 0.0}}, 0, po), Error);
  BOOST_CHECK_THROW(torque_set(1), Error);
  BOOST_CHECK_THROW(DiscretizedActions(std::make_unique<PendulumEnv>(), {}), Error);
  DiscretizedActions env(std::make_unique<PendulumEnv>(), torque_set(3));
  BOOST_TEST(env.action_space().n == 3);
  env.reset(0);
  BOOST_CHECK_THROW(env.step(Vec::Constant(1, 3.0)), Error);
  BOOST_CHECK_THROW(env.step(Vec::Constant(1, 0.5)), Error);
  PendulumValueFitOptions fo;
  fo.horizon = 5;
  BOOST_CHECK_THROW(fit_pendulum_value(fo), Error);
}

BOOST_AUTO_TEST_SUITE_END()
