#include <boost/test/unit_test.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/shaping.hpp>
#include <lookahead/rl/tabular/training.hpp>

#include "tabular_test_support.hpp"

using lookahead::Error;
using lookahead::Rng;
using namespace lookahead::tabular;
using lookahead::tabular::test::make_lake;
using lookahead::tabular::test::median;

namespace {

bool names(const Error& e, const std::string& text) {
  const bool found = std::string(e.what()).find(text) != std::string::npos;
  if (!found) BOOST_TEST_MESSAGE("message was: " << e.what());
  return found;
}

lookahead::TimeLimit lake_from_text(const std::string& text, int limit) {
  lookahead::FrozenLakeOptions options;
  options.slippery = false;
  return lookahead::TimeLimit(std::make_unique<lookahead::FrozenLakeEnv>(
                                  lookahead::FrozenLakeMap::from_text(text), options),
                              limit);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(tabular_exploration_shaping)

BOOST_AUTO_TEST_CASE(schedules_follow_their_formulas) {
  Schedule s;
  s.start = 1.0;
  s.end = 0.1;
  s.time = 10.0;
  s.shape = ScheduleShape::Linear;
  BOOST_TEST(s.value(0) == 1.0);
  BOOST_TEST(std::abs(s.value(5) - 0.55) < 1e-12);
  BOOST_TEST(s.value(50) == 0.1);
  s.shape = ScheduleShape::Exponential;
  BOOST_TEST(std::abs(s.value(10) - (0.1 + 0.9 * std::exp(-1.0))) < 1e-12);
  s.shape = ScheduleShape::Inverse;
  BOOST_TEST(std::abs(s.value(10) - (0.1 + 0.9 / 2.0)) < 1e-12);
  BOOST_TEST(Schedule::constant(0.3).value(1e6) == 0.3);
  s.time = 0.0;
  BOOST_CHECK_EXCEPTION(s.validate("eps", 0.0, 1.0), Error,
                        [](const Error& e) { return names(e, "time = 0"); });
  BOOST_CHECK_EXCEPTION(schedule_shape_from_string("cubic"), Error,
                        [](const Error& e) { return names(e, "valid: constant, linear"); });
}

BOOST_AUTO_TEST_CASE(every_exploration_name_parses_and_unknown_ones_list_the_valid) {
  for (const auto& n : exploration_names()) {
    const ExplorationPreset p = exploration_preset(n);
    BOOST_TEST(p.name == n);
    BOOST_TEST(!p.description.empty());
    p.options.validate();
  }
  BOOST_TEST(exploration_preset("optimistic").initial_q.value_or(0.0) == 1.0);
  BOOST_TEST((exploration_preset("epsilon-exp-step").options.epsilon.clock == ScheduleClock::Step));
  BOOST_CHECK_EXCEPTION(exploration_preset("softmax"), Error, [](const Error& e) {
    return names(e, "'softmax'") && names(e, "boltzmann") && names(e, "ucb");
  });
}

BOOST_AUTO_TEST_CASE(epsilon_schedules_advance_per_episode_or_per_step) {
  QTable q(2, 4, 0.0);
  ExplorationOptions o;
  o.epsilon.shape = ScheduleShape::Linear;
  o.epsilon.start = 1.0;
  o.epsilon.end = 0.0;
  o.epsilon.time = 4.0;
  o.epsilon.clock = ScheduleClock::Step;
  Explorer steps(2, 4, o);
  Rng rng(1);
  BOOST_TEST(steps.epsilon() == 1.0);
  for (int i = 0; i < 2; ++i) steps.select(q, 0, rng);
  BOOST_TEST(steps.epsilon() == 0.5);
  steps.end_episode();  // the step clock ignores episodes
  BOOST_TEST(steps.epsilon() == 0.5);
  o.epsilon.clock = ScheduleClock::Episode;
  Explorer episodes(2, 4, o);
  for (int i = 0; i < 10; ++i) episodes.select(q, 0, rng);
  BOOST_TEST(episodes.epsilon() == 1.0);
  episodes.end_episode();
  BOOST_TEST(episodes.epsilon() == 0.75);
}

// A huge temperature makes every action equally likely whatever Q says; a tiny
// one is greedy.
BOOST_AUTO_TEST_CASE(boltzmann_is_uniform_when_hot_and_greedy_when_cold) {
  QTable q(1, 4, 0.0);
  q(0, 0) = 1.0;
  q(0, 1) = -3.0;
  q(0, 2) = 0.5;
  ExplorationOptions o;
  o.kind = ExplorationKind::Boltzmann;
  o.temperature = 1e12;
  Explorer hot(1, 4, o);
  Rng rng(5);
  std::array<int, 4> counts{};
  for (int i = 0; i < 40000; ++i) ++counts[static_cast<std::size_t>(hot.select(q, 0, rng))];
  for (const int c : counts) BOOST_TEST(std::abs(c - 10000) < 400);
  o.temperature = 1e-3;
  Explorer cold(1, 4, o);
  for (int i = 0; i < 1000; ++i) BOOST_TEST_REQUIRE(cold.select(q, 0, rng) == 0);
  // Softmax proportions at temperature 1: p(a) ~ exp(Q).
  o.temperature = 1.0;
  Explorer warm(1, 4, o);
  counts = {};
  for (int i = 0; i < 100000; ++i) ++counts[static_cast<std::size_t>(warm.select(q, 0, rng))];
  const double z = std::exp(1.0) + std::exp(-3.0) + std::exp(0.5) + 1.0;
  BOOST_TEST(std::abs(counts[0] / 1e5 - std::exp(1.0) / z) < 0.01);
  BOOST_TEST(std::abs(counts[2] / 1e5 - std::exp(0.5) / z) < 0.01);
}

// The count bonus tries each action of a state once before repeating any, then
// prefers the higher Q until the bonus of the neglected ones catches up.
BOOST_AUTO_TEST_CASE(count_bonus_tries_untried_actions_first) {
  QTable q(1, 4, 0.0);
  q(0, 3) = 0.5;
  ExplorationOptions o;
  o.kind = ExplorationKind::CountBonus;
  o.bonus = 1.0;
  Explorer ucb(1, 4, o);
  Rng rng(2);
  std::array<int, 4> first{};
  for (int i = 0; i < 4; ++i) ++first[static_cast<std::size_t>(ucb.select(q, 0, rng))];
  for (const int c : first) BOOST_TEST(c == 1);
  for (int i = 0; i < 200; ++i) ucb.select(q, 0, rng);
  BOOST_TEST(ucb.count(0, 3) > 150);
  for (int a = 0; a < 3; ++a) BOOST_TEST(ucb.count(0, a) >= 2);
}

BOOST_AUTO_TEST_CASE(goal_distances_are_the_shortest_paths) {
  const auto lake = make_lake("8x8", false);
  const std::vector<int> d = goal_distances(lake.mdp);
  BOOST_TEST(d[0] == 14);
  BOOST_TEST(d[63] == 0);
  BOOST_TEST(d[19] == -1);  // a hole leads nowhere
  const auto small = make_lake("4x4", true);
  BOOST_TEST(goal_distances(small.mdp)[0] == 6);
}

// Ng et al.: with F = gamma Phi(s') - Phi(s) and Phi = 0 at terminals,
// Q*_shaped(s, a) = Q*(s, a) - Phi(s) exactly, so the optimal policy is kept.
BOOST_AUTO_TEST_CASE(potential_shaping_keeps_the_optimal_policy_exactly) {
  for (const bool slippery : {false, true}) {
    const auto lake = make_lake("8x8", slippery);
    ShapingOptions so;
    so.kind = ShapingKind::Potential;
    so.gamma = 0.95;
    const RewardShaping shaping(lake.mdp, so);
    BOOST_TEST(!changes_task(so.kind));
    BOOST_TEST(shaping.potential()[0] == std::pow(0.95, 14));
    BOOST_TEST(shaping.potential()[63] == 0.0);
    ValueIterationOptions vo;
    vo.gamma = 0.95;
    const auto plain = value_iteration(lake.mdp, vo);
    const auto shaped = value_iteration(shaped_mdp(lake.mdp, shaping), vo);
    double worst = 0.0;
    for (int s = 0; s < 64; ++s) {
      if (shaping.is_terminal(s)) continue;
      for (int a = 0; a < 4; ++a) {
        const std::size_t i = static_cast<std::size_t>(s * 4 + a);
        worst = std::max(worst,
                         std::abs(shaped.Q[i] + shaping.potential()[std::size_t(s)] - plain.Q[i]));
      }
    }
    BOOST_TEST(worst < 1e-9, "slippery " << slippery << ": worst " << worst);
    BOOST_TEST(policy_success_probability(lake.mdp, shaped.policy, std::nullopt) ==
               policy_success_probability(lake.mdp, plain.policy, std::nullopt));
  }
}

// The hole-blind potential: Phi = gamma^(Manhattan distance to the goal),
// zero at holes and the goal; it keeps the optimal policy as exactly as the
// true-distance one, and differs from it where a hole forces a detour.
BOOST_AUTO_TEST_CASE(the_grid_potential_ignores_holes_and_keeps_the_policy) {
  for (const bool slippery : {false, true}) {
    const auto lake = make_lake("8x8", slippery);
    ShapingOptions so;
    so.kind = ShapingKind::PotentialGrid;
    so.gamma = 0.95;
    so.grid_columns = 8;
    const RewardShaping grid(lake.mdp, so);
    BOOST_TEST(!changes_task(so.kind));
    so.kind = ShapingKind::Potential;
    const RewardShaping exact(lake.mdp, so);
    int differ = 0;
    for (int s = 0; s < 64; ++s) {
      if (grid.is_terminal(s)) {
        BOOST_TEST(grid.potential()[std::size_t(s)] == 0.0);
        continue;
      }
      const int d = (7 - s / 8) + (7 - s % 8);
      BOOST_TEST(grid.potential()[std::size_t(s)] == std::pow(0.95, d), "state " << s);
      differ += grid.potential()[std::size_t(s)] != exact.potential()[std::size_t(s)];
    }
    BOOST_TEST(differ > 0);
    ValueIterationOptions vo;
    vo.gamma = 0.95;
    const auto plain = value_iteration(lake.mdp, vo);
    const auto shaped = value_iteration(shaped_mdp(lake.mdp, grid), vo);
    BOOST_TEST(policy_success_probability(lake.mdp, shaped.policy, std::nullopt) ==
               policy_success_probability(lake.mdp, plain.policy, std::nullopt));
  }
  ShapingOptions bad;
  bad.kind = ShapingKind::PotentialGrid;
  bad.grid_columns = 7;
  BOOST_CHECK_EXCEPTION(RewardShaping(make_lake("8x8", false).mdp, bad), Error,
                        [](const Error& e) { return names(e, "grid_columns = 7"); });
}

// A large step penalty makes a quick hole better than a long careful walk on
// the slippery 4x4: the shaped task's optimal policy succeeds less often.
BOOST_AUTO_TEST_CASE(non_potential_shaping_changes_the_task) {
  const auto lake = make_lake("4x4", true);
  ShapingOptions so;
  so.kind = ShapingKind::StepPenalty;
  so.step_penalty = 0.2;
  BOOST_TEST(changes_task(so.kind));
  const RewardShaping penalty(lake.mdp, so);
  ValueIterationOptions vo;
  vo.gamma = 0.99;
  const auto plain = value_iteration(lake.mdp, vo);
  const auto shaped = value_iteration(shaped_mdp(lake.mdp, penalty), vo);
  const double best = policy_success_probability(lake.mdp, plain.policy, std::nullopt);
  const double rushed = policy_success_probability(lake.mdp, shaped.policy, std::nullopt);
  BOOST_TEST_MESSAGE("slippery 4x4 success: optimal " << best << ", step penalty 0.2 " << rushed);
  BOOST_TEST(rushed < best - 0.1);

  so.kind = ShapingKind::HolePenalty;
  const RewardShaping hole(lake.mdp, so);
  BOOST_TEST(hole.reward({4, 2, 0.0, 5, true}) == -1.0);  // 5 is a hole
  BOOST_TEST(hole.reward({14, 2, 1.0, 15, true}) == 1.0);
  BOOST_TEST(hole.reward({0, 2, 0.0, 1, false}) == 0.0);
  so.kind = ShapingKind::ScaledGoal;
  const RewardShaping scaled(lake.mdp, so);
  BOOST_TEST(scaled.reward({14, 2, 1.0, 15, true}) == 10.0);
  // The notebook's rewards replace the lake's: -1 a step, +-100 at the end,
  // nothing on a terminal state's own loop.
  so.kind = ShapingKind::Notebook;
  BOOST_TEST(changes_task(so.kind));
  BOOST_TEST(to_string(shaping_from_string("notebook")) == "notebook");
  const RewardShaping notebook(lake.mdp, so);
  BOOST_TEST(notebook.reward({0, 2, 0.0, 1, false}) == -1.0);
  BOOST_TEST(notebook.reward({4, 2, 0.0, 5, true}) == -100.0);
  BOOST_TEST(notebook.reward({14, 2, 1.0, 15, true}) == 100.0);
  BOOST_TEST(notebook.reward({5, 0, 0.0, 5, true}) == 0.0);
  so.terminal_reward = -1.0;
  BOOST_CHECK_THROW(so.validate(), Error);
  BOOST_CHECK_EXCEPTION(shaping_from_string("distance"), Error, [](const Error& e) {
    return names(e, "potential, potential-grid, step-penalty");
  });
}

// The BFS potential penalises every wrong move and every hole, so epsilon-greedy
// Q-learning from Q = 0 finds the goal and the 14-step path far sooner; the
// records keep the true 0/1 reward.
BOOST_AUTO_TEST_CASE(potential_shaping_speeds_up_learning_on_the_true_reward) {
  const auto lake = make_lake("8x8", false);
  ShapingOptions so;
  so.kind = ShapingKind::Potential;
  const RewardShaping shaping(lake.mdp, so);
  std::vector<int> plain_n1, shaped_n1, shaped_opt;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    for (const bool shaped : {false, true}) {
      DynaQOptions o;
      o.planning_steps = 5;
      DynaQAgent agent(64, 4, o, seed);
      auto lake_copy = make_lake("8x8", false);
      TrainOptions t;
      t.episodes = shaped ? 200 : 1500;
      t.seed = seed;
      t.oracle = &lake.mdp;
      t.eval_horizon = 14;
      t.shaping = shaped ? &shaping : nullptr;
      const auto r = train(agent, lake_copy.env, t);
      for (const auto& e : r.episodes)
        BOOST_TEST_REQUIRE(e.episode_return == (e.reached_goal ? 1.0 : 0.0));
      (shaped ? shaped_n1 : plain_n1).push_back(r.n1.value_or(100000));
      if (shaped) shaped_opt.push_back(r.first_optimal_episode.value_or(100000));
    }
  }
  BOOST_TEST_MESSAGE("N1 median: plain " << median(plain_n1) << ", potential shaping "
                                         << median(shaped_n1) << "; shaped first optimal median "
                                         << median(shaped_opt));
  BOOST_TEST(median(shaped_n1) * 5 < median(plain_n1));
  BOOST_TEST(median(shaped_opt) <= 100.0);
}

// Dyna-Q+ on a lake whose hole next to the start freezes over: Dyna-Q's model
// says "hole" forever and its greedy behaviour never looks again; Dyna-Q+'s
// bonus on the long-untried action sends it back, and it finds the shortcut.
// gamma 0.5 keeps the self-loop bonuses (inflated by 1 / (1 - gamma)) below
// the path's value, so the agent does not wander. Measured (seeds 0..4): the
// 2-step path in 326..343 of the 500 episodes after the change.
BOOST_AUTO_TEST_CASE(dyna_q_plus_re_explores_a_changed_lake) {
  auto before = lake_from_text("SHG\nFFF\n", 100);
  auto after = lake_from_text("SFG\nFFF\n", 100);
  const int right = 2;
  int plus_found = 0;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    for (const double kappa : {0.0, 0.005}) {
      DynaQOptions o;
      o.planning_steps = 10;
      o.exploration = ExplorationOptions::epsilon_greedy(0.0);
      o.kappa = kappa;
      o.gamma = 0.5;
      DynaQAgent agent(6, 4, o, seed);
      train(agent, before, 200, seed);
      BOOST_TEST_REQUIRE(agent.deterministic_model().at(0, right).terminated);
      const auto r = train(agent, after, 500, seed + 100);
      const bool found = !agent.deterministic_model().at(0, right).terminated;
      int short_cuts = 0;
      for (const auto& e : r.episodes) short_cuts += e.reached_goal && e.steps == 2 ? 1 : 0;
      BOOST_TEST_MESSAGE("seed " << seed << " kappa " << kappa << ": shortcut found " << found
                                 << ", 2-step episodes " << short_cuts);
      if (kappa == 0.0) {
        BOOST_TEST(!found);
        BOOST_TEST(short_cuts == 0);
      } else {
        plus_found += found && short_cuts > 50 ? 1 : 0;
      }
    }
  }
  BOOST_TEST(plus_found == 5);
}

