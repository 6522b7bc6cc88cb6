// Chance nodes (Stochastic MuZero's afterstates) in the pUCT tree: the
// search's root Q are expectations over the outcomes, E_c[r + γ V], the
// outcomes are visited in proportion to σ (quasi-random sampling), the
// batched search equals the serial one, and the searches that plan over
// deterministic models only, or a malformed chance node, are clear errors.
#include <boost/test/unit_test.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/depth_search.hpp>
#include <lookahead/rl/search/gumbel.hpp>
#include <lookahead/rl/search/puct.hpp>

#include "../../../rl/search/src/prior_tree.hpp"

using namespace lookahead;
using namespace lookahead::search;

namespace {

constexpr double kGamma = 0.9;

// Two actions, three outcomes each, then a decision state the model values
// exactly (its children are never needed: the tests cap the depth at 2).
//   action 0: σ = (0.5, 0.5, 0.0), rewards (1.0, 0.0, -), next values (0.0, 0.4, -)
//   action 1: σ = (0.2, 0.3, 0.5), rewards (0.0, 1.0, 0.2), next values (1.0, 0.0, 0.6)
// Q(0) = 0.5 (1 + 0.9 0) + 0.5 (0 + 0.9 0.4) = 0.68
// Q(1) = 0.2 (0.9) + 0.3 (1) + 0.5 (0.2 + 0.54) = 0.85
constexpr std::array<std::array<double, 3>, 2> kSigma{{{0.5, 0.5, 0.0}, {0.2, 0.3, 0.5}}};
constexpr std::array<std::array<double, 3>, 2> kReward{{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.2}}};
constexpr std::array<std::array<double, 3>, 2> kNext{{{0.0, 0.4, 0.0}, {1.0, 0.0, 0.6}}};

double exact_q(int a) {
  double q = 0.0;
  for (std::size_t c = 0; c < 3; ++c)
    q += kSigma[static_cast<std::size_t>(a)][c] *
         (kReward[static_cast<std::size_t>(a)][c] + kGamma * kNext[static_cast<std::size_t>(a)][c]);
  return q;
}

// States: 0 the root, 1 + a the afterstate of action a, 3 + 3a + c the state
// outcome c leads to.
class ChanceModel final : public SearchModel {
 public:
  explicit ChanceModel(double afterstate_value_error = 0.0) : error_(afterstate_value_error) {}
  std::string name() const override { return "ChanceModel"; }
  int num_actions() const override { return 2; }
  int num_chance_outcomes() const override { return 3; }
  void begin_search() override {}
  void initial_inference_from_observation(const Vec&, Inference& out) override {
    out.state = 0;
    out.reward = 0.0;
    out.terminal = false;
    out.chance = false;
    out.value = 0.0;
    out.prior = {0.5, 0.5};
  }
  void recurrent_inference(StateHandle state, int action, Inference& out) override {
    const auto a = static_cast<std::size_t>(state - 1);
    if (state == 0) {
      out.state = 1 + action;
      out.reward = 0.0;
      out.terminal = false;
      out.chance = true;
      out.value = exact_q(action) + error_;
      const auto& s = kSigma[static_cast<std::size_t>(action)];
      out.prior.assign(s.begin(), s.end());
    } else if (state == 1 || state == 2) {
      const auto c = static_cast<std::size_t>(action);
      out.state = 3 + 3 * (state - 1) + action;
      out.reward = kReward[a][c];
      out.terminal = false;
      out.chance = false;
      out.value = kNext[a][c];
      out.prior = {0.5, 0.5};
    } else {
      throw make_error("ChanceModel: state ", state, " has no children at depth 2");
    }
  }

 private:
  double error_;
};

