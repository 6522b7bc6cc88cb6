#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/maze.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>
#include <lookahead/rl/tabular/prioritized_sweeping.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>
#include <lookahead/rl/tabular/training.hpp>

#include "tabular_test_support.hpp"

using lookahead::Error;
using lookahead::FrozenLakeEnv;
using lookahead::FrozenLakeMap;
using lookahead::FrozenLakeOptions;
using lookahead::GridMazeEnv;
using lookahead::make_maze;
using lookahead::Vec;
using namespace lookahead::tabular;
using lookahead::tabular::test::median;

namespace {

DynaQOptions textbook(int n, double alpha = 0.1) {
  DynaQOptions o;
  o.alpha = alpha;
  o.gamma = 0.95;
  o.exploration = ExplorationOptions::epsilon_greedy(0.1);
  o.planning_steps = n;
  return o;
}

TrainOptions on_maze(const TabularMdp& mdp, int episodes, std::uint64_t seed, int horizon) {
  TrainOptions t;
  t.episodes = episodes;
  t.seed = seed;
  t.oracle = &mdp;
  t.eval_horizon = horizon;
  return t;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(tabular_maze)

// Enumerating a deterministic environment gives exactly the table FrozenLake
// states itself; a slippery lake is refused.
BOOST_AUTO_TEST_CASE(from_environment_matches_the_frozen_lake_table) {
  FrozenLakeOptions options;
  options.slippery = false;
  const FrozenLakeEnv env(FrozenLakeMap::named("8x8"), options);
  const TabularMdp a = TabularMdp::from_frozen_lake(env);
  const TabularMdp b = TabularMdp::from_environment(env, env.num_states());
  BOOST_TEST(b.start_state() == a.start_state());
  for (int s = 0; s < a.num_states(); ++s) {
    BOOST_TEST(b.is_goal(s) == a.is_goal(s));
    for (int x = 0; x < 4; ++x) {
      const auto& oa = a.outcomes(s, x);
      const auto& ob = b.outcomes(s, x);
      BOOST_TEST_REQUIRE(ob.size() == 1u);
      BOOST_TEST(ob[0].next_state == oa[0].next_state);
      BOOST_TEST(ob[0].reward == oa[0].reward);
      BOOST_TEST(ob[0].terminated == oa[0].terminated);
    }
  }
  options.slippery = true;
  const FrozenLakeEnv slippery(FrozenLakeMap::named("8x8"), options);
  BOOST_CHECK_THROW(TabularMdp::from_environment(slippery, 64), Error);
  BOOST_CHECK_THROW(TabularMdp::from_environment(env, 10), Error);  // states out of range
}

BOOST_AUTO_TEST_CASE(from_environment_of_mazes_uses_the_current_walls) {
  const GridMazeEnv dyna = make_maze("dyna-maze");
  const TabularMdp mdp = TabularMdp::from_environment(dyna, dyna.num_states());
  BOOST_TEST(mdp.start_state() == 18);
  BOOST_TEST(mdp.is_goal(8));
  BOOST_TEST(shortest_success_steps(mdp, 100).value() == 14);
  BOOST_TEST(optimal_success_probability(mdp, 14) == 1.0);
  BOOST_TEST(optimal_success_probability(mdp, 13) == 0.0);
  for (int k = 2; k <= 3; ++k) {
    const GridMazeEnv m = make_maze("dyna-maze-k" + std::to_string(k));
    BOOST_TEST(
        shortest_success_steps(TabularMdp::from_environment(m, m.num_states()), 1000).value() ==
        13 * k + 1);
  }
  GridMazeEnv blocking = make_maze("blocking-maze");
  BOOST_TEST(shortest_success_steps(TabularMdp::from_environment(blocking, 54), 100).value() == 10);
  blocking.reset(0);
  Vec left(1);
  left(0) = lookahead::kMazeLeft;
  for (int i = 0; i < 1000; ++i) blocking.step(left);
  BOOST_TEST(shortest_success_steps(TabularMdp::from_environment(blocking, 54), 100).value() == 16);
  BOOST_TEST(blocking.total_steps() == 1000);  // enumeration steps clones only
}

// Figure 8.2's effect, asserted with margin. Measured (seeds 0..9): episode 2
// takes a median of 297.5 steps with n = 0 and 37 with n = 50; after 50
// episodes all 10 n = 50 greedy policies reach the goal within 16 steps.
BOOST_AUTO_TEST_CASE(planning_shortens_the_second_episode_of_the_dyna_maze) {
  const GridMazeEnv maze = make_maze("dyna-maze");
  const TabularMdp mdp = TabularMdp::from_environment(maze, maze.num_states());
  std::vector<int> second_q, second_dyna;
  int near_optimal = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    GridMazeEnv env = maze;
    DynaQAgent q(54, 4, textbook(0), seed);
    const auto rq = train(q, env, on_maze(mdp, 50, seed, 16));
    GridMazeEnv env2 = maze;
    DynaQAgent d(54, 4, textbook(50), seed);
    const auto rd = train(d, env2, on_maze(mdp, 50, seed, 16));
    BOOST_TEST(rq.episodes[0].steps == rd.episodes[0].steps);  // Q is 0 until the first goal
    second_q.push_back(rq.episodes[1].steps);
    second_dyna.push_back(rd.episodes[1].steps);
    near_optimal += rd.episodes.back().greedy_success == 1.0 ? 1 : 0;
  }
  BOOST_TEST_MESSAGE("episode 2 median steps: n = 0 "
                     << median(second_q) << ", n = 50 " << median(second_dyna)
                     << "; n = 50 near-optimal " << near_optimal << " of 10");
  BOOST_TEST(median(second_dyna) * 5 < median(second_q));
  BOOST_TEST(near_optimal >= 8);
}

// Example 8.4 on the k = 2 maze with alpha = 1 (exact on a deterministic
// maze): prioritized sweeping reaches a greedy policy within 20% of the
// shortest path with far fewer value updates than Dyna-Q. Measured (seeds
// 0..4): medians 22008 against 610; asserted at the factor 5.
BOOST_AUTO_TEST_CASE(prioritized_sweeping_needs_fewer_updates_on_a_scaled_maze) {
  const GridMazeEnv maze = make_maze("dyna-maze-k2");
  const TabularMdp mdp = TabularMdp::from_environment(maze, maze.num_states());
  const int horizon = static_cast<int>(1.2 * 27);
  std::vector<double> dyna, ps;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    TrainOptions t = on_maze(mdp, 1000, seed, horizon);
    t.stop_when_optimal = true;
    GridMazeEnv env = maze;
    DynaQAgent d(mdp.num_states(), 4, textbook(5, 1.0), seed);
    dyna.push_back(static_cast<double>(train(d, env, t).updates_to_optimal.value_or(1e12)));
    PrioritizedSweepingOptions o;
    o.alpha = 1.0;
    o.gamma = 0.95;
    o.exploration = ExplorationOptions::epsilon_greedy(0.1);
    o.planning_steps = 5;
    GridMazeEnv env2 = maze;
    PrioritizedSweepingAgent p(mdp.num_states(), 4, o, seed);
    ps.push_back(static_cast<double>(train(p, env2, t).updates_to_optimal.value_or(1e12)));
  }
  BOOST_TEST_MESSAGE("k = 2 updates to near-optimal: Dyna-Q median "
                     << median(dyna) << ", prioritized sweeping " << median(ps));
  BOOST_TEST(median(ps) * 5 < median(dyna));
}

