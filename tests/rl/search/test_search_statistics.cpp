// Measurements for the task's questions: the root value's spread over seeds
// as simulations grow (Q3), and the asymmetric tree of UCT / pUCT against a
// full-width search of the same node count (Q9).
#include <boost/test/unit_test.hpp>

#include <numeric>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/search_statistics.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

#include "search_test_support.hpp"

using namespace lookahead;
using namespace lookahead::search;
using namespace lookahead::search::test;

BOOST_AUTO_TEST_SUITE(rl_search_statistics)

BOOST_AUTO_TEST_CASE(root_value_variance_falls_with_simulations_on_the_toy) {
  const auto run = [](int simulations, std::uint64_t seed) {
    ToyTreeModel model(ToyTreeModel::Leaf::Rollout, seed);
    Uct uct(
        {.simulations = simulations, .exploration = 1.0, .discount = kToyDiscount, .seed = seed});
    return uct.search_from_observation(model, Vec::Zero(1));
  };
  const std::vector<int> counts{1, 10, 100, 1000};
  const std::vector<ValueSpread> rows = root_value_spread(run, counts, 30, 1);
  BOOST_TEST_REQUIRE(rows.size() == counts.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    BOOST_TEST_MESSAGE("UCT toy, " << rows[i].simulations << " simulations over " << rows[i].seeds
                                   << " seeds: root value " << rows[i].mean << " sd "
                                   << rows[i].std_dev << ", action agreement "
                                   << rows[i].action_agreement);
    BOOST_TEST(rows[i].seeds == 30);
    if (i > 0) BOOST_TEST(rows[i].variance < rows[i - 1].variance);
  }
  BOOST_TEST(rows.back().action_agreement == 1.0);
  BOOST_TEST(std::fabs(rows.back().mean - kToyBestValue) < 0.03);
  BOOST_CHECK_THROW(root_value_spread(run, counts, 0), Error);
  const std::vector<int> zero{0};
  BOOST_CHECK_THROW(root_value_spread(run, zero, 3), Error);
}

BOOST_AUTO_TEST_CASE(uct_root_value_spread_on_cartpole) {
  auto env = make_cartpole();
  env->reset(5);
  const std::vector<int> counts{4, 40, 400};
  const std::vector<ValueSpread> rows =
      uct_root_value_spread(*env, {.exploration = 20.0, .discount = 1.0, .seed = 3},
                            {.discount = 1.0, .rollout_depth = 50, .seed = 11}, counts, 12);
  for (const ValueSpread& row : rows)
    BOOST_TEST_MESSAGE("UCT CartPole-v1, " << row.simulations << " simulations over " << row.seeds
                                           << " seeds: root value " << row.mean << " sd "
                                           << row.std_dev << ", action agreement "
                                           << row.action_agreement);
  BOOST_TEST(rows[2].std_dev < rows[0].std_dev);
}

BOOST_AUTO_TEST_CASE(uct_and_puct_grow_asymmetric_trees) {
  // With the nodes a UCT / pUCT tree holds, a full-width tree reaches
  // full_width_depth; the searches go deeper down the lines that look best.
  // On FrozenLake, whose 20-step random rollouts rarely see the goal, the
  // values barely differ and the top of the tree stays nearly full width.
  struct Case {
    const char* env;
    int simulations;
  };
  for (const Case c : {Case{"cartpole", 400}, Case{"frozenlake", 400}}) {
    auto env = make_named(c.env);
    env->reset(0);
    const double gamma = std::string(c.env) == "cartpole" ? 1.0 : 0.95;
    SimulatorModel model(*env, {.discount = gamma, .rollout_depth = 20, .seed = 1});
    Uct uct({.simulations = c.simulations,
             .exploration = gamma == 1.0 ? 20.0 : 0.5,
             .discount = gamma,
             .seed = 1});
    Puct puct(
        {.simulations = c.simulations, .discount = gamma, .dirichlet_fraction = 0.0, .seed = 1});
    for (TreeSearch* search : {static_cast<TreeSearch*>(&uct), static_cast<TreeSearch*>(&puct)}) {
      const TreeShape shape = measure_tree_shape(*search, model, *env);
      std::string histogram;
      for (const int n : shape.nodes_per_depth) histogram += std::to_string(n) + " ";
      BOOST_TEST_MESSAGE(search->name()
                         << " " << c.env << ", " << c.simulations << " simulations: " << shape.nodes
                         << " nodes, depth " << shape.max_depth
                         << " (full width with as many: " << shape.full_width_depth
                         << "; full width to depth " << shape.max_depth << ": "
                         << shape.full_width_nodes << " nodes), nodes per depth " << histogram
                         << ", best root action share " << shape.best_action_visit_share);
      BOOST_TEST(std::accumulate(shape.nodes_per_depth.begin(), shape.nodes_per_depth.end(), 0) ==
                 shape.nodes);
      BOOST_TEST(shape.nodes <= c.simulations + 1);
      BOOST_TEST(shape.nodes_per_depth[0] == 1);
      BOOST_TEST(shape.visits_per_depth[0] == c.simulations);
      BOOST_TEST(shape.max_depth > shape.full_width_depth);
      BOOST_TEST(shape.full_width_nodes > 4LL * shape.nodes);
      BOOST_TEST(shape.best_action_visit_share >= 1.0 / env->action_space().n);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