BOOST_AUTO_TEST_CASE(planning_budget_follows_its_schedule) {
  DynaQOptions o;
  Schedule grow;
  grow.shape = ScheduleShape::Linear;
  grow.start = 0.0;
  grow.end = 10.0;
  grow.time = 10.0;
  o.planning_schedule = grow;
  o.initial_q = 1.0;
  DynaQAgent agent(64, 4, o, 3);
  auto lake = make_lake("8x8", false);
  const auto r = train(agent, lake.env, 20, 3);
  std::int64_t expected = 0;
  for (const auto& e : r.episodes) {
    const int n = std::min(10, e.episode - 1);  // n = t during episode t + 1, then 10
    expected += static_cast<std::int64_t>(e.steps) * (1 + n);
    BOOST_TEST_REQUIRE(e.cumulative_updates == expected);
  }
  BOOST_TEST(agent.current_planning_steps() == 10);
  Schedule bad = grow;
  bad.end = -1.0;
  o.planning_schedule = bad;
  BOOST_CHECK_EXCEPTION(DynaQAgent(4, 4, o, 0), Error,
                        [](const Error& e) { return names(e, "planning_schedule: end = -1"); });
}

BOOST_AUTO_TEST_CASE(backups_before_the_first_reward_change_nothing) {
  // Q = 0 and no reward until the first goal: every Dyna-Q and Q-learning
  // backup before it writes 0 onto 0. Prioritized sweeping queues nothing
  // then. After it, changing backups are a part of all backups.
  for (const DynaAgent agent :
       {DynaAgent::Dyna, DynaAgent::QLearning, DynaAgent::PrioritizedSweeping,
        DynaAgent::DynaStochasticExpected}) {
    DynaRunConfig c;
    c.map = "8x8";
    c.agent = agent;
    c.planning = 10;
    c.episodes = 300;
    c.seeds = 3;
    const DynaRun run = run_dyna(c);
    int reached = 0;
    for (const TrainingResult& r : run.results) {
      BOOST_TEST_CONTEXT(to_string(agent)) {
        if (!r.n1) continue;  // no goal in this budget: nothing to split at
        ++reached;
        for (const EpisodeRecord& e : r.episodes) {
          BOOST_TEST(e.cumulative_changing_updates <= e.cumulative_updates);
          if (e.episode < *r.n1) BOOST_TEST(e.cumulative_changing_updates == 0);
        }
        BOOST_TEST(*r.changing_updates_at_first_goal > 0);
        BOOST_TEST(*r.updates_at_first_goal ==
                   r.episodes[static_cast<std::size_t>(*r.n1 - 1)].cumulative_updates);
      }
    }
    BOOST_TEST(reached >= 1, to_string(agent));
    if (agent == DynaAgent::Dyna) {
      // Dyna-Q plans from its first step: most of its backups are no-ops.
      const auto& last = run.results[0].episodes.back();
      BOOST_TEST(last.cumulative_changing_updates < last.cumulative_updates);
    }
  }
}

