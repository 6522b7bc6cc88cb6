// Gumbel MuZero root search: the halving schedule, σ and the mixed value by
// hand, the improved policy target, the action among the survivors, a
// bandit where few simulations favour Gumbel over pUCT, and CartPole.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/gumbel.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/sampling.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

#include "search_test_support.hpp"

using namespace lookahead;
using namespace lookahead::search;
using namespace lookahead::search::test;

namespace {

// A K-armed bandit as a one-ply SearchModel: arm a ends the episode with
// reward mean[a] + noise·N(0, 1). The best arm is 5 of 8, the prior uniform.
class BanditModel final : public SearchModel {
 public:
  explicit BanditModel(std::uint64_t seed, double noise = 0.1) : rng_(seed), noise_(noise) {}
  std::string name() const override { return "BanditModel"; }
  int num_actions() const override { return static_cast<int>(kMeans.size()); }
  void begin_search() override {}
  void initial_inference_from_observation(const Vec& /*observation*/, Inference& out) override {
    out.state = 0;
    out.reward = 0.0;
    out.terminal = false;
    out.value = 0.0;
    out.prior.assign(kMeans.size(), 1.0 / static_cast<double>(kMeans.size()));
  }
  void recurrent_inference(StateHandle /*state*/, int action, Inference& out) override {
    out.state = 1 + action;
    out.reward = kMeans[static_cast<std::size_t>(action)] + noise_ * rng_.normal();
    out.terminal = true;
    out.value = 0.0;
    out.prior.assign(kMeans.size(), 1.0 / static_cast<double>(kMeans.size()));
  }
  static constexpr int kBest = 5;

