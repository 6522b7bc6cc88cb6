// Naive depth search (exact call count, equal to exhaustive enumeration of
// every action sequence, the optimal action on the known MDP), the prior as a
// searcher, and the factory that switches between all of them.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/depth_search.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/prior_policy.hpp>
#include <lookahead/rl/search/sampling.hpp>
#include <lookahead/rl/search/search_factory.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

#include "search_test_support.hpp"

using namespace lookahead;
using namespace lookahead::search;
using namespace lookahead::search::test;

namespace {

// A b-ary tree of unbounded depth whose node ids are id·b + a + 1; rewards and
// leaf values are fixed pseudo-random functions of the id. With `cut`, nodes
// whose id is a multiple of 7 are terminal.
class FullTreeModel final : public SearchModel {
 public:
  FullTreeModel(int branching, bool cut) : b_(branching), cut_(cut) {}
  std::string name() const override { return "FullTreeModel"; }
  int num_actions() const override { return b_; }
  void begin_search() override { ids_.clear(); }
  void initial_inference_from_observation(const Vec& /*observation*/, Inference& out) override {
    ids_.assign(1, 0);
    fill(0, 0, out);
  }
  void recurrent_inference(StateHandle state, int action, Inference& out) override {
    ++calls_;
    const long long id = ids_.at(static_cast<std::size_t>(state)) * b_ + action + 1;
    ids_.push_back(id);
    fill(static_cast<StateHandle>(ids_.size() - 1), id, out);
  }
  long long calls() const { return calls_; }

  static double reward(long long id) {
    return Rng(static_cast<std::uint64_t>(id) * 7919 + 17).uniform();
  }
  static double value(long long id) {
    return 3.0 * Rng(static_cast<std::uint64_t>(id) + 99991).uniform();
  }
  bool terminal(long long id) const { return cut_ && id > 0 && id % 7 == 0; }