BOOST_AUTO_TEST_CASE(runs_over_seeds_do_not_depend_on_threads) {
  DynaRunConfig c;
  c.map = "4x4";
  c.agent = DynaAgent::DynaPlus;
  c.planning = 5;
  c.episodes = 60;
  c.seeds = 3;
  c.explore = "ucb";
  c.shaping = ShapingKind::Potential;
  const DynaRun one = run_dyna(c);
  c.threads = 2;
  const DynaRun two = run_dyna(c);
  const auto a = episodes_table(one);
  const auto b = episodes_table(two);
  BOOST_TEST_REQUIRE(a.rows.size() == 180u);
  BOOST_TEST((a.rows == b.rows));
  BOOST_TEST(one.summary.total_updates == two.summary.total_updates);
  BOOST_TEST(one.summary.optimal_success_probability == 1.0);
  BOOST_TEST(one.summary.shortest_path.value_or(-1) == 6);
}

BOOST_AUTO_TEST_CASE(agent_names_round_trip_and_bad_ones_list_the_valid) {
  const std::vector<std::string> all = dyna_agent_names();
  BOOST_TEST_REQUIRE(all.size() == 8u);
  for (const std::string& n : all) BOOST_TEST(to_string(parse_dyna_agent(n, "agent")) == n);
  BOOST_TEST((parse_dyna_agent("ps-stoch", "agent") == DynaAgent::PrioritizedSweepingStochastic));
  BOOST_CHECK_EXCEPTION(parse_dyna_agent("sarsa", "agent"), Error, [](const Error& e) {
    return std::string(e.what()) ==
           "unknown agent 'sarsa' (valid: q, dyna, dyna-stoch, dyna-stoch-expected, dyna-plus, ps, "
           "ps-stoch, time-aware)";
  });
  BOOST_CHECK_EXCEPTION(shaping_from_string("bonus"), Error,
                        [](const Error& e) { return names(e, "'bonus'"); });
}

