// The shared pUCT/Gumbel tree: reuse between moves keeps the chosen
// subtree's statistics, B trees searched together with batched leaf
// evaluation equal B separate searches, the hot loop does not allocate per
// node, and bad models or inputs are clear errors.
#include <boost/test/unit_test.hpp>

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/gumbel.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

#include "hash_model.hpp"
#include "search_test_support.hpp"

#include "../../malloc_counter.hpp"

using namespace lookahead;
using namespace lookahead::search;
using namespace lookahead::search::test;

namespace {

int sum(const std::vector<int>& v) {
  return std::accumulate(v.begin(), v.end(), 0);
}

bool message_has(const Error& e, const std::string& part) {
  return std::string(e.what()).find(part) != std::string::npos;
}

// A model with no actions, as a misconfigured wrapper might report.
class NoActionModel final : public SearchModel {
 public:
  std::string name() const override { return "NoActionModel"; }
  int num_actions() const override { return 0; }
  void begin_search() override {}
  void initial_inference_from_observation(const Vec&, Inference& out) override {
    out = {0, 0.0, false, 0.0, {}};
  }
  void recurrent_inference(StateHandle, int, Inference& out) override {
    out = {0, 0.0, false, 0.0, {}};
  }
};

// Answers the root well and every transition with a NaN reward.
class NanRewardModel final : public SearchModel {
 public:
  std::string name() const override { return "NanRewardModel"; }
  int num_actions() const override { return 2; }
  void begin_search() override {}
  void initial_inference_from_observation(const Vec&, Inference& out) override {
    out = {0, 0.0, false, 0.0, {0.5, 0.5}};
  }
  void recurrent_inference(StateHandle, int, Inference& out) override {
    out = {1, std::nan(""), false, 0.0, {0.5, 0.5}};
  }
};

// A batched tree's result against the same search run alone: equal to the
// last bit.
void check_same_result(const SearchResult& r, const SearchResult& t) {
  BOOST_TEST(r.action == t.action);
  BOOST_TEST(r.visit_counts == t.visit_counts, boost::test_tools::per_element());
  BOOST_TEST(r.q_values == t.q_values, boost::test_tools::per_element());
  BOOST_TEST(r.policy == t.policy, boost::test_tools::per_element());
  BOOST_TEST(r.root_prior == t.root_prior, boost::test_tools::per_element());
  BOOST_TEST(r.root_value == t.root_value);
  BOOST_TEST(r.nodes == t.nodes);
  BOOST_TEST(r.max_depth == t.max_depth);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_search_prior_tree)

BOOST_AUTO_TEST_CASE(reuse_keeps_the_chosen_subtree_statistics) {
  auto env = make_cartpole();
  env->reset(3);
  SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = 20, .seed = 5});
  Puct puct({.simulations = 300,
             .discount = 1.0,
             .dirichlet_fraction = 0.0,
             .seed = 2,
             .reuse_tree = true});
  const SearchResult first = puct.search(model, *env);
  BOOST_TEST(!puct.last_search_reused());
  BOOST_TEST(sum(first.visit_counts) == 300);
  const int kept_visits = first.visit_counts[static_cast<std::size_t>(first.action)];
  BOOST_TEST_REQUIRE(kept_visits > 1);
  puct.advance(first.action);
  Vec a(1);
  a(0) = first.action;
  env->step(a);
  const SearchResult second = puct.search(model, *env);
  BOOST_TEST(puct.last_search_reused());
  // The kept child's own first visit expanded it; every later visit went on
  // to one of its children, which are now the root's: N_a - 1 kept + 300 new.
  BOOST_TEST(sum(second.visit_counts) == kept_visits - 1 + 300);
  BOOST_TEST(second.nodes > first.nodes / 4);
  // Depths still come out of the compacted pool (children after parents).
  const TreeShape shape = puct.tree_shape();
  BOOST_TEST(shape.nodes_per_depth[0] == 1);
  BOOST_TEST(shape.visits_per_depth[0] == kept_visits - 1 + 300 + 1);

  // Without reuse (or when the state does not match) the tree starts afresh.
  Puct fresh({.simulations = 300, .discount = 1.0, .dirichlet_fraction = 0.0, .seed = 2});
  fresh.search(model, *env);
  fresh.advance(0);
  const SearchResult again = fresh.search(model, *env);
  BOOST_TEST(!fresh.last_search_reused());
  BOOST_TEST(sum(again.visit_counts) == 300);
  puct.advance(0);
  env->reset(99);  // not the kept child's state
  const SearchResult other = puct.search(model, *env);
  BOOST_TEST(!puct.last_search_reused());
  BOOST_TEST(sum(other.visit_counts) == 300);
}