 private:
  static constexpr std::array<double, 8> kMeans{0.3, 0.5, 0.1, 0.6, 0.2, 0.9, 0.4, 0.7};
  Rng rng_;
  double noise_;
};

// The number of seeds out of `seeds` on which `search` picks the bandit's best arm.
template <class MakeSearch>
int best_arm_picks(MakeSearch make, int simulations, int seeds) {
  int hits = 0;
  for (int s = 0; s < seeds; ++s) {
    BanditModel model(1000 + static_cast<std::uint64_t>(s));
    auto search = make(simulations, static_cast<std::uint64_t>(s));
    hits += search.search_from_observation(model, Vec::Zero(1)).action == BanditModel::kBest;
  }
  return hits;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_search_gumbel)

BOOST_AUTO_TEST_CASE(sequential_halving_schedule_by_hand) {
  // 4 actions, 8 simulations: 2 phases; phase 1 gives each of 4 one visit,
  // phase 2 gives each of the best 2 floor(8 / (2·2)) = 2 more.
  BOOST_TEST(sequential_halving_schedule(4, 8) == (std::vector<int>{0, 0, 0, 0, 1, 1, 2, 2}));
  // Budget below one visit each: the first n of the m sampled actions.
  BOOST_TEST(sequential_halving_schedule(16, 4) == (std::vector<int>{0, 0, 0, 0}));
  // 2 actions alternate; one action takes everything.
  BOOST_TEST(sequential_halving_schedule(2, 5) == (std::vector<int>{0, 0, 1, 1, 2}));
  BOOST_TEST(sequential_halving_schedule(1, 3) == (std::vector<int>{0, 1, 2}));
  // 3 actions, 12 simulations: phase 1 floor(12 / 6) = 2 each, then the best 2
  // floor(12 / 4) = 3 each, and the last simulation alternates on.
  BOOST_TEST(sequential_halving_schedule(3, 12) ==
             (std::vector<int>{0, 0, 0, 1, 1, 1, 2, 2, 3, 3, 4, 4}));
  BOOST_CHECK_THROW(sequential_halving_schedule(0, 4), Error);
  BOOST_CHECK_THROW(sequential_halving_schedule(4, 0), Error);
}

BOOST_AUTO_TEST_CASE(schedule_is_always_followable) {
  // Every entry names a visit count some action has when it is reached, if
  // each simulation visits one action with exactly that count: the root
  // never runs out of candidates.
  for (int m = 1; m <= 20; ++m) {
    for (int n = 1; n <= 200; n += (n < 40 ? 1 : 17)) {
      const std::vector<int> schedule = sequential_halving_schedule(m, n);
      BOOST_REQUIRE(static_cast<int>(schedule.size()) == n);
      std::vector<int> visits(static_cast<std::size_t>(m), 0);
      for (const int target : schedule) {
        const auto it = std::find(visits.begin(), visits.end(), target);
        BOOST_REQUIRE(it != visits.end());
        ++*it;
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(sigma_and_mixed_value_by_hand) {
  BOOST_TEST(gumbel_sigma(0.5, 10, 50.0, 0.1) == (50.0 + 10.0) * 0.1 * 0.5);
  const std::vector<double> prior{0.5, 0.3, 0.2};
  const std::vector<int> visits{2, 0, 1};
  const std::vector<double> q{1.0, 123.0, 0.4};  // q of the unvisited action is ignored
  // Visited prior 0.7, Σπq = 0.5 + 0.08 = 0.58; (0.1 + 3 · 0.58/0.7) / 4.
  const double expected = (0.1 + 3.0 * 0.58 / 0.7) / 4.0;
  BOOST_TEST(std::fabs(mixed_value(0.1, prior, visits, q) - expected) < 1e-15);
  const std::vector<int> none{0, 0, 0};
  BOOST_TEST(mixed_value(0.1, prior, none, q) == 0.1);
  const std::vector<int> short_visits{1, 2};
  BOOST_CHECK_THROW(mixed_value(0.1, prior, short_visits, q), Error);
}

BOOST_AUTO_TEST_CASE(improved_policy_target_and_action_follow_the_definitions) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    ToyTreeModel model(ToyTreeModel::Leaf::TrueValue);
    GumbelSearch gumbel({.simulations = 20, .discount = kToyDiscount, .seed = seed});
    const SearchResult r = gumbel.search_from_observation(model, Vec::Zero(1));
    const GumbelRootStats& st = gumbel.root_stats();
    double sum = 0.0;
    for (const double p : r.policy) sum += p;
    BOOST_TEST(std::fabs(sum - 1.0) < 1e-12);
    // softmax(logits + σ(completed Q)) recomputed from the reported parts.
    const int max_visits = *std::max_element(r.visit_counts.begin(), r.visit_counts.end());
    std::vector<double> z(2);
    for (std::size_t a = 0; a < 2; ++a) {
      const double qn = gumbel.min_max().normalize(st.completed_q[a]);
      BOOST_TEST(std::fabs(st.sigma[a] - gumbel_sigma(qn, max_visits, 50.0, 1.0)) < 1e-12);
      z[a] = st.logits[a] + st.sigma[a];
    }
    const double p0 = 1.0 / (1.0 + std::exp(z[1] - z[0]));
    BOOST_TEST(std::fabs(r.policy[0] - p0) < 1e-12);
    // Two actions, 20 simulations: sequential halving gives 10 each.
    BOOST_TEST(r.visit_counts[0] == 10);
    BOOST_TEST(r.visit_counts[1] == 10);
    BOOST_TEST(st.survivors.size() == 2u);
    // The action maximises g + logits + σ among the survivors; here it is
    // the better arm whatever the noise: σ's gap (60 times the normalised Q
    // gap) dwarfs the Gumbel draws'.
    const auto score = [&](int a) {
      const auto i = static_cast<std::size_t>(a);
      return st.gumbel[i] + st.logits[i] + st.sigma[i];
    };
    BOOST_TEST(score(r.action) >= score(1 - r.action));
    BOOST_TEST(r.action == kToyBestArm);
    BOOST_TEST(r.policy[0] > 0.99);  // the target moves almost all mass to the better arm
    // Mean backups: Q(0) is still below V* = 0.81 (the first visits below A
    // tried its worse leaf) but above Q(1) <= 0.65.
    BOOST_TEST(r.q_values[0] > r.q_values[1]);
    BOOST_TEST(r.q_values[0] < kToyBestValue);
  }
}

BOOST_AUTO_TEST_CASE(unvisited_actions_take_the_mixed_value) {
  // 8 arms, 3 simulations: at most 3 arms are visited; the others' completed
  // Q is the mixed value and the target stays a distribution.
  BanditModel model(3);
  GumbelSearch gumbel({.simulations = 3, .max_considered_actions = 4, .seed = 9});
  const SearchResult r = gumbel.search_from_observation(model, Vec::Zero(1));
  const GumbelRootStats& st = gumbel.root_stats();
  BOOST_TEST(st.considered.size() == 4u);
  BOOST_TEST(st.survivors.size() == 3u);
  int visited = 0;
  double sum = 0.0;
  for (std::size_t a = 0; a < 8; ++a) {
    sum += r.policy[a];
    if (r.visit_counts[a] > 0) {
      ++visited;
      BOOST_TEST(st.completed_q[a] == r.q_values[a]);
    } else {
      BOOST_TEST(st.completed_q[a] == st.mixed_value);
    }
  }
  BOOST_TEST(visited == 3);
  BOOST_TEST(std::fabs(sum - 1.0) < 1e-12);
  // The action is one of the visited (surviving) arms.
  BOOST_TEST(r.visit_counts[static_cast<std::size_t>(r.action)] == 1);
}

BOOST_AUTO_TEST_CASE(zero_gumbel_scale_considers_the_top_prior_actions) {
  // With the noise off, Gumbel-top-m is the top m of the prior, in order.
  class SkewedModel final : public SearchModel {
   public:
    std::string name() const override { return "SkewedModel"; }
    int num_actions() const override { return 4; }
    void begin_search() override {}
    void initial_inference_from_observation(const Vec&, Inference& out) override {
      out = {0, 0.0, false, 0.0, {0.1, 0.4, 0.0, 0.5}};
    }
    void recurrent_inference(StateHandle, int action, Inference& out) override {
      out = {1 + action, 0.1 * action, true, 0.0, {0.25, 0.25, 0.25, 0.25}};
    }
  } model;
  GumbelSearch gumbel({.simulations = 4, .max_considered_actions = 4, .gumbel_scale = 0.0});
  const SearchResult r = gumbel.search_from_observation(model, Vec::Zero(1));
  // The zero-prior action is never considered, so only 3 are.
  BOOST_TEST(gumbel.root_stats().considered == (std::vector<int>{3, 1, 0}));
  BOOST_TEST(r.visit_counts[2] == 0);
  BOOST_TEST(r.policy[2] == 0.0);
  BOOST_TEST(r.action == 3);  // the best prior and the best reward
}

BOOST_AUTO_TEST_CASE(beats_puct_on_a_bandit_with_few_simulations) {
  // With fewer simulations than arms, pUCT (uniform prior) keeps revisiting
  // the first arm it tried once its Q tops the min-max range; Gumbel spends
  // them on distinct sampled arms and keeps the best.
  const int seeds = 200;
  for (const int n : {4, 8, 16}) {
    const int gumbel = best_arm_picks(
        [](int simulations, std::uint64_t seed) {
          return GumbelSearch({.simulations = simulations, .discount = 1.0, .seed = seed});
        },
        n, seeds);
    const int puct = best_arm_picks(
        [](int simulations, std::uint64_t seed) {
          return Puct({.simulations = simulations, .discount = 1.0, .seed = seed});
        },
        n, seeds);
    BOOST_TEST_MESSAGE("bandit (8 arms, noise 0.1), " << n << " simulations: best arm chosen by "
                                                      << "Gumbel " << gumbel << "/" << seeds
                                                      << ", pUCT " << puct << "/" << seeds);
    // 4 simulations: Gumbel samples 4 of 8 arms, so about half the seeds see
    // the best one; pUCT about 1 in 8.
    BOOST_TEST(gumbel > puct + seeds / 10);
  }
}

BOOST_AUTO_TEST_CASE(puct_interior_also_finds_the_best_arm) {
  for (const GumbelInterior interior : {GumbelInterior::Deterministic, GumbelInterior::Puct}) {
    ToyTreeModel model(ToyTreeModel::Leaf::Rollout, 5);
    GumbelSearch gumbel(
        {.simulations = 32, .discount = kToyDiscount, .interior = interior, .seed = 2});
    const SearchResult r = gumbel.search_from_observation(model, Vec::Zero(1));
    BOOST_TEST(r.action == kToyBestArm);
    BOOST_TEST(r.max_depth == 2);
    BOOST_TEST(r.visit_counts[0] + r.visit_counts[1] == 32);
    const TreeShape shape = gumbel.tree_shape();
    BOOST_TEST(shape.nodes <= 7);  // root, A, B and at most four leaves
    BOOST_TEST(shape.nodes_per_depth[1] == 2);
  }
}

BOOST_AUTO_TEST_CASE(per_node_normalisation_keeps_a_distribution_and_the_best_arm) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    ToyTreeModel model(ToyTreeModel::Leaf::TrueValue);
    GumbelSearch gumbel({.simulations = 20,
                         .discount = kToyDiscount,
                         .per_node_normalization = true,
                         .seed = seed});
    const SearchResult r = gumbel.search_from_observation(model, Vec::Zero(1));
    BOOST_TEST(std::fabs(r.policy[0] + r.policy[1] - 1.0) < 1e-12);
    BOOST_TEST(r.action == kToyBestArm);
    // Two root actions: per node, the better one's q̂ is 1 and the other's 0,
    // so σ differs by the full (c_visit + max N)·c_scale = 60.
    const GumbelRootStats& st = gumbel.root_stats();
    BOOST_TEST(std::fabs(st.sigma[0] - st.sigma[1] - 60.0) < 1e-9);
  }
}

BOOST_AUTO_TEST_CASE(balances_cartpole_with_a_small_budget) {
  // Uniform priors and 50-step random rollouts, 200 steps. With the paper's
  // deterministic interior rule and c_scale = 1 the tree follows the first
  // line below each node that beats its mixed value, which noisy rollouts
  // make a gamble; pUCT below the root holds the pole at 16 simulations.
  auto env = make_cartpole();
  for (const GumbelInterior interior : {GumbelInterior::Deterministic, GumbelInterior::Puct}) {
    for (const int simulations : {8, 16}) {
      int total = 0;
      for (std::uint64_t seed = 0; seed < 3; ++seed) {
        SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = 50, .seed = seed + 7});
        GumbelSearch gumbel(
            {.simulations = simulations, .discount = 1.0, .interior = interior, .seed = seed});
        const EpisodeResult ep = run_episode(gumbel, model, *env, 42 + seed, 200);
        total += ep.steps;
        if (interior == GumbelInterior::Puct && simulations == 16) BOOST_TEST(ep.steps == 200);
      }
      BOOST_TEST_MESSAGE("Gumbel CartPole-v1, "
                         << (interior == GumbelInterior::Puct ? "pUCT" : "deterministic")
                         << " interior, " << simulations << " simulations: mean " << total / 3.0
                         << " of 200 steps over 3 seeds");
      BOOST_TEST(total > 3 * 100);
    }
  }
}

