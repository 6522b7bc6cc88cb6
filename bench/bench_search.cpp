// Tree-search throughput (UCT, pUCT, Gumbel, naive depth search) on CartPole-v1 through the true
// simulator (SimulatorModel: clone + step, random rollouts of at most 50 steps): one search per
// iteration from a fixed seeded state, reported as simulations per second. Rollouts dominate, so
// this is the simulator's speed as much as the tree's.
//   bench_search --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>

#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/depth_search.hpp>
#include <lookahead/rl/search/gumbel.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

using namespace lookahead;
using namespace lookahead::search;

namespace {

std::unique_ptr<Environment> cartpole() {
  EnvSpec spec;
  spec.name = "cartpole";
  auto env = make_environment(spec);
  env->reset(42);
  return env;
}

void run(benchmark::State& state, TreeSearch& search, int rollout_depth) {
  auto env = cartpole();
  SimulatorModel model(*env, {.discount = 1.0, .rollout_depth = rollout_depth, .seed = 7});
  int simulations = 0;
  for (auto _ : state) {
    const SearchResult r = search.search(model, *env);
    simulations += r.simulations;
    benchmark::DoNotOptimize(r.action);
  }
  state.counters["simulations_per_second"] =
      benchmark::Counter(static_cast<double>(simulations), benchmark::Counter::kIsRate);
  state.counters["env_steps_per_simulation"] =
      static_cast<double>(model.env_steps()) / static_cast<double>(simulations);
}

void BM_UctCartPole(benchmark::State& state) {
  Uct uct({.simulations = static_cast<int>(state.range(0)), .exploration = 20.0, .seed = 1});
  run(state, uct, static_cast<int>(state.range(1)));
}
BENCHMARK(BM_UctCartPole)
    ->ArgsProduct({{50, 200}, {1, 50}})
    ->ArgNames({"simulations", "rollout_depth"})
    ->Unit(benchmark::kMicrosecond);

void BM_PuctCartPole(benchmark::State& state) {
  Puct puct({.simulations = static_cast<int>(state.range(0)), .discount = 1.0, .seed = 1});
  run(state, puct, static_cast<int>(state.range(1)));
}
BENCHMARK(BM_PuctCartPole)
    ->ArgsProduct({{50, 200}, {1, 50}})
    ->ArgNames({"simulations", "rollout_depth"})
    ->Unit(benchmark::kMicrosecond);

void BM_GumbelCartPole(benchmark::State& state) {
  GumbelSearch gumbel(
      {.simulations = static_cast<int>(state.range(0)),
       .discount = 1.0,
       .interior = state.range(2) == 0 ? GumbelInterior::Deterministic : GumbelInterior::Puct,
       .seed = 1});
  run(state, gumbel, static_cast<int>(state.range(1)));
}
BENCHMARK(BM_GumbelCartPole)
    ->ArgsProduct({{16, 200}, {1, 50}, {0, 1}})
    ->ArgNames({"simulations", "rollout_depth", "puct_interior"})
    ->Unit(benchmark::kMicrosecond);

// Full width: sum_{i=1..d} 2^i model calls per search, each a clone + step
// plus the leaf's rollout, so "simulations" here counts model calls.
void BM_DepthSearchCartPole(benchmark::State& state) {
  DepthSearch depth({.depth = static_cast<int>(state.range(0)), .discount = 1.0, .seed = 1});
  run(state, depth, static_cast<int>(state.range(1)));
  state.counters["model_calls_per_search"] = static_cast<double>(depth.model_calls());
}
BENCHMARK(BM_DepthSearchCartPole)
    ->ArgsProduct({{4, 8, 12}, {1, 10}})
    ->ArgNames({"depth", "rollout_depth"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
