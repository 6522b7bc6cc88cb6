// The UCT target: CartPole-v1 to the 500-step limit with at most 200
// simulations per move and bounded rollouts, on 5 of 5 seeds (about 20 s).
//
// Why the earlier setting (c = 20, one 50-step rollout per leaf) held only 3
// of 5: the two failures drove the cart off the track (x = -2.41). A random
// rollout from a balanced state lasts about 20 steps with a spread of about
// 10, so one rollout per leaf cannot tell apart children whose expected
// survival differs by a step or two; the slow drift of the cart is buried in
// that noise. Averaging 16 rollouts per leaf cuts the standard error by 4,
// and c = 30 matches the spread of returns that are step counts (sqrt 2 is
// the constant of returns in [0, 1]). Measured: 8 rollouts per leaf held
// 10 of 10 seeds here but 4 of 5 through `lookahead search --seed 42`; 16
// held 10 of 10 and 5 of 5.
#include <boost/test/unit_test.hpp>

#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

#include "search_test_support.hpp"

using namespace lookahead;
using namespace lookahead::search;
using namespace lookahead::search::test;

BOOST_AUTO_TEST_SUITE(rl_search_uct_cartpole)

BOOST_AUTO_TEST_CASE(reaches_the_time_limit_on_five_of_five_seeds) {
  auto env = make_cartpole();
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    SimulatorModel model(
        *env, {.discount = 1.0, .rollout_depth = 50, .rollouts_per_leaf = 16, .seed = seed + 7});
    Uct uct({.simulations = 200, .exploration = 30.0, .discount = 1.0, .seed = seed});
    const EpisodeResult ep = run_episode(uct, model, *env, 42 + seed, 500);
    BOOST_TEST_MESSAGE("UCT CartPole-v1, 200 simulations, 16 rollouts of 50 per leaf, c = 30, seed "
                       << seed << ": " << ep.steps << " steps");
    BOOST_TEST(ep.steps == 500);
    BOOST_TEST(ep.truncated);
  }
}

BOOST_AUTO_TEST_SUITE_END()
