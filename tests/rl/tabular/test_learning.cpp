#include <boost/test/unit_test.hpp>

#include <cstdint>
#include <optional>
#include <vector>

#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/prioritized_sweeping.hpp>
#include <lookahead/rl/tabular/training.hpp>

#include "tabular_test_support.hpp"

using namespace lookahead::tabular;
using lookahead::tabular::test::Lake;
using lookahead::tabular::test::make_lake;
using lookahead::tabular::test::median;

namespace {

TrainOptions shortest_path_check(const Lake& lake, int episodes, std::uint64_t seed, int horizon) {
  TrainOptions t;
  t.episodes = episodes;
  t.seed = seed;
  t.oracle = &lake.mdp;
  t.eval_horizon = horizon;
  return t;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(tabular_learning)

// With Q all zero and epsilon = 0 the first-index rule repeats LEFT from the
// start cell (a self-loop), so Q never changes and the goal is never seen;
// breaking the same ties at random is a random walk that finds it.
BOOST_AUTO_TEST_CASE(random_tie_breaking_finds_the_goal_first_index_never_does) {
  Lake lake = make_lake("4x4", false);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    DynaQOptions options;
    options.exploration = ExplorationOptions::epsilon_greedy(0.0, TieBreak::First);
    DynaQAgent first(16, 4, options, seed);
    const auto stuck = train(first, lake.env, 300, seed);
    BOOST_TEST(!stuck.n1.has_value());
    for (const auto& e : stuck.episodes) BOOST_TEST_REQUIRE(e.steps == 100);  // truncated at LEFT
    BOOST_TEST(first.q().max(0) == 0.0);

    options.exploration.tie_break = TieBreak::Random;
    DynaQAgent random(16, 4, options, seed);
    const auto found = train(random, lake.env, 300, seed);
    BOOST_TEST_MESSAGE("seed " << seed << ": random tie-breaking N1 = " << found.n1.value_or(-1));
    BOOST_TEST(found.n1.has_value());
  }
}

// Measured (seeds 0..19, gamma 0.95, epsilon 0, Q0 = 1, n = 50): N1 median 29.5,
// range 6..33; first optimal episode 25..43. Asserted with margin.
BOOST_AUTO_TEST_CASE(optimistic_dyna_q_learns_the_14_step_path_on_8x8) {
  Lake lake = make_lake("8x8", false);
  std::vector<int> n1, optimal;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    DynaQOptions options;
    options.planning_steps = 50;
    options.initial_q = 1.0;
    options.exploration = ExplorationOptions::epsilon_greedy(0.0);
    DynaQAgent agent(64, 4, options, seed);
    const auto result = train(agent, lake.env, shortest_path_check(lake, 100, seed, 14));
    BOOST_TEST_REQUIRE(result.n1.has_value());
    BOOST_TEST_REQUIRE(result.first_optimal_episode.has_value());
    BOOST_TEST(*result.n1 <= 45);
    BOOST_TEST(*result.first_optimal_episode <= 70);
    // Once optimal, the greedy policy stays on the shortest path (a 14-step success).
    BOOST_TEST(result.episodes.back().greedy_success == 1.0);
    n1.push_back(*result.n1);
    optimal.push_back(*result.first_optimal_episode);
  }
  BOOST_TEST_MESSAGE("Dyna-Q n=50 optimistic on 8x8: N1 median "
                     << median(n1) << ", first optimal median " << median(optimal));
  BOOST_TEST(median(n1) <= 32.0);
  BOOST_TEST(median(optimal) <= 40.0);
}

// Measured (seeds 0..4, epsilon 0.1, Q0 = 1): episodes to the 14-step greedy
// policy 272, 209, 243, 281, 231 for n = 0 and 53, 40, 41, 49, 51 for n = 10.
BOOST_AUTO_TEST_CASE(planning_reaches_the_optimal_policy_in_fewer_episodes) {
  Lake lake = make_lake("8x8", false);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    std::optional<int> episodes[2];
    for (int k = 0; k < 2; ++k) {
      DynaQOptions options;
      options.planning_steps = k == 0 ? 0 : 10;
      options.initial_q = 1.0;
      DynaQAgent agent(64, 4, options, seed);
      auto t = shortest_path_check(lake, 800, seed, 14);
      t.stop_when_optimal = true;
      episodes[k] = train(agent, lake.env, t).first_optimal_episode;
      BOOST_TEST_REQUIRE(episodes[k].has_value());
    }
    BOOST_TEST_MESSAGE("seed " << seed << ": n=0 " << *episodes[0] << ", n=10 " << *episodes[1]);
    BOOST_TEST(2 * *episodes[1] < *episodes[0]);
  }
}