 private:
  void fill(StateHandle state, long long id, Inference& out) {
    out.state = state;
    out.reward = id == 0 ? 0.0 : reward(id);
    out.terminal = terminal(id);
    out.value = out.terminal ? 0.0 : value(id);
    out.prior.assign(static_cast<std::size_t>(b_), 1.0 / b_);
  }
  int b_;
  bool cut_;
  std::vector<long long> ids_;
  long long calls_ = 0;
};

// The reference: every action sequence of length d enumerated as a base-b
// number, scored by its discounted rewards plus the discounted leaf value
// (cut short at a terminal), the best score per first action.
std::vector<double> exhaustive_first_action_values(const FullTreeModel& model, int b, int d,
                                                   double gamma) {
  std::vector<double> best(static_cast<std::size_t>(b), -1e300);
  long long sequences = 1;
  for (int i = 0; i < d; ++i) sequences *= b;
  for (long long code = 0; code < sequences; ++code) {
    std::vector<int> seq(static_cast<std::size_t>(d));
    long long c = code;
    for (int i = d - 1; i >= 0; --i) {
      seq[static_cast<std::size_t>(i)] = static_cast<int>(c % b);
      c /= b;
    }
    long long id = 0;
    double ret = 0.0;
    double weight = 1.0;
    bool ended = false;
    for (int i = 0; i < d; ++i) {
      id = id * b + seq[static_cast<std::size_t>(i)] + 1;
      ret += weight * FullTreeModel::reward(id);
      weight *= gamma;
      if (model.terminal(id)) {
        ended = true;
        break;
      }
    }
    if (!ended) ret += weight * FullTreeModel::value(id);
    double& slot = best[static_cast<std::size_t>(seq[0])];
    slot = std::max(slot, ret);
  }
  return best;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_search_depth)

BOOST_AUTO_TEST_CASE(makes_exactly_the_full_width_number_of_model_calls) {
  for (const int b : {2, 3, 4}) {
    for (int d = 1; d <= 5; ++d) {
      FullTreeModel model(b, false);
      DepthSearch search({.depth = d, .discount = 0.9});
      const SearchResult r = search.search_from_observation(model, Vec::Zero(1));
      long long expected = 0;
      long long level = 1;
      for (int i = 1; i <= d; ++i) expected += (level *= b);
      BOOST_TEST(model.calls() == expected);
      BOOST_TEST(search.model_calls() == expected);
      BOOST_TEST(r.simulations == expected);
      BOOST_TEST(r.max_depth == d);
      const TreeShape shape = search.tree_shape();
      BOOST_TEST(shape.full_width_nodes == expected + 1);
      BOOST_TEST(shape.full_width_depth == d);
      BOOST_TEST(shape.nodes_per_depth.back() == level);  // b^d leaves
      // Each root action's subtree: sum_{i=0..d-1} b^i calls.
      BOOST_TEST(r.visit_counts[0] * b == expected);
    }
  }
}

BOOST_AUTO_TEST_CASE(equals_exhaustive_evaluation_of_every_sequence) {
  for (const bool cut : {false, true}) {
    for (const int b : {2, 3}) {
      for (int d = 1; d <= 5; ++d) {
        FullTreeModel model(b, cut);
        DepthSearch search({.depth = d, .discount = 0.95});
        const SearchResult r = search.search_from_observation(model, Vec::Zero(1));
        const std::vector<double> ref = exhaustive_first_action_values(model, b, d, 0.95);
        int best = 0;
        for (int a = 0; a < b; ++a) {
          BOOST_TEST(std::fabs(r.q_values[static_cast<std::size_t>(a)] -
                               ref[static_cast<std::size_t>(a)]) < 1e-12);
          if (ref[static_cast<std::size_t>(a)] > ref[static_cast<std::size_t>(best)]) best = a;
        }
        BOOST_TEST(r.action == best);
        BOOST_TEST(std::fabs(r.root_value - ref[static_cast<std::size_t>(best)]) < 1e-12);
        BOOST_TEST(r.policy[static_cast<std::size_t>(best)] == 1.0);
        // Terminal states are not expanded, so the cut tree needs fewer calls.
        if (cut && d >= 4) BOOST_TEST(r.simulations < search.tree_shape().full_width_nodes - 1);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(returns_the_optimal_action_on_the_known_mdp) {
  // Depth 1 scores the arms by r + γ·V with the true values: 0.81 vs 0.65.
  // Depth 2 reaches the terminal leaves: max over them gives the same; depth
  // 3 makes no further calls because every depth-2 state is terminal.
  for (const int d : {1, 2, 3}) {
    ToyTreeModel model(ToyTreeModel::Leaf::TrueValue);
    DepthSearch search({.depth = d, .discount = kToyDiscount});
    const SearchResult r = search.search_from_observation(model, Vec::Zero(1));
    BOOST_TEST(r.action == kToyBestArm);
    BOOST_TEST(std::fabs(r.root_value - kToyBestValue) < 1e-12);
    BOOST_TEST(std::fabs(r.q_values[1] - 0.65) < 1e-12);
    BOOST_TEST(model.calls() == (d == 1 ? 2 : 6));
  }
}

BOOST_AUTO_TEST_CASE(epsilon_randomises_the_action) {
  ToyTreeModel model(ToyTreeModel::Leaf::TrueValue);
  DepthSearch greedy({.depth = 2, .discount = kToyDiscount, .epsilon = 0.0, .seed = 1});
  DepthSearch random({.depth = 2, .discount = kToyDiscount, .epsilon = 1.0, .seed = 1});
  int worse = 0;
  for (int i = 0; i < 400; ++i) {
    BOOST_TEST(greedy.search_from_observation(model, Vec::Zero(1)).action == kToyBestArm);
    worse += random.search_from_observation(model, Vec::Zero(1)).action != kToyBestArm;
  }
  BOOST_TEST(std::abs(worse - 200) < 40);  // binomial(400, 1/2): sd 10
}

BOOST_AUTO_TEST_CASE(cartpole_needs_a_leaf_value_that_sees_the_track) {
  // Leaf values from random rollouts (or none) keep the pole up but not the
  // cart on the track: depth 6 (126 calls per move) fails by drift after
  // about 130 steps. A heuristic leaf value that penalises |x| and |θ| holds
  // the 500-step limit at depth 4 (30 calls per move).
  auto env = make_cartpole();
  {
    SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = 10, .seed = 1});
    DepthSearch search({.depth = 6, .discount = 1.0, .seed = 1});
    const EpisodeResult ep = run_episode(search, model, *env, 42, 500);
    BOOST_TEST_MESSAGE("depth-6 search, rollouts of 10, CartPole-v1: " << ep.steps << " steps");
    BOOST_TEST(ep.steps > 100);
  }
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    SimulatorModel model(
        *env, {.discount = 1.0, .seed = seed, .value_function = [](const Environment& e) {
                 const Vec s = e.state();
                 return 2.0 - std::pow(s(0) / 2.4, 2) - std::pow(s(2) / 0.2095, 2);
               }});
    DepthSearch search({.depth = 4, .discount = 1.0, .seed = seed});
    const EpisodeResult ep = run_episode(search, model, *env, 42 + seed, 500);
    BOOST_TEST_MESSAGE("depth-4 search, heuristic leaf value, CartPole-v1 seed "
                       << seed << ": " << ep.steps << " steps");
    BOOST_TEST(ep.steps == 500);
  }
}

BOOST_AUTO_TEST_CASE(bad_input_is_an_error) {
  auto throws_naming = [](DepthSearchOptions o, const std::string& field) {
    try {
      o.validate();
    } catch (const Error& e) {
      return std::string(e.what()).find(field) != std::string::npos;
    }
    return false;
  };
  BOOST_TEST(throws_naming({.depth = 0}, "depth = 0"));
  BOOST_TEST(throws_naming({.discount = -1.0}, "discount = -1"));
  BOOST_TEST(throws_naming({.epsilon = 2.0}, "epsilon = 2"));
  BOOST_TEST(throws_naming({.max_model_calls = 0}, "max_model_calls = 0"));
  FullTreeModel model(2, false);
  DepthSearch huge({.depth = 40});
  try {
    huge.search_from_observation(model, Vec::Zero(1));
    BOOST_FAIL("expected an Error");
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()).find("max_model_calls") != std::string::npos);
  }
  BOOST_TEST(model.calls() == 0);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(rl_search_prior_policy)

namespace {
class FixedPriorModel final : public SearchModel {
 public:
  std::string name() const override { return "FixedPriorModel"; }
  int num_actions() const override { return 3; }
  void begin_search() override {}
  void initial_inference_from_observation(const Vec&, Inference& out) override {
    out = {0, 0.0, false, 1.5, {0.2, 0.5, 0.3}};
  }
  void recurrent_inference(StateHandle, int, Inference&) override {
    throw Error("FixedPriorModel: the prior policy must not search");
  }
};
}  // namespace

BOOST_AUTO_TEST_CASE(argmax_and_temperature) {
  FixedPriorModel model;
  PriorPolicy greedy;
  const SearchResult r = greedy.search_from_observation(model, Vec::Zero(1));
  BOOST_TEST(r.action == 1);
  BOOST_TEST(r.root_value == 1.5);
  BOOST_TEST(r.policy == (std::vector<double>{0.2, 0.5, 0.3}));
  BOOST_TEST(r.simulations == 0);
  BOOST_TEST(greedy.tree_shape().nodes == 1);
  // τ = 1 samples the prior itself: 6000 draws, counts within 5 sd.
  PriorPolicy sampler({.temperature = 1.0, .seed = 4});
  std::vector<int> counts(3, 0);
  for (int i = 0; i < 6000; ++i)
    ++counts[static_cast<std::size_t>(sampler.search_from_observation(model, Vec::Zero(1)).action)];
  const double expected[] = {0.2, 0.5, 0.3};
  for (std::size_t a = 0; a < 3; ++a)
    BOOST_TEST(std::fabs(counts[a] - 6000 * expected[a]) <
               5.0 * std::sqrt(6000 * expected[a] * (1 - expected[a])));
  BOOST_CHECK_THROW(PriorPolicy({.temperature = -1.0}), Error);
  const std::vector<double> sharp = tempered_distribution(std::vector<double>{0.2, 0.5, 0.3}, 0.5);
  BOOST_TEST(std::fabs(sharp[1] - 0.25 / (0.04 + 0.25 + 0.09)) < 1e-12);
}

BOOST_AUTO_TEST_CASE(factory_switches_between_every_searcher) {
  for (const std::string name : {"uct", "puct", "gumbel", "depth", "naive", "prior"}) {
    SearchConfig config;
    config.algorithm = parse_search_algorithm(name);
    config.uct.discount = kToyDiscount;
    config.puct.discount = kToyDiscount;
    config.gumbel.discount = kToyDiscount;
    config.depth.discount = kToyDiscount;
    config.depth.depth = 2;
    const std::unique_ptr<TreeSearch> search = make_search(config);
    BOOST_TEST(search->name() == (name == "naive" ? std::string("depth") : name));
    ToyTreeModel model(ToyTreeModel::Leaf::TrueValue);
    const SearchResult r = search->search_from_observation(model, Vec::Zero(1));
    // Every search finds the better arm; the uniform prior alone cannot.
    if (name != "prior") BOOST_TEST(r.action == kToyBestArm);
  }
  try {
    parse_search_algorithm("alphabeta");
    BOOST_FAIL("expected an Error");
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()).find("'alphabeta'") != std::string::npos);
  }
  SearchConfig bad;
  bad.algorithm = SearchAlgorithm::Gumbel;
  bad.gumbel.simulations = 0;
  BOOST_CHECK_THROW(make_search(bad), Error);
}

BOOST_AUTO_TEST_SUITE_END()
