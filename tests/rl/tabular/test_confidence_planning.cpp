// The planning budget driven by model confidence (ConfidencePlanning): bad
// options, how the budget follows confirmed and changed outcomes, and that it
// learns the lake.
#include <boost/test/unit_test.hpp>

#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>
#include <lookahead/rl/tabular/training.hpp>

#include "tabular_test_support.hpp"

using lookahead::Error;
using namespace lookahead::tabular;

BOOST_AUTO_TEST_SUITE(confidence_planning)

BOOST_AUTO_TEST_CASE(bad_options_name_the_field) {
  DynaQOptions o;
  ConfidencePlanning c;
  c.confirmations = 0;
  o.planning_confidence = c;
  BOOST_CHECK_EXCEPTION(o.validate(), Error, [](const Error& e) {
    return std::string(e.what()).find("confirmations = 0") != std::string::npos;
  });
  c = ConfidencePlanning{};
  c.min_steps = 5;
  c.max_steps = 2;
  o.planning_confidence = c;
  BOOST_CHECK_THROW(o.validate(), Error);
  o.planning_confidence = ConfidencePlanning{};
  Schedule sc;
  o.planning_schedule = sc;
  BOOST_CHECK_THROW(o.validate(), Error);
  DynaRunConfig r;
  r.agent = DynaAgent::PrioritizedSweeping;
  r.planning_confidence = ConfidencePlanning{};
  BOOST_CHECK_THROW(r.validate(), Error);
}

BOOST_AUTO_TEST_CASE(n_grows_as_pairs_are_confirmed_and_shrinks_when_they_change) {
  DynaQOptions o;
  ConfidencePlanning c;
  c.min_steps = 2;
  c.max_steps = 12;
  c.confirmations = 2;
  o.planning_confidence = c;
  DynaQAgent agent(4, 2, o, 1);
  BOOST_TEST(agent.current_planning_steps() == 2);  // nothing known
  agent.observe({0, 0, 0.0, 1, false});
  BOOST_TEST(agent.model_confidence() == 0.0);
  BOOST_TEST(agent.current_planning_steps() == 2);
  agent.observe({0, 0, 0.0, 1, false});  // confirmed
  BOOST_TEST(agent.model_confidence() == 1.0);
  BOOST_TEST(agent.current_planning_steps() == 12);
  agent.observe({1, 1, 0.0, 2, false});  // a new pair: half confident
  BOOST_TEST(agent.model_confidence() == 0.5);
  BOOST_TEST(agent.current_planning_steps() == 7);
  agent.observe({1, 1, 0.0, 2, false});
  agent.observe({0, 0, 0.0, 3, false});  // the outcome changed: no longer confident
  BOOST_TEST(agent.model_confidence() == 0.5);
  agent.observe({0, 0, 0.0, 1, false});  // changed back: streak 1 again
  BOOST_TEST(agent.model_confidence() == 0.5);
  agent.observe({0, 0, 0.0, 1, false});
  BOOST_TEST(agent.model_confidence() == 1.0);
  // Each observe spent the budget it computed after recording the transition.
  BOOST_TEST(agent.name() == "dyna");
}

BOOST_AUTO_TEST_CASE(a_count_model_is_confident_after_enough_observations) {
  DynaQOptions o;
  o.model = PlanningModel::StochasticExpected;
  ConfidencePlanning c;
  c.max_steps = 10;
  c.confirmations = 3;
  o.planning_confidence = c;
  DynaQAgent agent(4, 2, o, 1);
  agent.observe({0, 0, 0.0, 1, false});
  agent.observe({0, 0, 0.0, 2, false});  // a different outcome still counts
  BOOST_TEST(agent.model_confidence() == 0.0);
  agent.observe({0, 0, 0.0, 3, false});
  BOOST_TEST(agent.model_confidence() == 1.0);
  BOOST_TEST(agent.current_planning_steps() == 10);
}

BOOST_AUTO_TEST_CASE(planning_by_confidence_learns_the_lake) {
  auto lake = test::make_lake("8x8", false);
  DynaQOptions o;
  o.initial_q = 1.0;
  o.exploration = ExplorationOptions::epsilon_greedy(0.0);
  ConfidencePlanning c;
  c.max_steps = 10;
  o.planning_confidence = c;
  DynaQAgent agent(lake.mdp.num_states(), lake.mdp.num_actions(), o, 3);
  TrainOptions t;
  t.episodes = 200;
  t.seed = 3;
  t.oracle = &lake.mdp;
  t.eval_horizon = 14;
  const TrainingResult r = train(agent, lake.env, t);
  BOOST_TEST_REQUIRE(r.first_optimal_episode.has_value());
  BOOST_TEST(*r.first_optimal_episode <= 100);
  BOOST_TEST(agent.model_confidence() > 0.5);
  // Fewer updates than n = 10 all along: budgets start at 0.
  DynaQOptions fixed = o;
  fixed.planning_confidence.reset();
  fixed.planning_steps = 10;
  auto lake2 = test::make_lake("8x8", false);
  DynaQAgent plain(lake2.mdp.num_states(), lake2.mdp.num_actions(), fixed, 3);
  t.episodes = r.first_optimal_episode.value();
  const TrainingResult rp = train(plain, lake2.env, t);
  BOOST_TEST(r.updates_to_optimal.value() < rp.episodes.back().cumulative_updates);
}

BOOST_AUTO_TEST_SUITE_END()