// With Q zero until the first goal, both agents act identically up to it (same
// acting stream), so N1 is equal and the update counts compare planning alone.
// Measured (seeds 0..4, alpha 0.1, epsilon 0.1, n = 10): Dyna-Q 237402, 14234,
// 150282, 275253, 82159 updates; prioritized sweeping 8990, 5700, 7290, 9370, 9790.
BOOST_AUTO_TEST_CASE(prioritized_sweeping_needs_fewer_updates_than_dyna_q) {
  Lake lake = make_lake("8x8", false);
  std::vector<double> ratios;
  std::vector<std::int64_t> dyna_updates, ps_updates;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    auto t = shortest_path_check(lake, 2000, seed, 14);
    t.stop_when_optimal = true;
    DynaQOptions dyna_options;
    dyna_options.planning_steps = 10;
    DynaQAgent dyna(64, 4, dyna_options, seed);
    const auto d = train(dyna, lake.env, t);
    PrioritizedSweepingOptions ps_options;
    ps_options.planning_steps = 10;
    PrioritizedSweepingAgent ps(64, 4, ps_options, seed);
    const auto p = train(ps, lake.env, t);
    BOOST_TEST_REQUIRE(d.updates_to_optimal.has_value());
    BOOST_TEST_REQUIRE(p.updates_to_optimal.has_value());
    BOOST_TEST(d.n1.value_or(-1) == p.n1.value_or(-1));
    dyna_updates.push_back(*d.updates_to_optimal);
    ps_updates.push_back(*p.updates_to_optimal);
    ratios.push_back(static_cast<double>(*d.updates_to_optimal) /
                     static_cast<double>(*p.updates_to_optimal));
  }
  BOOST_TEST_MESSAGE("updates to the optimal policy: Dyna-Q median "
                     << median(dyna_updates) << ", prioritized sweeping median "
                     << median(ps_updates) << ", ratio median " << median(ratios));
  for (const double r : ratios) BOOST_TEST(r > 2.0);
  BOOST_TEST(median(ratios) >= 5.0);
}

// Measured (seeds 0..4, 1000 episodes, n = 10, gamma 0.99): exact greedy success
// within 100 steps, deterministic model 0.11, 0, 0.20, 0, 0.15; stochastic
// expected 0.7402 (4 seeds), 0.6010; stochastic prioritized sweeping 0.7402 (all).
// 0.7402 is below the time-dependent optimum 0.744190, as a stationary policy must be.
BOOST_AUTO_TEST_CASE(stochastic_models_learn_the_slippery_4x4) {
  Lake lake = make_lake("4x4", true);
  std::vector<double> det, expected, sweeping;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const auto t = shortest_path_check(lake, 1000, seed, 100);
    DynaQOptions options;
    options.planning_steps = 10;
    options.gamma = 0.99;
    DynaQAgent det_agent(16, 4, options, seed);
    det.push_back(train(det_agent, lake.env, t).episodes.back().greedy_success);
    options.model = PlanningModel::StochasticExpected;
    DynaQAgent expected_agent(16, 4, options, seed);
    expected.push_back(train(expected_agent, lake.env, t).episodes.back().greedy_success);
    PrioritizedSweepingOptions ps_options;
    ps_options.planning_steps = 10;
    ps_options.gamma = 0.99;
    ps_options.model = SweepModel::Stochastic;
    PrioritizedSweepingAgent ps_agent(16, 4, ps_options, seed);
    sweeping.push_back(train(ps_agent, lake.env, t).episodes.back().greedy_success);
  }
  BOOST_TEST_MESSAGE("slippery 4x4 greedy success medians: deterministic "
                     << median(det) << ", stochastic expected " << median(expected)
                     << ", stochastic sweeping " << median(sweeping));
  BOOST_TEST(median(det) < 0.4);
  BOOST_TEST(median(expected) > 0.72);
  BOOST_TEST(median(sweeping) > 0.72);
  for (const double v : sweeping) BOOST_TEST(v <= 0.744190 + 1e-6);
}

BOOST_AUTO_TEST_CASE(training_is_reproducible_and_records_are_consistent) {
  Lake lake = make_lake("8x8", false);
  DynaQOptions options;
  options.planning_steps = 5;
  options.initial_q = 1.0;
  DynaQAgent a(64, 4, options, 9);
  DynaQAgent b(64, 4, options, 9);
  const auto ra = train(a, lake.env, shortest_path_check(lake, 60, 3, 14));
  const auto rb = train(b, lake.env, shortest_path_check(lake, 60, 3, 14));
  BOOST_TEST_REQUIRE(ra.episodes.size() == 60u);
  std::int64_t steps = 0;
  for (std::size_t i = 0; i < ra.episodes.size(); ++i) {
    BOOST_TEST(ra.episodes[i].steps == rb.episodes[i].steps);
    BOOST_TEST(ra.episodes[i].episode == static_cast<int>(i) + 1);
    // The true reward is 1 exactly on reaching the goal.
    BOOST_TEST(ra.episodes[i].episode_return == (ra.episodes[i].reached_goal ? 1.0 : 0.0));
    steps += ra.episodes[i].steps;
    BOOST_TEST(ra.episodes[i].cumulative_updates == 6 * steps);  // 1 real + 5 planned per step
  }
  BOOST_TEST(ra.n1.value_or(-1) == rb.n1.value_or(-1));
  BOOST_TEST(ra.n2.value_or(-1) == rb.n2.value_or(-1));
  BOOST_TEST(ra.optimal_value == 1.0);
  if (ra.n1 && ra.n2) {
    BOOST_TEST(ra.episodes[static_cast<std::size_t>(*ra.n1 - 1)].reached_goal);
    BOOST_TEST(ra.episodes[static_cast<std::size_t>(*ra.n1 + *ra.n2 - 1)].reached_goal);
  }
}

BOOST_AUTO_TEST_SUITE_END()