BOOST_AUTO_TEST_CASE(reuse_in_a_closed_loop_episode) {
  auto env = make_cartpole();
  SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 7});
  Puct puct({.simulations = 100,
             .discount = 1.0,
             .dirichlet_fraction = 0.0,
             .seed = 1,
             .reuse_tree = true});
  const EpisodeResult ep = run_episode(puct, model, *env, 42, 200);
  BOOST_TEST_MESSAGE("pUCT with tree reuse, 100 simulations: " << ep.steps << " steps");
  BOOST_TEST(ep.steps == 200);
  BOOST_TEST(puct.last_search_reused());
}

BOOST_AUTO_TEST_CASE(batched_trees_equal_separate_searches) {
  const int trees = 5;
  std::vector<PuctOptions> options;
  for (int i = 0; i < trees; ++i)
    options.push_back({.simulations = 120 + 10 * i,
                       .discount = 0.95,
                       .dirichlet_alpha = 0.3,
                       .dirichlet_fraction = 0.25,
                       .temperature = i % 2 == 0 ? 0.0 : 1.0,
                       .seed = 100 + static_cast<std::uint64_t>(i)});
  std::vector<Vec> observations;
  for (int i = 0; i < trees; ++i) observations.push_back(Vec::Constant(2, 0.1 * i));
  HashModel batched_model(3);
  BatchedPuct batched(options);
  const std::vector<SearchResult> together =
      batched.search_from_observations(batched_model, observations);
  BOOST_TEST(batched.batch_calls() == 160);  // the largest budget: one call per simulation
  BOOST_TEST(batched_model.batch_calls() == 160);
  for (int i = 0; i < trees; ++i) {
    HashModel model(3);
    Puct alone(options[static_cast<std::size_t>(i)]);
    const SearchResult r =
        alone.search_from_observation(model, observations[static_cast<std::size_t>(i)]);
    const SearchResult& t = together[static_cast<std::size_t>(i)];
    check_same_result(r, t);
  }
  BOOST_CHECK_THROW(
      batched.search_from_observations(batched_model, std::span(observations).first(2)), Error);
  BOOST_CHECK_THROW(BatchedPuct(std::vector<PuctOptions>{}), Error);
  BOOST_CHECK_THROW(BatchedPuct({PuctOptions{.simulations = 0}}), Error);
}

BOOST_AUTO_TEST_CASE(batched_gumbel_trees_equal_separate_searches) {
  // Five Gumbel searches with their own seeds, budgets, interiors and
  // considered actions, searched together: each tree's result and root
  // statistics equal its own GumbelSearch to the last bit.
  const int trees = 5;
  std::vector<GumbelOptions> options;
  for (int i = 0; i < trees; ++i)
    options.push_back({.simulations = 16 + 8 * i,
                       .max_considered_actions = i == 3 ? 2 : 16,
                       .discount = 0.95,
                       .interior = i % 2 ? GumbelInterior::Puct : GumbelInterior::Deterministic,
                       .seed = 200 + static_cast<std::uint64_t>(i)});
  std::vector<Vec> observations;
  for (int i = 0; i < trees; ++i) observations.push_back(Vec::Constant(2, 0.1 * i));
  HashModel batched_model(3);
  BatchedGumbel batched(options);
  const std::vector<SearchResult> together =
      batched.search_from_observations(batched_model, observations);
  BOOST_TEST(batched.batch_calls() == 48);  // the largest budget
  for (int i = 0; i < trees; ++i) {
    HashModel model(3);
    GumbelSearch alone(options[static_cast<std::size_t>(i)]);
    const SearchResult r =
        alone.search_from_observation(model, observations[static_cast<std::size_t>(i)]);
    const SearchResult& t = together[static_cast<std::size_t>(i)];
    check_same_result(r, t);
    BOOST_TEST(alone.root_stats().survivors == batched.root_stats(i).survivors,
               boost::test_tools::per_element());
  }
  BOOST_CHECK_THROW(
      batched.search_from_observations(batched_model, std::span(observations).first(2)), Error);
  BOOST_CHECK_THROW(batched.root_stats(5), Error);
  BOOST_CHECK_THROW(BatchedGumbel(std::vector<GumbelOptions>{}), Error);
  BOOST_CHECK_THROW(BatchedGumbel({GumbelOptions{.simulations = 0}}), Error);
}

BOOST_AUTO_TEST_CASE(batched_trees_over_the_simulator) {
  // Environments as roots, through the default initial_inference_batch.
  auto env = make_cartpole();
  std::vector<std::unique_ptr<Environment>> roots;
  std::vector<const Environment*> views;
  for (int i = 0; i < 3; ++i) {
    roots.push_back(env->clone());
    roots.back()->reset(10 + static_cast<std::uint64_t>(i));
    views.push_back(roots.back().get());
  }
  SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = 10, .seed = 1});
  BatchedPuct batched(std::vector<PuctOptions>(3, PuctOptions{.simulations = 50, .discount = 1.0}));
  const auto results = batched.search(model, views);
  BOOST_TEST_REQUIRE(results.size() == 3u);
  for (const SearchResult& r : results) BOOST_TEST(sum(r.visit_counts) == 50);
}

