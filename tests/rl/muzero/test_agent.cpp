// The MuZero agent: each acting mode (pUCT, Gumbel, naive depth search, the
// prior) chooses a valid action with a policy target of its kind, the same
// seed gives the same decisions, temperature 0 is the greedy move, and
// temperature schedules follow their (threshold, temperature) lists;
// act_batch acts for several agents as each would alone; root_value_best
// reports the most visited move's Q instead of the root's mean.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/agent.hpp>
#include <lookahead/rl/search/puct.hpp>

using namespace lookahead;
using namespace lookahead::muzero;

namespace {

MuZeroNetworks small_networks(std::uint64_t seed) {
  MuZeroNetworksOptions o;
  o.observation_size = 4;
  o.num_actions = 3;
  o.latent_size = 6;
  o.representation_hidden = {8};
  o.dynamics_hidden = {8};
  o.prediction_hidden = {8};
  o.value_support = 5;
  o.reward_support = 3;
  o.seed = seed;
  return MuZeroNetworks(o);
}

Vec observation() {
  Vec o(4);
  o << 0.1, -0.2, 0.05, 0.3;
  return o;
}

AgentOptions options_for(ActingMode mode) {
  AgentOptions o;
  o.mode = mode;
  o.puct.simulations = 20;
  o.gumbel.simulations = 8;
  o.depth.depth = 2;
  return o;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(muzero_agent)

BOOST_AUTO_TEST_CASE(every_mode_acts_with_its_policy_target) {
  for (ActingMode mode :
       {ActingMode::Mcts, ActingMode::Gumbel, ActingMode::Naive, ActingMode::Policy}) {
    BOOST_TEST_CONTEXT(acting_mode_name(mode)) {
      MuZeroNetworks net = small_networks(3);
      Agent agent(options_for(mode));
      agent.begin_episode(11);
      const Decision d = agent.act(net, observation(), 1.0);
      BOOST_TEST(d.action >= 0);
      BOOST_TEST(d.action < 3);
      BOOST_REQUIRE_EQUAL(d.policy.size(), 3);
      BOOST_TEST(std::abs(d.policy.sum() - 1.0) < 1e-9);
      BOOST_TEST((d.policy.array() >= 0.0).all());
      BOOST_TEST(std::isfinite(d.root_value));
    }
  }
}

BOOST_AUTO_TEST_CASE(modes_differ_in_what_they_return) {
  MuZeroNetworks net = small_networks(5);
  // pUCT's policy is the root visit distribution: multiples of 1/(visits).
  Agent mcts(options_for(ActingMode::Mcts));
  mcts.begin_episode(1);
  const Decision m = mcts.act(net, observation(), 1.0);
  // (19 or 20 child visits, depending on whether the root's own expansion counts)
  bool integral = false;
  for (double total_visits : {19.0, 20.0}) {
    bool all = true;
    for (Eigen::Index a = 0; a < 3; ++a) {
      const double visits = m.policy(a) * total_visits;
      all = all && std::abs(visits - std::round(visits)) < 1e-9;
    }
    integral = integral || all;
  }
  BOOST_TEST(integral);
  // The prior agent returns the network's own prior, the same for any seed.
  Agent prior(options_for(ActingMode::Policy));
  prior.begin_episode(1);
  const Decision p1 = prior.act(net, observation(), 0.0);
  prior.begin_episode(2);
  const Decision p2 = prior.act(net, observation(), 0.0);
  BOOST_TEST((p1.policy - p2.policy).norm() == 0.0);
  BOOST_TEST(p1.action == p2.action);
  int best = 0;
  p1.policy.maxCoeff(&best);
  BOOST_TEST(p1.action == best);
  // Naive search's target is greedy: all mass on its best backed-up actions.
  Agent naive(options_for(ActingMode::Naive));
  naive.begin_episode(1);
  const Decision n = naive.act(net, observation(), 0.0);
  BOOST_TEST(n.policy(n.action) > 0.3);
  BOOST_TEST(n.policy.maxCoeff() == n.policy(n.action));
}

BOOST_AUTO_TEST_CASE(root_value_best_is_the_most_visited_moves_q) {
  // A greedy search has no noise, and random priors leave no exact ties but
  // the first simulation's, so any seed's pUCT search is the agents' own up
  // to the order of the sums: the same visits; the mean
  // agent reports its root value, the best agent the Q of its most visited
  // move, and both choose the same move with the same policy target.
  for (const std::uint64_t seed : {5u, 6u, 7u}) {
    MuZeroNetworks net = small_networks(seed);
    AgentOptions o = options_for(ActingMode::Mcts);
    Agent mean(o);
    o.root_value_best = true;
    Agent best(o);
    mean.begin_episode(seed);
    best.begin_episode(seed);
    const Decision m = mean.act(net, observation(), 0.0);
    const Decision b = best.act(net, observation(), 0.0);
    search::PuctOptions po = o.puct;
    po.dirichlet_fraction = 0.0;
    const search::SearchResult r = search::Puct(po).search_from_observation(net, observation());
    std::size_t most = 0;
    for (std::size_t a = 1; a < r.visit_counts.size(); ++a)
      if (r.visit_counts[a] > r.visit_counts[most]) most = a;
    BOOST_TEST(m.action == b.action);
    BOOST_TEST(m.policy == b.policy, boost::test_tools::per_element());
    BOOST_TEST(m.root_value == r.root_value, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(b.root_value == r.q_values[most], boost::test_tools::tolerance(1e-12));
    BOOST_TEST(b.root_value != m.root_value);
  }
}

BOOST_AUTO_TEST_CASE(same_seed_same_decisions_and_greedy_is_argmax) {
  MuZeroNetworks net = small_networks(9);
  Agent a(options_for(ActingMode::Mcts));
  Agent b(options_for(ActingMode::Mcts));
  std::vector<int> actions_a, actions_b;
  a.begin_episode(42);
  b.begin_episode(42);
  for (int i = 0; i < 10; ++i) {
    actions_a.push_back(a.act(net, observation() * (1.0 + 0.1 * i), 1.0).action);
    actions_b.push_back(b.act(net, observation() * (1.0 + 0.1 * i), 1.0).action);
  }
  BOOST_TEST(actions_a == actions_b, boost::test_tools::per_element());
  // Greedy: no root noise, the most visited action.
  a.begin_episode(7);
  const Decision g = a.act(net, observation(), 0.0);
  int best = 0;
  g.policy.maxCoeff(&best);
  BOOST_TEST(g.action == best);
  BOOST_CHECK_THROW(a.act(net, observation(), -1.0), Error);
}

BOOST_AUTO_TEST_CASE(act_batch_acts_as_each_agent_would) {
  // Five agents with their own episode seeds and temperatures, acting
  // together (one BatchedPuct, or one BatchedGumbel) over three moves: the
  // same actions and policies as each acting alone (pUCT's visit policies
  // exactly), values up to the batched inferences' rounding; a batch of one
  // is act() itself.
  MuZeroNetworks net = small_networks(9);
  const std::vector<double> temperatures{1.0, 0.0, 0.5, 1.0, 0.25};
  const std::size_t n = temperatures.size();
  std::vector<Decision> decisions;
  for (const ActingMode mode : {ActingMode::Mcts, ActingMode::Gumbel}) {
    BOOST_TEST_CONTEXT(acting_mode_name(mode)) {
      std::vector<Agent> together(n, Agent(options_for(mode)));
      std::vector<Agent> alone = together;
      for (std::size_t i = 0; i < n; ++i) {
        together[i].begin_episode(100 + i);
        alone[i].begin_episode(100 + i);
      }
      std::vector<Agent*> agents;
      for (Agent& a : together) agents.push_back(&a);
      for (int move = 0; move < 3; ++move) {
        std::vector<Vec> observations;
        for (std::size_t i = 0; i < n; ++i)
          observations.push_back(observation() * (1.0 + 0.1 * static_cast<double>(i + move)));
        act_batch(agents, net, observations, temperatures, decisions);
        BOOST_REQUIRE_EQUAL(decisions.size(), n);
        for (std::size_t i = 0; i < n; ++i) {
          const Decision d = alone[i].act(net, observations[i], temperatures[i]);
          BOOST_TEST(decisions[i].action == d.action, "move " << move << " agent " << i);
          // Visit counts are exact; Gumbel's improved policy is a softmax
          // of values, so it carries their rounding.
          BOOST_TEST((decisions[i].policy - d.policy).cwiseAbs().maxCoeff() <=
                     (mode == ActingMode::Mcts ? 0.0 : 1e-12));
          BOOST_TEST(std::fabs(decisions[i].root_value - d.root_value) < 1e-9);
        }
      }
    }
  }
  Agent single(options_for(ActingMode::Mcts)), reference(options_for(ActingMode::Mcts));
  single.begin_episode(5);
  reference.begin_episode(5);
  Agent* one[] = {&single};
  const Vec obs[] = {observation()};
  const double t[] = {1.0};
  act_batch(one, net, obs, t, decisions);
  const Decision r = reference.act(net, observation(), 1.0);
  BOOST_TEST(decisions[0].action == r.action);
  BOOST_TEST(decisions[0].root_value == r.root_value);
  // Mismatched sizes, a negative temperature, mixed modes.
  const double two[] = {1.0, 1.0};
  BOOST_CHECK_THROW(act_batch(one, net, obs, two, decisions), Error);
  const double negative[] = {-1.0};
  BOOST_CHECK_THROW(act_batch(one, net, obs, negative, decisions), Error);
  Agent naive(options_for(ActingMode::Naive));
  naive.begin_episode(1);
  Agent* mixed[] = {&single, &naive};
  const Vec obs2[] = {observation(), observation()};
  BOOST_CHECK_THROW(act_batch(mixed, net, obs2, two, decisions), Error);
}

BOOST_AUTO_TEST_CASE(mode_names_parse_and_unknown_is_an_error) {
  BOOST_TEST(acting_mode_name(parse_acting_mode("mcts")) == "mcts");
  BOOST_TEST(acting_mode_name(parse_acting_mode("puct")) == "mcts");
  BOOST_TEST(acting_mode_name(parse_acting_mode("naive")) == "naive");
  BOOST_TEST(acting_mode_name(parse_acting_mode("depth")) == "naive");
  BOOST_TEST(acting_mode_name(parse_acting_mode("prior")) == "policy");
  BOOST_TEST(acting_mode_name(parse_acting_mode("gumbel")) == "gumbel");
  try {
    parse_acting_mode("alphabeta");
    BOOST_FAIL("no error");
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()).find("alphabeta") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(temperature_schedules_count_episodes_or_training_steps) {
  TemperatureSchedule by_episode;
  by_episode.initial = 1.0;
  by_episode.steps = {{250, 0.75}, {300, 0.25}};
  BOOST_TEST(by_episode.at(0, 0) == 1.0);
  BOOST_TEST(by_episode.at(249, 100000) == 1.0);  // by episode: training steps do not matter
  BOOST_TEST(by_episode.at(250, 0) == 0.75);
  BOOST_TEST(by_episode.at(299, 0) == 0.75);
  BOOST_TEST(by_episode.at(300, 0) == 0.25);
  BOOST_TEST(by_episode.at(100000, 0) == 0.25);
  TemperatureSchedule by_step;
  by_step.by = TemperatureSchedule::By::TrainingStep;
  by_step.initial = 1.0;
  by_step.steps = {{1000, 0.5}, {2000, 0.25}};
  BOOST_TEST(by_step.at(100000, 999) == 1.0);
  BOOST_TEST(by_step.at(0, 1000) == 0.5);
  BOOST_TEST(by_step.at(0, 5000) == 0.25);
}

BOOST_AUTO_TEST_CASE(schedule_validation_names_the_field) {
  TemperatureSchedule s;
  s.steps = {{100, 0.5}, {100, 0.25}};
  try {
    s.validate();
    BOOST_FAIL("no error");
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()).find("steps[1]") != std::string::npos);
  }
  s.steps = {{100, -0.5}};
  BOOST_CHECK_THROW(s.validate(), Error);
  s = TemperatureSchedule::constant(-1.0);
  BOOST_CHECK_THROW(s.validate(), Error);
}

BOOST_AUTO_TEST_CASE(sampling_with_temperature) {
  Rng rng(5);
  const std::vector<double> w{1.0, 3.0, 0.0, 4.0};
  BOOST_TEST(sample_with_temperature(w, 0.0, rng) == 3);
  std::vector<int> counts(4, 0);
  const int n = 40000;
  for (int i = 0; i < n; ++i)
    ++counts[static_cast<std::size_t>(sample_with_temperature(w, 1.0, rng))];
  BOOST_TEST(counts[2] == 0);  // a zero weight is never drawn
  BOOST_TEST(std::abs(counts[0] / double(n) - 0.125) < 0.01);
  BOOST_TEST(std::abs(counts[1] / double(n) - 0.375) < 0.01);
  // A low temperature sharpens towards the argmax: (3/4)^(1/0.25) = 0.32 relative weight.
  std::fill(counts.begin(), counts.end(), 0);
  for (int i = 0; i < n; ++i)
    ++counts[static_cast<std::size_t>(sample_with_temperature(w, 0.25, rng))];
  const double p3 = 1.0 / (1.0 + std::pow(0.75, 4.0) + std::pow(0.25, 4.0));
  BOOST_TEST(std::abs(counts[3] / double(n) - p3) < 0.01);
  BOOST_CHECK_THROW(sample_with_temperature({0.0, 0.0}, 1.0, rng), Error);
}

BOOST_AUTO_TEST_SUITE_END()
