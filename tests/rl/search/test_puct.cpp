// pUCT / MuZero search: the score formula, a backup worked by hand, visit
// ordering and root value on the known tiny MDP, root noise, bad options,
// and closed-loop control through the true simulator.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

#include "search_test_support.hpp"

using namespace lookahead;
using namespace lookahead::search;
using namespace lookahead::search::test;

BOOST_AUTO_TEST_SUITE(rl_search_puct)

BOOST_AUTO_TEST_CASE(score_matches_the_formula) {
  // N = 10, n = 2, P = 0.4, Q̄ = 0.3, c1 = 1.25, c2 = 19652.
  const double expected =
      0.3 + 0.4 * std::sqrt(10.0) / 3.0 * (1.25 + std::log((10.0 + 19652.0 + 1.0) / 19652.0));
  BOOST_TEST(std::fabs(puct_score(0.3, 0.4, 10, 2, 1.25, 19652.0) - expected) < 1e-15);
  // With N = 0 the prior term vanishes: the first simulation is a tie.
  BOOST_TEST(puct_score(0.0, 0.9, 0, 0, 1.25, 19652.0) == 0.0);
}

BOOST_AUTO_TEST_CASE(two_simulations_by_hand) {
  // True leaf values, no noise, children of the root not expanded further.
  // Simulation 1 ties (N = 0) and expands child c with reward r, value v:
  //   child: sum v, Q = r + γv;  root: sum r + γv, its own Q = γ(r + γv)
  //   min-max range [γ(r + γv), r + γv].
  // Simulation 2: the visited child scores Q̄ = 1 plus 0.5·pb/2, the other
  // 0 + 0.5·pb with pb ≈ 1.25, so c is chosen again; at the depth cap its
  // mean v is backed up once more.
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    ToyTreeModel model(ToyTreeModel::Leaf::TrueValue);
    Puct puct({.simulations = 2,
               .discount = kToyDiscount,
               .dirichlet_fraction = 0.0,
               .max_tree_depth = 1,
               .seed = seed});
    std::vector<TraceEvent> events;
    puct.set_trace([&events](const TraceEvent& e) { events.push_back(e); });
    const SearchResult res = puct.search_from_observation(model, Vec::Zero(1));
    // Simulation 2 expands nothing: selection, simulation and backup only.
    BOOST_TEST_REQUIRE(events.size() == 7u);
    const int c = events[1].action;
    const double r = c == 0 ? 0.0 : 0.2;
    const double v = c == 0 ? 0.9 : 0.5;
    const double q = r + kToyDiscount * v;
    BOOST_TEST(res.visit_counts[static_cast<std::size_t>(c)] == 2);
    BOOST_TEST(res.visit_counts[static_cast<std::size_t>(1 - c)] == 0);
    BOOST_TEST(std::fabs(res.q_values[static_cast<std::size_t>(c)] - q) < 1e-15);
    BOOST_TEST(std::fabs(res.root_value - q) < 1e-15);
    BOOST_TEST(std::fabs(puct.min_max().min() - kToyDiscount * q) < 1e-15);
    BOOST_TEST(std::fabs(puct.min_max().max() - q) < 1e-15);
    BOOST_TEST(events[4].depth == 1);  // the second selection stops at the capped child
    BOOST_TEST(model.calls() == 1);
    BOOST_TEST(res.action == c);
  }
}

BOOST_AUTO_TEST_CASE(min_max_range_reaches_the_tree_and_changes_only_small_spreads) {
  // The toy's root children are worth q0 = 0.9γ and q1 = 0.2 + 0.5γ, a
  // spread far above 1e-3: a floor of 1e-3 gives the same search bit for
  // bit; a floor of 100 leaves the prior in charge, so the visits differ.
  auto run = [](double floor) {
    ToyTreeModel model(ToyTreeModel::Leaf::TrueValue);
    Puct puct({.simulations = 40,
               .discount = kToyDiscount,
               .dirichlet_fraction = 0.0,
               .min_max_range = floor,
               .seed = 3});
    const SearchResult res = puct.search_from_observation(model, Vec::Zero(1));
    BOOST_TEST(puct.min_max().min_range() == floor);
    return res.visit_counts;
  };
  BOOST_TEST(run(0.0) == run(1e-3));
  BOOST_TEST(run(0.0) != run(100.0));
}

BOOST_AUTO_TEST_CASE(visit_ordering_and_root_value_on_the_known_mdp) {
  // pUCT keeps exploring like sqrt(N)/(1 + n), so its mean root value
  // approaches V* = 0.81 more slowly than UCT's; the ordering is clear early.
  double previous_error = 1.0;
  for (const int n : {400, 2000, 10000}) {
    ToyTreeModel model(ToyTreeModel::Leaf::TrueValue);
    Puct puct({.simulations = n, .discount = kToyDiscount, .dirichlet_fraction = 0.0, .seed = 1});
    const SearchResult r = puct.search_from_observation(model, Vec::Zero(1));
    BOOST_TEST_MESSAGE("pUCT toy: n = " << n << " visits " << r.visit_counts[0] << "/"
                                        << r.visit_counts[1] << " Q " << r.q_values[0] << "/"
                                        << r.q_values[1] << " root value " << r.root_value);
    BOOST_TEST(r.action == kToyBestArm);
    BOOST_TEST(r.visit_counts[0] > 6 * r.visit_counts[1]);
    BOOST_TEST(r.max_depth == 2);
    const double error = std::fabs(r.root_value - kToyBestValue);
    BOOST_TEST(error < previous_error);
    previous_error = error;
    for (const double q : r.q_values) {
      const double qn = puct.min_max().normalize(q);
      BOOST_TEST((qn >= 0.0 && qn <= 1.0));
    }
    if (n == 10000) BOOST_TEST(std::fabs(r.q_values[0] - kToyBestValue) < 0.01);
  }
  BOOST_TEST(previous_error < 0.015);
}

