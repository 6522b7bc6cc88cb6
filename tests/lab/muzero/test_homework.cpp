// The homework's MuZero presets (lab/src/muzero/homework.hpp) over the
// library's neutral defaults.
#include <boost/test/unit_test.hpp>

#include "homework.hpp"

using namespace lookahead;

BOOST_AUTO_TEST_SUITE(muzero_homework)

BOOST_AUTO_TEST_CASE(homework_temperature_schedule) {
  const muzero::TemperatureSchedule s = lab::homework_temperature_schedule();
  BOOST_TEST(s.at(0, 0) == 1.0);
  BOOST_TEST(s.at(249, 100000) == 1.0);  // by episode: training steps do not matter
  BOOST_TEST(s.at(250, 0) == 0.75);
  BOOST_TEST(s.at(299, 0) == 0.75);
  BOOST_TEST(s.at(300, 0) == 0.65);
  BOOST_TEST(s.at(350, 0) == 0.55);
  BOOST_TEST(s.at(400, 0) == 0.3);
  BOOST_TEST(s.at(450, 0) == 0.25);
  BOOST_TEST(s.at(100000, 0) == 0.25);
  s.validate();
}

BOOST_AUTO_TEST_CASE(homework_trainer_options_are_valid_and_differ_from_the_defaults) {
  const muzero::TrainerOptions o = lab::homework_trainer_options();
  o.validate();
  BOOST_TEST(o.agent.puct.simulations == 40);
  BOOST_TEST(o.replay.unroll_steps == 7);
  BOOST_TEST(o.replay.td_steps == 15);
  BOOST_TEST(o.replay.discount == 0.99);
  BOOST_TEST(o.max_episodes == 100);
  BOOST_TEST(o.temperature.at(250, 0) == 0.75);
  // The library's defaults keep one temperature throughout.
  const muzero::TrainerOptions d = muzero::default_trainer_options("cartpole-v0");
  BOOST_TEST(d.temperature.steps.empty());
  BOOST_TEST(d.agent.puct.simulations != o.agent.puct.simulations);
}

BOOST_AUTO_TEST_SUITE_END()
