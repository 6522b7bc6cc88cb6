#include <boost/test/unit_test.hpp>

#include <array>
#include <cmath>
#include <cstdlib>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/learned_model.hpp>
#include <lookahead/rl/tabular/prioritized_sweeping.hpp>
#include <lookahead/rl/tabular/q_table.hpp>
#include <lookahead/rl/tabular/training.hpp>

using lookahead::Error;
using lookahead::Rng;
using namespace lookahead::tabular;

namespace {

bool names(const Error& e, const std::string& text) {
  const bool found = std::string(e.what()).find(text) != std::string::npos;
  if (!found) BOOST_TEST_MESSAGE("message was: " << e.what());
  return found;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(tabular_models)

BOOST_AUTO_TEST_CASE(random_tie_breaking_is_uniform_and_first_is_lowest_index) {
  QTable q(1, 4, 0.0);
  q(0, 0) = -1.0;  // actions 1, 2, 3 tie for the maximum
  Rng rng(7);
  std::array<int, 4> counts{};
  for (int i = 0; i < 30000; ++i) ++counts[static_cast<std::size_t>(q.argmax_random(0, rng))];
  BOOST_TEST(counts[0] == 0);
  for (int a = 1; a < 4; ++a)
    BOOST_TEST(std::abs(counts[static_cast<std::size_t>(a)] - 10000) < 400);
  BOOST_TEST(q.argmax_first(0) == 1);
  BOOST_TEST(epsilon_greedy(q, 0, 0.0, TieBreak::First, rng) == 1);
  BOOST_TEST((tie_break_from_string("first") == TieBreak::First));
  BOOST_CHECK_EXCEPTION(tie_break_from_string("lowest"), Error,
                        [](const Error& e) { return names(e, "lowest"); });
}

BOOST_AUTO_TEST_CASE(deterministic_model_keeps_the_last_outcome) {
  DeterministicModel model(4, 2);
  BOOST_TEST(model.update({0, 1, 0.0, 2, false}) == -1);
  BOOST_TEST(model.update({0, 1, 1.0, 3, true}) == 2);
  BOOST_TEST(model.size() == 1u);
  BOOST_TEST(model.at(0, 1).next_state == 3);
  BOOST_TEST(model.at(0, 1).reward == 1.0);
  BOOST_TEST(model.at(0, 1).terminated);
  BOOST_TEST(!model.known(1, 0));
  model.update({2, 0, 0.0, 1, false});
  Rng rng(3);
  std::array<int, 8> counts{};
  for (int i = 0; i < 2000; ++i) ++counts[static_cast<std::size_t>(model.sample_pair(rng))];
  BOOST_TEST(counts[1] + counts[4] == 2000);  // only the observed pairs (0,1) and (2,0)
  BOOST_TEST(std::abs(counts[1] - 1000) < 120);
}

BOOST_AUTO_TEST_CASE(stochastic_model_counts_and_averages) {
  StochasticModel model(3, 1);
  BOOST_TEST(model.update({0, 0, 1.0, 1, false}));
  BOOST_TEST(!model.update({0, 0, 3.0, 1, false}));
  BOOST_TEST(model.update({0, 0, 0.0, 2, true}));
  BOOST_TEST(model.count(0, 0) == 3);
  const auto& succ = model.successors(0, 0);
  BOOST_TEST(succ.size() == 2u);
  BOOST_TEST(succ[0].count == 2);
  BOOST_TEST(succ[0].mean_reward == 2.0);
  BOOST_TEST(succ[1].terminated);
  Rng rng(11);
  int to_one = 0;
  for (int i = 0; i < 30000; ++i) to_one += model.sample_successor(0, 0, rng).next_state == 1;
  BOOST_TEST(std::abs(to_one - 20000) < 400);
}

BOOST_AUTO_TEST_CASE(dyna_counts_one_real_and_n_planned_updates_per_step) {
  DynaQOptions options;
  options.planning_steps = 7;
  DynaQAgent agent(4, 2, options, 1);
  agent.observe({0, 1, 0.0, 2, false});
  agent.observe({2, 0, 1.0, 3, true});
  BOOST_TEST(agent.value_updates() == 16);
  BOOST_TEST(agent.name() == "dyna");
  options.planning_steps = 0;
  BOOST_TEST(DynaQAgent(4, 2, options, 1).name() == "q");
}

BOOST_AUTO_TEST_CASE(expected_update_backs_up_the_learned_distribution) {
  // From state 0, action 0 leads to terminal reward 1 twice and to state 1 once.
  DynaQOptions options;
  options.model = PlanningModel::StochasticExpected;
  options.planning_steps = 1;
  options.gamma = 0.5;
  options.initial_q = 0.0;
  DynaQAgent agent(3, 1, options, 5);
  agent.observe({0, 0, 1.0, 2, true});
  agent.observe({0, 0, 1.0, 2, true});
  agent.observe({0, 0, 0.0, 1, false});
  // The planning step after the last observation is the only pair's expected
  // backup: 2/3 * 1 + 1/3 * (0 + 0.5 * max Q(1)) with Q(1) = 0.
  BOOST_TEST(agent.q()(0, 0) == 2.0 / 3.0, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(prioritized_sweeping_keeps_the_predecessor_index) {
  PrioritizedSweepingOptions options;
  options.planning_steps = 1;
  PrioritizedSweepingAgent agent(4, 2, options, 2);
  agent.observe({0, 0, 0.0, 1, false});
  agent.observe({2, 1, 0.0, 1, false});
  BOOST_TEST(agent.predecessors(1).size() == 2u);
  // A slippery world changes the deterministic model's successor: the pair moves.
  agent.observe({0, 0, 0.0, 3, false});
  BOOST_TEST(agent.predecessors(1).size() == 1u);
  BOOST_TEST(agent.predecessors(1)[0] == 2 * 2 + 1);
  BOOST_TEST(agent.predecessors(3).size() == 1u);
  BOOST_TEST(agent.predecessors(3)[0] == 0);
  // Nothing has a non-zero error yet, so nothing was queued or updated.
  BOOST_TEST(agent.queued() == 0u);
  BOOST_TEST(agent.value_updates() == 0);
}

BOOST_AUTO_TEST_CASE(prioritized_sweeping_sweeps_backwards_from_the_goal) {
  // A chain 0 -> 1 -> 2 -> goal 3. Once the model holds the chain, one reward
  // propagates to the start in as many pops as there are links, in order.
  PrioritizedSweepingOptions options;
  options.planning_steps = 10;
  options.alpha = 1.0;
  options.gamma = 0.5;
  options.theta = 0.0;
  PrioritizedSweepingAgent agent(4, 1, options, 4);
  agent.observe({0, 0, 0.0, 1, false});
  agent.observe({1, 0, 0.0, 2, false});
  agent.observe({2, 0, 1.0, 3, true});
  BOOST_TEST(agent.q()(2, 0) == 1.0);
  BOOST_TEST(agent.q()(1, 0) == 0.5);
  BOOST_TEST(agent.q()(0, 0) == 0.25);
  BOOST_TEST(agent.value_updates() == 3);
  BOOST_TEST(agent.queued() == 0u);
}

BOOST_AUTO_TEST_CASE(prioritized_sweeping_budget_and_stale_entries) {
  // Budget 1: the last link is backed up, its predecessor queued; raising that
  // predecessor's priority later leaves a stale entry that must not count.
  PrioritizedSweepingOptions options;
  options.planning_steps = 1;
  options.alpha = 1.0;
  options.gamma = 1.0;
  options.theta = 0.0;
  PrioritizedSweepingAgent agent(5, 1, options, 4);
  agent.observe({0, 0, 0.0, 1, false});
  agent.observe({1, 0, 0.5, 4, true});  // backs up (1,0) = 0.5, queues (0,0) at 0.5
  BOOST_TEST(agent.value_updates() == 1);
  BOOST_TEST(agent.queued() == 1u);
  agent.observe({1, 0, 2.0, 4, true});  // (1,0) error 1.5: popped first, (0,0) re-queued at 2
  BOOST_TEST(agent.value_updates() == 2);
  BOOST_TEST(agent.queued() == 1u);     // one live entry for (0,0), one stale beneath it
  agent.observe({3, 0, 0.0, 3, true});  // no error: only the live (0,0) entry is popped
  BOOST_TEST(agent.q()(0, 0) == 2.0);
  BOOST_TEST(agent.value_updates() == 3);
  BOOST_TEST(agent.queued() == 0u);
}

BOOST_AUTO_TEST_CASE(bad_options_name_the_field_and_value) {
  const auto dyna_error = [](auto change, const std::string& text) {
    DynaQOptions options;
    change(options);
    BOOST_CHECK_EXCEPTION(DynaQAgent(4, 4, options, 0), Error,
                          [&](const Error& e) { return names(e, text); });
  };
  dyna_error([](DynaQOptions& o) { o.alpha = 0.0; }, "alpha = 0");
  dyna_error([](DynaQOptions& o) { o.alpha = 1.5; }, "alpha = 1.5");
  dyna_error([](DynaQOptions& o) { o.gamma = -0.1; }, "gamma = -0.1");
  dyna_error([](DynaQOptions& o) { o.exploration.epsilon.start = 2.0; }, "epsilon: start = 2");
  dyna_error([](DynaQOptions& o) { o.planning_steps = -1; }, "planning_steps = -1");
  dyna_error([](DynaQOptions& o) { o.initial_q = std::nan(""); }, "initial_q");

  const auto ps_error = [](auto change, const std::string& text) {
    PrioritizedSweepingOptions options;
    change(options);
    BOOST_CHECK_EXCEPTION(PrioritizedSweepingAgent(4, 4, options, 0), Error,
                          [&](const Error& e) { return names(e, text); });
  };
  ps_error([](PrioritizedSweepingOptions& o) { o.theta = -1.0; }, "theta = -1");
  ps_error([](PrioritizedSweepingOptions& o) { o.planning_steps = 0; }, "planning_steps = 0");
  ps_error([](PrioritizedSweepingOptions& o) { o.alpha = -0.5; }, "alpha = -0.5");
  ps_error([](PrioritizedSweepingOptions& o) { o.gamma = 1.01; }, "gamma = 1.01");

  TrainOptions train_options;
  train_options.episodes = -3;
  BOOST_CHECK_EXCEPTION(train_options.validate(), Error,
                        [](const Error& e) { return names(e, "episodes = -3"); });
  BOOST_CHECK_EXCEPTION(planning_model_from_string("stochastic"), Error,
                        [](const Error& e) { return names(e, "'stochastic'"); });
  BOOST_CHECK_THROW(QTable(0, 4), Error);
}

BOOST_AUTO_TEST_SUITE_END()