PuctOptions options(int simulations) {
  PuctOptions o;
  o.simulations = simulations;
  o.discount = kGamma;
  o.dirichlet_fraction = 0.0;
  o.max_tree_depth = 2;  // root -> afterstate -> outcome state (valued, not expanded)
  o.seed = 3;
  return o;
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(chance_nodes)

BOOST_AUTO_TEST_CASE(root_q_values_are_expectations_over_the_outcomes) {
  ChanceModel model;
  Puct puct(options(400));
  const SearchResult r = puct.search_from_observation(model, Vec::Zero(1));
  BOOST_TEST(r.action == 1);
  BOOST_TEST(r.visit_counts[1] > r.visit_counts[0]);
  BOOST_TEST(std::accumulate(r.visit_counts.begin(), r.visit_counts.end(), 0) == 400);
  // The afterstate's first visit backs up the model's exact Q; every later
  // one an outcome, drawn so its count stays within one of σ N: the mean
  // misses Q by less than the largest return over the visits.
  for (int a = 0; a < 2; ++a) {
    const int n = r.visit_counts[static_cast<std::size_t>(a)];
    BOOST_TEST_REQUIRE(n > 10);
    BOOST_TEST(std::abs(r.q_values[static_cast<std::size_t>(a)] - exact_q(a)) <= 2.0 / n,
               "action " << a << ": q " << r.q_values[static_cast<std::size_t>(a)] << " vs "
                         << exact_q(a) << " over " << n << " visits");
  }
  // Root, two afterstates, the five outcome states with σ > 0.
  const TreeShape shape = puct.tree_shape();
  BOOST_TEST(shape.nodes_per_depth == (std::vector<int>{1, 2, 5}),
             boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(a_wrong_afterstate_value_is_averaged_away) {
  // The model's afterstate value is 0.5 too high; its weight in the mean is
  // one visit among the afterstate's, so the search's Q still orders the
  // actions by the outcomes' returns.
  ChanceModel model(0.5);
  Puct puct(options(400));
  const SearchResult r = puct.search_from_observation(model, Vec::Zero(1));
  for (int a = 0; a < 2; ++a) {
    const int n = r.visit_counts[static_cast<std::size_t>(a)];
    BOOST_TEST(std::abs(r.q_values[static_cast<std::size_t>(a)] - exact_q(a)) <= 2.5 / n);
  }
  BOOST_TEST(r.action == 1);
}

BOOST_AUTO_TEST_CASE(outcomes_are_visited_in_proportion_to_sigma) {
  // The tree itself: a decision root whose one child is an afterstate.
  detail::PriorTree tree;
  Inference root{0, 0.0, false, 0.0, {1.0}, false};
  tree.reset(root, 1, 10, kGamma, 0.0, 64, 4);
  const std::array<double, 4> sigma{0.1, 0.6, 0.3, 0.0};
  std::array<int, 4> counts{};
  for (int s = 0; s < 200; ++s) {
    tree.select_leaf([](int) { return 0; });
    if (tree.leaf_depth() == 1) {  // the afterstate itself, first visit
      tree.backup(tree.expand_leaf({1, 0.0, false, 0.0, {sigma.begin(), sigma.end()}, true}));
      continue;
    }
    BOOST_TEST_REQUIRE(tree.leaf_depth() == 2);
    const int c = tree.leaf_action();
    ++counts[static_cast<std::size_t>(c)];
    if (tree.leaf_needs_model())
      tree.backup(tree.expand_leaf({2 + c, 0.0, true, 0.0, {1.0}, false}));
    else
      tree.backup(tree.revisited_leaf_value());
    int total = 0;
    for (int k : counts) total += k;
    for (std::size_t k = 0; k < 4; ++k)
      BOOST_TEST(std::abs(counts[k] - sigma[k] * total) <= 1.0,
                 "outcome " << k << " after " << total << ": " << counts[k]);
  }
  BOOST_TEST(counts[3] == 0);  // σ = 0 is never drawn
}

BOOST_AUTO_TEST_CASE(each_backup_is_the_outcome_return_without_a_discount_into_the_afterstate) {
  // An afterstate visited n times holds the model's Q (its first visit) and
  // n - 1 outcome returns r_c + γ V_c, the outcomes in the quasi-random order
  // argmax σ(c) / (N(c) + 1): replayed here, the root's Q must match exactly.
  ChanceModel model;
  Puct puct(options(37));
  const SearchResult r = puct.search_from_observation(model, Vec::Zero(1));
  for (std::size_t a = 0; a < 2; ++a) {
    const int n = r.visit_counts[a];
    BOOST_TEST_REQUIRE(n >= 2);
    std::array<int, 3> counts{};
    double sum = exact_q(static_cast<int>(a));
    for (int v = 1; v < n; ++v) {
      std::size_t best = 0;
      for (std::size_t c = 1; c < 3; ++c)
        if (kSigma[a][c] / (1.0 + counts[c]) > kSigma[a][best] / (1.0 + counts[best])) best = c;
      ++counts[best];
      sum += kReward[a][best] + kGamma * kNext[a][best];
    }
    BOOST_TEST(r.q_values[a] == sum / n, boost::test_tools::tolerance(1e-12));
  }
}

BOOST_AUTO_TEST_CASE(the_batched_search_equals_the_serial_one) {
  std::vector<PuctOptions> per_tree{options(60), options(60)};
  per_tree[1].seed = 9;
  per_tree[1].dirichlet_fraction = 0.25;
  BatchedPuct batched(per_tree);
  ChanceModel model;
  const std::vector<Vec> observations(2, Vec::Zero(1));
  const std::vector<SearchResult> together = batched.search_from_observations(model, observations);
  for (std::size_t i = 0; i < 2; ++i) {
    Puct alone(per_tree[i]);
    const SearchResult r = alone.search_from_observation(model, observations[i]);
    BOOST_TEST(together[i].visit_counts == r.visit_counts, boost::test_tools::per_element());
    BOOST_TEST(together[i].q_values == r.q_values, boost::test_tools::per_element());
    BOOST_TEST(together[i].action == r.action);
  }
}

BOOST_AUTO_TEST_CASE(deterministic_searches_and_malformed_chance_nodes_are_refused) {
  ChanceModel model;
  GumbelOptions g;
  g.simulations = 8;
  GumbelSearch gumbel(g);
  const std::string gumbel_error =
      error_of([&] { gumbel.search_from_observation(model, Vec::Zero(1)); });
  BOOST_TEST(has(gumbel_error, "Gumbel search plans over deterministic models only"));
  BOOST_TEST(has(gumbel_error, "ChanceModel has 3 chance outcomes"));
  DepthSearchOptions d;
  d.depth = 2;
  DepthSearch naive(d);
  BOOST_TEST(has(error_of([&] { naive.search_from_observation(model, Vec::Zero(1)); }),
                 "naive depth search plans over deterministic models only"));

  Inference chance{1, 0.0, false, 0.5, {0.2, 0.3, 0.5}, true};
  BOOST_CHECK_NO_THROW(check_inference(model, chance));
  Inference rewarded = chance;
  rewarded.reward = 1.0;
  BOOST_TEST(
      has(error_of([&] { check_inference(model, rewarded); }), "a chance node has reward 1"));
  Inference short_sigma = chance;
  short_sigma.prior = {0.5, 0.5};
  BOOST_TEST(has(error_of([&] { check_inference(model, short_sigma); }),
                 "chance distribution has 2 entries, expected 3"));
  // A deterministic model's chance node.
  class Plain final : public SearchModel {
   public:
    std::string name() const override { return "Plain"; }
    int num_actions() const override { return 3; }
    void begin_search() override {}
    void recurrent_inference(StateHandle, int, Inference&) override {}
  } plain;
  BOOST_TEST(has(error_of([&] { check_inference(plain, chance); }),
                 "a chance node from a model without chance outcomes"));
}

BOOST_AUTO_TEST_SUITE_END()