BOOST_AUTO_TEST_CASE(root_noise_fraction_zero_leaves_the_prior) {
  ToyTreeModel model;
  Puct plain({.simulations = 5, .dirichlet_alpha = 0.25, .dirichlet_fraction = 0.0});
  const SearchResult a = plain.search_from_observation(model, Vec::Zero(1));
  BOOST_TEST(a.root_prior[0] == 0.5);
  BOOST_TEST(a.root_prior[1] == 0.5);
  Puct noisy({.simulations = 5, .dirichlet_alpha = 0.25, .dirichlet_fraction = 0.25});
  const SearchResult b = noisy.search_from_observation(model, Vec::Zero(1));
  BOOST_TEST(b.root_prior[0] != 0.5);
  BOOST_TEST(std::fabs(b.root_prior[0] + b.root_prior[1] - 1.0) < 1e-15);
  // The mixture keeps (1 - fraction) of the prior: each entry >= 0.75 · 0.5.
  BOOST_TEST(b.root_prior[0] >= 0.375);
  BOOST_TEST(b.root_prior[1] >= 0.375);
}

BOOST_AUTO_TEST_CASE(bad_options_name_the_field) {
  auto throws_naming = [](PuctOptions o, const std::string& field) {
    try {
      o.validate();
    } catch (const Error& e) {
      return std::string(e.what()).find(field) != std::string::npos;
    }
    return false;
  };
  BOOST_TEST(throws_naming({.simulations = 0}, "simulations = 0"));
  BOOST_TEST(throws_naming({.discount = -0.1}, "discount = -0.1"));
  BOOST_TEST(throws_naming({.c1 = 0.0}, "c1 = 0"));
  BOOST_TEST(throws_naming({.c2 = -1.0}, "c2 = -1"));
  BOOST_TEST(throws_naming({.dirichlet_alpha = 0.0}, "dirichlet_alpha = 0"));
  BOOST_TEST(throws_naming({.dirichlet_fraction = 1.5}, "dirichlet_fraction = 1.5"));
  BOOST_TEST(throws_naming({.min_max_range = -0.5}, "min_max_range = -0.5"));
  BOOST_TEST(throws_naming({.temperature = -1.0}, "temperature = -1"));
  BOOST_TEST(throws_naming({.max_tree_depth = 0}, "max_tree_depth = 0"));
  BOOST_CHECK_THROW(Puct({.simulations = 0}), Error);
}

BOOST_AUTO_TEST_CASE(balances_cartpole_with_uniform_priors_and_rollouts) {
  auto env = make_cartpole();
  SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 7});
  Puct puct({.simulations = 100, .discount = 1.0, .dirichlet_fraction = 0.25, .seed = 3});
  const EpisodeResult ep = run_episode(puct, model, *env, 42, 200);
  BOOST_TEST_MESSAGE("pUCT CartPole-v1, 100 simulations, rollouts of 50: balanced "
                     << ep.steps << " steps, max depth " << ep.max_depth);
  BOOST_TEST(ep.steps == 200);
  BOOST_TEST(!ep.terminated);
  // The last tree's root Q values all fall inside its own min-max range.
  const SearchResult r = puct.search(model, *env);
  for (const double q : r.q_values) {
    const double qn = puct.min_max().normalize(q);
    BOOST_TEST((qn >= 0.0 && qn <= 1.0));
  }
  BOOST_TEST(puct.min_max().has_range());
}

BOOST_AUTO_TEST_CASE(balances_cartpole_to_the_time_limit_at_200_simulations) {
  // The 500-step target, reached here by pUCT (UCT gets 4 of 5; see docs).
  auto env = make_cartpole();
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = 50, .seed = seed + 7});
    Puct puct({.simulations = 200, .discount = 1.0, .dirichlet_fraction = 0.0, .seed = seed});
    const EpisodeResult ep = run_episode(puct, model, *env, 42 + seed, 500);
    BOOST_TEST_MESSAGE("pUCT CartPole-v1, 200 simulations, seed " << seed << ": " << ep.steps
                                                                  << " steps");
    BOOST_TEST(ep.steps == 500);
    BOOST_TEST(ep.truncated);
  }
}

BOOST_AUTO_TEST_CASE(finds_the_goal_on_frozen_lake) {
  // Non-slippery 4x4, goal 6 steps away. 200 simulations reach it from every
  // seed (sometimes by an 8-step detour); 2000 find the 6-step path.
  auto env = make_frozen_lake_4x4();
  for (const int simulations : {200, 2000}) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      SimulatorModel model(*env, {.discount = 0.95, .rollout_depth = 20, .seed = seed});
      Puct puct(
          {.simulations = simulations, .discount = 0.95, .dirichlet_fraction = 0.0, .seed = seed});
      const EpisodeResult ep = run_episode(puct, model, *env, 0, 100);
      BOOST_TEST_MESSAGE("pUCT FrozenLake 4x4, " << simulations << " simulations, seed " << seed
                                                 << ": " << ep.steps << " steps, return "
                                                 << ep.total_reward);
      BOOST_TEST(ep.total_reward == 1.0);
      if (simulations == 2000) BOOST_TEST(ep.steps == 6);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