BOOST_AUTO_TEST_CASE(terminal_root_and_bad_options) {
  class TerminalModel final : public SearchModel {
   public:
    std::string name() const override { return "TerminalModel"; }
    int num_actions() const override { return 2; }
    void begin_search() override {}
    void initial_inference_from_observation(const Vec&, Inference& out) override {
      out = {0, 0.0, true, 0.0, {0.5, 0.5}};
    }
    void recurrent_inference(StateHandle, int, Inference&) override {
      throw Error("TerminalModel: no transitions");
    }
  } model;
  GumbelSearch gumbel;
  const SearchResult r = gumbel.search_from_observation(model, Vec::Zero(1));
  BOOST_TEST(r.action == -1);
  BOOST_TEST(r.nodes == 1);

  auto throws_naming = [](GumbelOptions o, const std::string& field) {
    try {
      o.validate();
    } catch (const Error& e) {
      return std::string(e.what()).find(field) != std::string::npos;
    }
    return false;
  };
  BOOST_TEST(throws_naming({.simulations = 0}, "simulations = 0"));
  BOOST_TEST(throws_naming({.max_considered_actions = 0}, "max_considered_actions = 0"));
  BOOST_TEST(throws_naming({.discount = 1.5}, "discount = 1.5"));
  BOOST_TEST(throws_naming({.c_visit = 0.0}, "c_visit = 0"));
  BOOST_TEST(throws_naming({.c_scale = -1.0}, "c_scale = -1"));
  BOOST_TEST(throws_naming({.gumbel_scale = -0.5}, "gumbel_scale = -0.5"));
  BOOST_TEST(throws_naming({.c1 = 0.0}, "c1 = 0"));
  BOOST_TEST(throws_naming({.max_tree_depth = 0}, "max_tree_depth = 0"));
  BOOST_CHECK_THROW(GumbelSearch({.simulations = -1}), Error);
}

BOOST_AUTO_TEST_SUITE_END()