BOOST_AUTO_TEST_CASE(the_hot_loop_does_not_allocate_per_node) {
#if LOOKAHEAD_COUNT_MALLOC
  HashModel model(4);
  const Vec obs = Vec::Constant(3, 0.5);
  Puct puct({.simulations = 4000, .discount = 0.99, .seed = 4});
  GumbelSearch gumbel({.simulations = 4000, .discount = 0.99, .seed = 4});
  puct.search_from_observation(model, obs);  // warm-up: the pools and the arena grow once
  gumbel.search_from_observation(model, obs);
  std::size_t before = g_mallocs;
  const SearchResult r = puct.search_from_observation(model, obs);
  const std::size_t puct_allocations = g_mallocs - before;
  before = g_mallocs;
  const SearchResult g = gumbel.search_from_observation(model, obs);
  const std::size_t gumbel_allocations = g_mallocs - before;
  BOOST_TEST_MESSAGE("allocations per 4000-simulation search: pUCT "
                     << puct_allocations << ", Gumbel " << gumbel_allocations);
  BOOST_TEST(r.nodes > 4000);
  BOOST_TEST(g.nodes > 4000);
  // The result's vectors and the Gumbel root's bookkeeping only: none per node.
  BOOST_TEST(puct_allocations <= 12u);
  BOOST_TEST(gumbel_allocations <= 40u);
#else
  BOOST_TEST_MESSAGE("malloc counting is off under the sanitizers");
#endif
}

BOOST_AUTO_TEST_CASE(refactored_searches_match_the_searches_before_the_shared_tree) {
  // Root visit counts recorded from Puct and GumbelSearch as they were before
  // they shared detail::PriorTree (same model, options and seeds): the
  // refactor changed the storage, not a single draw or score.
  HashModel model(4);
  const Vec obs = Vec::Constant(3, 0.25);
  const std::vector<std::vector<int>> puct_visits{
      {11, 14, 6, 469}, {9, 21, 6, 464}, {9, 20, 6, 465}};
  for (int seed = 0; seed < 3; ++seed) {
    Puct p({.simulations = 500,
            .discount = 0.97,
            .unvisited_value = seed == 1 ? UnvisitedValue::ParentMean : UnvisitedValue::Zero,
            .temperature = 1.0,
            .seed = static_cast<std::uint64_t>(seed)});
    const SearchResult r = p.search_from_observation(model, obs);
    BOOST_TEST(r.visit_counts == puct_visits[static_cast<std::size_t>(seed)],
               boost::test_tools::per_element());
    BOOST_TEST(r.action == 3);
    BOOST_TEST(r.nodes == 2005);
    BOOST_TEST(r.max_depth == (seed == 1 ? 12 : 18));
    for (int interior = 0; interior < 2; ++interior) {
      GumbelSearch g({.simulations = 64,
                      .max_considered_actions = 4,
                      .discount = 0.97,
                      .interior = interior ? GumbelInterior::Puct : GumbelInterior::Deterministic,
                      .per_node_normalization = seed == 2,
                      .seed = static_cast<std::uint64_t>(seed)});
      const SearchResult gr = g.search_from_observation(model, obs);
      BOOST_TEST(gr.visit_counts == (std::vector<int>{8, 24, 8, 24}),
                 boost::test_tools::per_element());
      BOOST_TEST(gr.nodes == 261);
      BOOST_TEST(gr.max_depth == (interior == 1 ? 8 : (seed == 2 ? 13 : 10)));
    }
  }
}

BOOST_AUTO_TEST_CASE(bad_models_and_inputs_are_errors) {
  NoActionModel none;
  Puct puct({.simulations = 4});
  try {
    puct.search_from_observation(none, Vec::Zero(1));
    BOOST_FAIL("an empty action set must throw");
  } catch (const Error& e) {
    BOOST_TEST(message_has(e, "NoActionModel"));
  }
  GumbelSearch gumbel({.simulations = 4});
  BOOST_CHECK_THROW(gumbel.search_from_observation(none, Vec::Zero(1)), Error);
  BatchedPuct batched({PuctOptions{.simulations = 4}});
  const std::vector<Vec> one{Vec::Zero(1)};
  BOOST_CHECK_THROW(batched.search_from_observations(none, one), Error);

  NanRewardModel nan;
  try {
    puct.search_from_observation(nan, Vec::Zero(1));
    BOOST_FAIL("a NaN reward must throw");
  } catch (const Error& e) {
    BOOST_TEST(message_has(e, "NanRewardModel: reward = nan"));
  }
  BOOST_CHECK_THROW(batched.search_from_observations(nan, one), Error);
  BOOST_CHECK_THROW(Puct({.simulations = -3}), Error);
  BOOST_CHECK_THROW(GumbelSearch({.simulations = 0}), Error);
  BOOST_CHECK_THROW(Puct({.temperature = -0.1}), Error);
}

BOOST_AUTO_TEST_SUITE_END()