BOOST_AUTO_TEST_CASE(run_to_empty_sweeps_until_the_queue_is_empty) {
  GridMazeEnv maze = make_maze("dyna-maze");
  const TabularMdp mdp = TabularMdp::from_environment(maze, maze.num_states());
  PrioritizedSweepingOptions o;
  o.alpha = 1.0;
  o.gamma = 0.95;
  o.exploration = ExplorationOptions::epsilon_greedy(0.1);
  o.planning_steps = 1;
  o.run_to_empty = true;
  PrioritizedSweepingAgent agent(mdp.num_states(), 4, o, 3);
  Vec action(1);
  int s = static_cast<int>(maze.reset(0)(0));
  std::int64_t most = 0;
  for (int t = 0; t < 3000; ++t) {
    const int a = agent.act(s);
    action(0) = a;
    const auto step = maze.step(action);
    const int next = static_cast<int>(step.observation(0));
    const std::int64_t before = agent.value_updates();
    agent.observe({s, a, step.reward, next, step.terminated});
    most = std::max(most, agent.value_updates() - before);
    BOOST_TEST_REQUIRE(agent.queued() == 0u);  // swept to the end, whatever the budget
    s = step.terminated ? static_cast<int>(maze.reset(0)(0)) : next;
  }
  BOOST_TEST(most > 1);  // more than planning_steps backups after some step
  // The swept values make the greedy policy the 14-step path.
  BOOST_TEST(policy_success_probability(mdp, agent.greedy_policy(), 14) == 1.0);
  o.theta = 0.0;
  BOOST_CHECK_THROW(PrioritizedSweepingAgent(mdp.num_states(), 4, o, 3), Error);
}

BOOST_AUTO_TEST_SUITE_END()
