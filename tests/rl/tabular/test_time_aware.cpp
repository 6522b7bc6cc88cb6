// The time-aware model-based agent (finite-horizon DP over its count model)
// and the exact oracle of time-dependent policies it is measured by.
#include <boost/test/unit_test.hpp>

#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>
#include <lookahead/rl/tabular/time_aware.hpp>

#include "../../test_support.hpp"
#include "tabular_test_support.hpp"

using lookahead::StepPolicy;
using lookahead::test::contains;
using lookahead::test::error_of;
using namespace lookahead::tabular;
using lookahead::tabular::test::make_lake;
using lookahead::tabular::test::median;

namespace {

DynaRunConfig slippery_run(const std::string& map, int episodes, int seeds) {
  DynaRunConfig c;
  c.map = map;
  c.slippery = true;
  c.agent = DynaAgent::TimeAware;
  c.episodes = episodes;
  c.seeds = seeds;
  c.seed = 0;
  c.threads = 2;
  return c;
}

std::vector<double> final_successes(const DynaRun& run) {
  std::vector<double> v;
  for (const auto& r : run.results) v.push_back(r.episodes.back().greedy_success);
  return v;
}

// The plan as the agent follows it: step t with H - t steps left.
StepPolicy as_steps(const FiniteHorizonResult& plan) {
  StepPolicy steps;
  for (int t = 0; t < plan.horizon; ++t)
    steps.push_back(plan.policy[std::size_t(plan.horizon - t)]);
  return steps;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(time_aware)

BOOST_AUTO_TEST_CASE(the_optimal_time_dependent_policy_evaluates_to_the_optimum) {
  for (const auto& [map, limit, optimum] :
       {std::tuple{"8x8", 200, 0.913220}, std::tuple{"4x4", 100, 0.744190}}) {
    const TabularMdp mdp = make_lake(map, true).mdp;
    const FiniteHorizonResult plan = finite_horizon_success(mdp, limit);
    BOOST_TEST(plan.start_value == optimum, boost::test_tools::tolerance(1e-6 / optimum));
    // The same backups in the same order: bit for bit.
    BOOST_TEST(step_policy_success_probability(mdp, as_steps(plan), limit) == plan.start_value);
    // The same policy frozen at its first step is stationary, and worse.
    const double frozen = policy_success_probability(mdp, plan.policy[std::size_t(limit)], limit);
    BOOST_TEST(step_policy_success_probability(mdp, {plan.policy[std::size_t(limit)]}, limit) ==
               frozen);
    BOOST_TEST(frozen < plan.start_value - 1e-3);
  }
  // The best stationary policy within 200 steps (greedy at gamma 0.995) is
  // the 0.8936.
  const TabularMdp mdp = make_lake("8x8", true).mdp;
  ValueIterationOptions vi;
  vi.gamma = 0.995;
  const double stationary = policy_success_probability(mdp, value_iteration(mdp, vi).policy, 200);
  BOOST_TEST(stationary == 0.8936, boost::test_tools::tolerance(1e-4 / 0.8936));
  BOOST_CHECK_THROW(step_policy_success_probability(mdp, {}, 200), lookahead::Error);
  BOOST_CHECK_THROW(
      step_policy_success_probability(mdp, as_steps(finite_horizon_success(mdp, 3)), -1),
      lookahead::Error);
}

BOOST_AUTO_TEST_CASE(slippery_4x4_target_within_100_steps) {
  // 10 seeds x 500 episodes: the exact greedy success within the limit.
  const DynaRun run = run_dyna(slippery_run("4x4", 500, 10));
  const std::vector<double> final = final_successes(run);
  BOOST_TEST(run.summary.optimal_success_probability == 0.744190,
             boost::test_tools::tolerance(1e-6 / 0.744190));
  BOOST_TEST(median(final) >= 0.735);
  BOOST_TEST(run.summary.final_success_probability_median == median(final));
  for (const double v : final) BOOST_TEST(v <= run.summary.optimal_success_probability + 1e-12);
  // Seeded: the same run again gives the same records.
  const DynaRun again = run_dyna(slippery_run("4x4", 500, 10));
  BOOST_TEST(final_successes(again) == final, boost::test_tools::per_element());
  BOOST_TEST(again.summary.total_updates == run.summary.total_updates);
}

BOOST_AUTO_TEST_CASE(slippery_8x8_beats_every_stationary_policy_early) {
  // 300 episodes are enough to pass the best stationary policy's 0.8936
  // (2000 episodes, 10 seeds reach 0.9117: docs/rl.md).
  DynaRunConfig c = slippery_run("8x8", 300, 6);
  c.initial_q = 1.0;
  const DynaRun run = run_dyna(c);
  BOOST_TEST(run.summary.final_success_probability_median > 0.8936);
  BOOST_TEST(run.summary.optimal_success_probability == 0.913220,
             boost::test_tools::tolerance(1e-6 / 0.913220));
}

BOOST_AUTO_TEST_CASE(non_slippery_lake_takes_the_shortest_path) {
  // Undiscounted, any path within the limit is optimal; the planner's ties
  // keep the earlier choice, so the greedy policy also takes 6 steps.
  DynaRunConfig c = slippery_run("4x4", 200, 4);
  c.slippery = false;
  c.initial_q = 1.0;
  const DynaRun run = run_dyna(c);
  BOOST_TEST(run.summary.optimal_reached == 4);
  BOOST_TEST(run.summary.shortest_path.value_or(-1) == 6);
  BOOST_TEST(run.summary.final_success_probability_median == 1.0);
}

BOOST_AUTO_TEST_CASE(the_agent_counts_steps_left_and_follows_its_plan) {
  TimeAwareOptions o;
  o.horizon = 3;
  o.initial_q = 0.7;
  TimeAwareAgent agent(4, 2, o, 1);
  BOOST_TEST(agent.name() == "time-aware");
  BOOST_TEST(agent.q()(2, 1) == 0.7);
  BOOST_TEST(agent.steps_left() == 3);
  agent.act(0);
  agent.observe({0, 1, 0.0, 1, false});
  BOOST_TEST(agent.steps_left() == 2);
  agent.observe({1, 1, 0.0, 2, false});
  agent.observe({2, 1, 1.0, 3, true});
  BOOST_TEST(agent.steps_left() == 3);             // past the limit: as with the full horizon
  BOOST_TEST(agent.value_updates() == 3 * 4 * 2);  // the first plan only
  agent.end_episode();
  BOOST_TEST(agent.steps_left() == 3);
  BOOST_TEST(agent.value_updates() == 2 * 3 * 4 * 2);
  // The plan on the counts: 0 -> 1 -> 2 -> goal takes three steps; pairs not
  // tried keep 0.7.
  BOOST_TEST(agent.plan().value_at(1, 2) == 1.0);
  BOOST_TEST(agent.plan().value_at(2, 1) == 1.0);
  BOOST_TEST(agent.q()(0, 1) == 1.0);
  BOOST_TEST(agent.q()(0, 0) == 0.7);
  const StepPolicy steps = agent.greedy_step_policy();
  BOOST_TEST_REQUIRE(steps.size() == 4u);
  for (int t = 0; t < 3; ++t)
    BOOST_TEST(steps[std::size_t(t)] == agent.plan().policy[std::size_t(3 - t)]);
  BOOST_TEST(steps[3] == agent.plan().policy[3]);
}

BOOST_AUTO_TEST_CASE(bad_options_and_runs_name_the_field) {
  const auto bad = [](auto change) {
    TimeAwareOptions o;
    change(o);
    return error_of([&] { (void)TimeAwareAgent(4, 2, o, 0); });
  };
  BOOST_TEST(contains(bad([](auto& o) { o.horizon = 0; }), "horizon = 0"));
  BOOST_TEST(contains(bad([](auto& o) { o.gamma = -0.5; }), "gamma = -0.5"));
  BOOST_TEST(contains(bad([](auto& o) { o.initial_q = std::nan(""); }), "initial_q = nan"));
  BOOST_TEST(contains(bad([](auto& o) { o.min_visits = 0; }), "min_visits = 0"));
  BOOST_TEST(contains(bad([](auto& o) { o.replan_every = 0; }), "replan_every = 0"));
  BOOST_TEST(contains(bad([](auto& o) {
                        o.exploration.temperature = 0.0;
                        o.exploration.kind = ExplorationKind::Boltzmann;
                      }),
                      "temperature"));
  BOOST_TEST(bad([](auto&) {}) == "no error");
  BOOST_TEST(contains(error_of([] { (void)TimeAwareAgent(0, 2, {}, 0); }), "num_states = 0"));
  BOOST_TEST(contains(error_of([] { (void)StochasticModel(2, 2).to_tabular_model(0); }),
                      "min_visits = 0"));

  DynaRunConfig c = slippery_run("4x4", 10, 1);
  c.time_limit.reset();
  BOOST_TEST(contains(error_of([&] { c.validate(); }), "time-aware plans over the steps left"));
  c.time_limit = 0;
  c.maze = "dyna-maze";
  c.slippery = false;
  BOOST_TEST(contains(error_of([&] { c.validate(); }), "needs a time limit"));
  c.time_limit = 500;
  BOOST_TEST(error_of([&] { c.validate(); }) == "no error");
  c.maze.clear();
  c.planning_confidence = ConfidencePlanning{};
  BOOST_TEST(contains(error_of([&] { c.validate(); }), "needs a dyna agent, not time-aware"));
  BOOST_TEST(
      contains(error_of([] { parse_dyna_agent("time", "agent"); }), "ps-stoch, time-aware)"));
}

BOOST_AUTO_TEST_SUITE_END()