BOOST_AUTO_TEST_CASE(bad_run_settings_name_the_value) {
  const auto fails = [](auto change, const std::string& text) {
    DynaRunConfig c;
    c.episodes = 1;
    c.seeds = 1;
    change(c);
    BOOST_CHECK_EXCEPTION(run_dyna(c), Error, [&](const Error& e) { return names(e, text); });
  };
  fails([](DynaRunConfig& c) { c.explore = "softmax"; }, "'softmax'");
  fails([](DynaRunConfig& c) { c.planning = -2; }, "planning = -2");
  fails([](DynaRunConfig& c) { c.agent = DynaAgent::PrioritizedSweeping, c.planning = 0; },
        "planning = 0 must be >= 1 for agent ps");
  fails([](DynaRunConfig& c) { c.alpha = 0.0; }, "alpha = 0");
  fails([](DynaRunConfig& c) { c.gamma = 1.5; }, "gamma = 1.5");
  fails([](DynaRunConfig& c) { c.map = "/nonexistent/map.txt"; }, "/nonexistent/map.txt");
  fails([](DynaRunConfig& c) { c.time_limit = -1; }, "time_limit = -1");
  DynaQOptions o;
  o.kappa = 0.1;
  o.model = PlanningModel::StochasticSample;
  BOOST_CHECK_EXCEPTION(DynaQAgent(4, 4, o, 0), Error,
                        [](const Error& e) { return names(e, "kappa = 0.1"); });
}

BOOST_AUTO_TEST_SUITE_END()
