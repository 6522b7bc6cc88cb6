// UCT: convergence on a known tiny MDP, the four phases in the trace, bad
// options, and closed-loop control of CartPole and FrozenLake through the
// true simulator.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

#include "search_test_support.hpp"

using namespace lookahead;
using namespace lookahead::search;
using namespace lookahead::search::test;

namespace {

SearchResult toy_search(int simulations, std::uint64_t seed) {
  ToyTreeModel model(ToyTreeModel::Leaf::Rollout, seed);
  Uct uct({.simulations = simulations, .exploration = 1.0, .discount = kToyDiscount, .seed = seed});
  return uct.search_from_observation(model, Vec::Zero(1));
}

// Answers every transition with a NaN value, as a diverged network might.
class NanModel final : public SearchModel {
 public:
  std::string name() const override { return "NanModel"; }
  int num_actions() const override { return 2; }
  void begin_search() override {}
  void initial_inference_from_observation(const Vec& /*observation*/, Inference& out) override {
    out = {0, 0.0, false, 0.0, {0.5, 0.5}};
  }
  void recurrent_inference(StateHandle /*state*/, int /*action*/, Inference& out) override {
    out = {1, 0.0, false, std::nan(""), {0.5, 0.5}};
  }
};

bool message_names(const Error& e, const std::string& field) {
  return std::string(e.what()).find(field) != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_search_uct)

BOOST_AUTO_TEST_CASE(root_value_converges_to_the_true_value) {
  // The mean backed-up return converges to V* = 0.81 as the share of
  // simulations spent on the worse arm (and worse leaves) shrinks like ln n / n.
  double previous_error = 1.0;
  for (const int n : {10, 100, 1000, 20000}) {
    double error = 0.0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed)
      error += std::fabs(toy_search(n, seed).root_value - kToyBestValue) / 5.0;
    BOOST_TEST_MESSAGE("UCT toy: n = " << n << " mean |V - V*| = " << error);
    BOOST_TEST(error < previous_error);
    previous_error = error;
  }
  BOOST_TEST(previous_error < 0.01);
}

BOOST_AUTO_TEST_CASE(chooses_the_best_arm_once_search_sees_past_the_rollouts) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const SearchResult r = toy_search(2000, seed);
    BOOST_TEST(r.action == kToyBestArm);
    BOOST_TEST(r.visit_counts[0] + r.visit_counts[1] == 2000);
    BOOST_TEST(std::fabs(r.q_values[0] - kToyBestValue) < 0.01);
    BOOST_TEST(r.max_depth == 2);
    BOOST_TEST(r.nodes == 7);  // root, A, B and four leaves
    BOOST_TEST(r.simulations == 2000);
    BOOST_TEST(std::fabs(r.policy[0] + r.policy[1] - 1.0) < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(trace_shows_the_four_phases_in_order) {
  ToyTreeModel model;
  Uct uct({.simulations = 3, .discount = kToyDiscount, .seed = 4});
  std::vector<TraceEvent> events;
  uct.set_trace([&events](const TraceEvent& e) { events.push_back(e); });
  const SearchResult r = uct.search_from_observation(model, Vec::Zero(1));
  const Phase order[] = {Phase::Selection, Phase::Expansion, Phase::Simulation, Phase::Backup};
  BOOST_TEST_REQUIRE(events.size() == 12u);
  for (std::size_t i = 0; i < events.size(); ++i) {
    BOOST_TEST_MESSAGE("sim " << events[i].simulation << " " << phase_name(events[i].phase)
                              << " node " << events[i].node << " depth " << events[i].depth
                              << " action " << events[i].action << " value " << events[i].value);
    BOOST_TEST((events[i].phase == order[i % 4]));
    BOOST_TEST(events[i].simulation == static_cast<int>(i / 4));
  }
  // The first two simulations expand both root actions (depth 1); the third
  // descends by UCB1 and expands one grandchild (depth 2).
  BOOST_TEST(events[1].depth == 1);
  BOOST_TEST(events[5].depth == 1);
  BOOST_TEST(events[1].action != events[5].action);
  BOOST_TEST(events[9].depth == 2);
  BOOST_TEST(model.calls() == 3);  // one model call per expansion
  // The backup reports the return that was averaged into the root value.
  const double mean = (events[3].value + events[7].value + events[11].value) / 3.0;
  BOOST_TEST(std::fabs(r.root_value - mean) < 1e-12);
}

BOOST_AUTO_TEST_CASE(bad_options_name_the_field) {
  auto throws_naming = [](UctOptions o, const std::string& field) {
    try {
      o.validate();
    } catch (const Error& e) {
      return message_names(e, field);
    }
    return false;
  };
  BOOST_TEST(throws_naming({.simulations = 0}, "simulations = 0"));
  BOOST_TEST(throws_naming({.exploration = -1.0}, "exploration = -1"));
  BOOST_TEST(throws_naming({.exploration = NAN}, "exploration"));
  BOOST_TEST(throws_naming({.discount = 1.5}, "discount = 1.5"));
  BOOST_TEST(throws_naming({.max_tree_depth = 0}, "max_tree_depth = 0"));
  BOOST_CHECK_THROW(Uct({.simulations = -3}), Error);
}

BOOST_AUTO_TEST_CASE(nan_from_a_model_is_an_error_naming_it) {
  NanModel model;
  Uct uct({.simulations = 4});
  try {
    uct.search_from_observation(model, Vec::Zero(1));
    BOOST_FAIL("expected an Error");
  } catch (const Error& e) {
    BOOST_TEST(message_names(e, "NanModel: value = nan"));
  }
}

BOOST_AUTO_TEST_CASE(balances_cartpole_through_the_simulator) {
  // Returns here are step counts (up to ~tree depth + rollout depth), so c is
  // scaled with them.
  auto env = make_cartpole();
  SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 7});
  Uct uct({.simulations = 100, .exploration = 20.0, .discount = 1.0, .seed = 3});
  const EpisodeResult ep = run_episode(uct, model, *env, 42, 200);
  BOOST_TEST_MESSAGE("UCT CartPole-v1, 100 simulations, rollouts of 50: balanced "
                     << ep.steps << " steps, max depth " << ep.max_depth);
  BOOST_TEST(ep.steps == 200);
  BOOST_TEST(!ep.terminated);
}

BOOST_AUTO_TEST_CASE(finds_the_goal_on_frozen_lake) {
  // Non-slippery 4x4: the goal (reward 1) is 6 steps away; discounting makes
  // the search prefer short paths. 200 simulations reach the goal from every
  // seed (sometimes by an 8-step detour); 2000 find the 6-step path.
  auto env = make_frozen_lake_4x4();
  for (const int simulations : {200, 2000}) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      SimulatorModel model(*env, {.discount = 0.95, .rollout_depth = 20, .seed = seed});
      Uct uct({.simulations = simulations, .exploration = 0.5, .discount = 0.95, .seed = seed});
      const EpisodeResult ep = run_episode(uct, model, *env, 0, 100);
      BOOST_TEST_MESSAGE("UCT FrozenLake 4x4, " << simulations << " simulations, seed " << seed
                                                << ": " << ep.steps << " steps, return "
                                                << ep.total_reward);
      BOOST_TEST(ep.total_reward == 1.0);
      if (simulations == 2000) BOOST_TEST(ep.steps == 6);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
