// search-vs-exhaustive: MCTS against a full-width depth search at equal
// model calls — on CartPole with rollout or zero leaves, and on the 4x4 lake
// with no evaluation function at all.
#include <string>
#include <vector>

#include <lookahead/rl/search/depth_search.hpp>
#include <lookahead/rl/search/search_statistics.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace search_common;
using search::DepthSearch;
using search::SimulatorModel;
using search::SimulatorModelOptions;
using search::TreeShape;
using search::Uct;

// CartPole: depth search to d (2^(d+1) − 2 model calls) against UCT with as
// many simulations.
ExperimentTable cartpole_table(const ExperimentSettings& s, int seeds, int max_steps) {
  const std::vector<int> depths =
      s.int_sweep("search-vs-exhaustive", "depth",
                  by_profile(s, std::vector<int>{2, 4}, std::vector<int>{2, 4, 6, 8},
                             std::vector<int>{2, 4, 6, 8, 10}),
                  1);
  auto t =
      make_table("",
                 "CartPole-v1: depth search to d (2^(d+1) − 2 model calls) with rollout "
                 "or zero leaf values, against UCT with as many simulations",
                 {"depth", "model_calls", "depth_rollout_return", "depth_zero_return", "uct_return",
                  "uct_max_depth", "uct_nodes_deepest_level", "full_width_depth_same_nodes"});
  int done = 0;
  const int total = static_cast<int>(depths.size()) + 1;
  for (const int d : depths) {
    const int calls = (1 << (d + 1)) - 2;
    auto depth_run = [&](bool zero) {
      return episodes(
          s, seeds,
          [&, zero](std::uint64_t seed) {
            auto env = make_env("cartpole");
            SimulatorModelOptions mo{.discount = 1.0, .rollout_depth = 50, .seed = seed + 11};
            if (zero) mo.value_function = [](const Environment&) { return 0.0; };
            SimulatorModel m(*env, mo);
            DepthSearch ds({.depth = d, .discount = 1.0, .seed = seed});
            return run_episode(ds, m, *env, seed, max_steps);
          },
          zero ? 100 : 0);
    };
    const EpisodeStats dr = depth_run(false);
    const EpisodeStats dz = depth_run(true);
    CartPoleSearch cp;
    cp.simulations = calls;
    cp.max_steps = max_steps;
    const EpisodeStats u = episodes(
        s, seeds, [&](std::uint64_t seed) { return uct_cartpole(cp, seed); }, 200);
    auto env = make_env("cartpole");
    env->reset(run_seed(s, 3));
    SimulatorModel m(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 3});
    Uct uct({.simulations = calls, .exploration = 20.0, .discount = 1.0, .seed = 5});
    const TreeShape shape = measure_tree_shape(uct, m, *env);
    t.table.rows.push_back({double(d), double(calls), dr.mean_return, dz.mean_return, u.mean_return,
                            double(shape.max_depth), double(shape.nodes_per_depth.back()),
                            double(shape.full_width_depth)});
    s.report_progress(++done, total);
  }
  return t;
}

// No evaluation function and a sparse reward: the 4x4 lake's goal is 6
// steps away, so a full-width search sees nothing above depth 6 (4^6
// sequences); UCT's rollouts reach it.
ExperimentTable lake_table(const ExperimentSettings& s) {
  auto lake = make_table("lake",
                         "Non-slippery FrozenLake 4x4 with no evaluation function: "
                         "full-width search cost b^d and success, against UCT with "
                         "random rollouts at the same number of model calls",
                         {"depth", "model_calls", "depth_success", "uct_success", "uct_max_depth"});
  const std::vector<int> lake_depths =
      s.int_sweep("search-vs-exhaustive", "lake_depth",
                  by_profile(s, std::vector<int>{2, 3}, std::vector<int>{2, 3, 4, 5},
                             std::vector<int>{2, 3, 4, 5, 6}),
                  2);
  const int lake_seeds = s.seeds_or(by_profile(s, 2, 5, 8));
  for (const int d : lake_depths) {
    long long calls = 0, level = 1;
    for (int i = 1; i <= d; ++i) calls += (level *= 4);
    const EpisodeStats dz = episodes(
        s, lake_seeds,
        [&](std::uint64_t seed) {
          auto env = make_env("frozenlake", "4x4", false);
          SimulatorModelOptions mo{.discount = 0.95, .rollout_depth = 30, .seed = seed};
          mo.value_function = [](const Environment&) { return 0.0; };
          SimulatorModel m(*env, mo);
          DepthSearch ds({.depth = d, .discount = 0.95, .seed = seed});
          return run_episode(ds, m, *env, seed, 100);
        },
        300);
    const EpisodeStats u = episodes(
        s, lake_seeds,
        [&](std::uint64_t seed) {
          return uct_lake("4x4", static_cast<int>(calls), 0.5, seed, 100);
        },
        400);
    lake.table.rows.push_back({double(d), double(calls), dz.success, u.success, u.mean_max_depth});
  }
  return lake;
}

ExperimentResult run(const ExperimentSettings& s) {
  ExperimentResult out;
  const int seeds = s.seeds_or(by_profile(s, 2, 5, 8));
  const int max_steps = by_profile(s, 60, 500, 500);
  out.tables.push_back(cartpole_table(s, seeds, max_steps));
  out.tables.push_back(lake_table(s));
  const int total = static_cast<int>(out.tables[0].table.rows.size()) + 1;
  s.report_progress(total, total);

  const auto& r = out.tables[0].table.rows.back();
  FindingBuilder f;
  f << "With " << f.num("calls", r[1]) << " model calls per move, depth search reaches depth "
    << f.num("depth", r[0]) << " in every direction while UCT's asymmetric tree reaches depth "
    << f.num("uct_depth", r[5]) << " (a full-width tree of as many nodes: depth "
    << f.num("full_width_depth", r[7]) << "). Returns: depth search with rollout leaves "
    << f.num("depth_rollout", r[2]) << ", with no evaluation (leaf value 0) "
    << f.num("depth_zero", r[3]) << ", UCT " << f.num("uct", r[4]) << ".";
  // One seeded search's tree: deterministic; depths are whole numbers.
  f.add({.name = "depth_gain",
         .what = "UCT's depth minus the full-width depth",
         .effect = r[5] - r[0],
         .deterministic = true});
  out.findings.push_back(f.judged("mcts-asymmetric"));
  const auto& l0 = out.tables[1].table.rows.front();
  const auto& l = out.tables[1].table.rows.back();
  FindingBuilder g;
  g << "On the 4x4 lake without an evaluation function (the goal is 6 steps away, every other "
       "reward 0), full-width search to depth "
    << g.num("lake_depth_few", l0[0]) << " (" << g.num("lake_calls_few", l0[1])
    << " model calls per move) succeeded " << g.num("depth_success_few", l0[2])
    << " of the time and UCT with random rollouts and as many calls "
    << g.num("uct_success_few", l0[3]) << "; depth search needed depth "
    << g.num("lake_depth", l[0]) << " (" << g.num("lake_calls", l[1])
    << " calls, b^d growth) to succeed " << g.num("depth_success", l[2]) << " of the time (UCT "
    << g.num("uct_success", l[3])
    << "): it sees the goal only within d steps and wanders among equal zeros elsewhere, while "
       "rollouts carry the goal's reward back from beyond the tree.";
  const int lake_seeds = s.seeds_or(by_profile(s, 2, 5, 8));
  g.add({.name = "success_gain",
         .what = "UCT's success minus depth search's at the shallowest depth",
         .effect = l0[3] - l0[2],
         .standard_error =
             std::hypot(proportion_se(l0[3], lake_seeds), proportion_se(l0[2], lake_seeds)),
         .n = lake_seeds});
  out.findings.push_back(g.judged("mcts-no-evaluation"));
  return out;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "search-vs-exhaustive";
  s.family = "search";
  s.title = "Q9: MCTS against a full-width depth search at equal model calls";
  s.questions = {"1.9"};
  s.params = {
      {"depth", "CartPole depth-search depths d (2^(d+1) - 2 model calls)", 1, 14, true, true},
      {"lake_depth", "FrozenLake full-width depths d (4 + ... + 4^d model calls)", 1, 8, true,
       true}};
  s.figures = {
      {"",
       "CartPole-v1: full-width depth search against UCT at equal model calls",
       {{"model calls per move",
         "mean return",
         {lp("model_calls", "depth_rollout_return", "depth search, rollout leaves"),
          lp("model_calls", "depth_zero_return", "depth search, no evaluation"),
          lp("model_calls", "uct_return", "UCT")},
         true},
        {"model calls per move",
         "depth reached",
         {lp("model_calls", "depth", "depth search"), lp("model_calls", "uct_max_depth", "UCT")},
         true}}},
      {"lake",
       "FrozenLake 4x4 without an evaluation function: success at equal model calls",
       {{"model calls per move",
         "success",
         {lp("model_calls", "depth_success", "full-width depth search"),
          lp("model_calls", "uct_success", "UCT with rollouts")},
         true}}}};
  s.expected_seconds = {1, 4, 45};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
