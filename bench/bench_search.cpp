// Tree-search throughput (UCT, pUCT, Gumbel, naive depth search) on CartPole-v1 through the true
// simulator (SimulatorModel: clone + step, random rollouts of at most 50 steps): one search per
// iteration from a fixed seeded state, reported as simulations per second. Rollouts dominate, so
// this is the simulator's speed as much as the tree's.
//   bench_search --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// pUCT over MuZero's learned model (BM_puct_muzero*): the default networks of
// rl/muzero at latent 32 and 64, MLP width 64 and 128, network inference
// included, one thread; Batched runs B trees with one batched network call
// per simulation (MuZeroNetworks' recurrent_inference_batch), in float64 or
// float32.
#include <benchmark/benchmark.h>

#include <memory>
#include <span>
#include <vector>

#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/depth_search.hpp>
#include <lookahead/rl/search/gumbel.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>
#ifdef LOOKAHEAD_BENCH_MUZERO
#include <lookahead/rl/muzero/networks.hpp>
#include <lookahead/rl/nn/evaluator.hpp>
#endif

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

#ifdef LOOKAHEAD_BENCH_MUZERO
muzero::MuZeroNetworksOptions muzero_options(int latent, int width) {
  muzero::MuZeroNetworksOptions o;
  o.observation_size = 4;  // CartPole
  o.num_actions = 2;
  o.latent_size = latent;
  o.representation_hidden = {width};
  o.dynamics_hidden = {width};
  o.prediction_hidden = {width};
  o.seed = 3;
  return o;
}

const Vec kObservation = (Vec(4) << 0.01, -0.02, 0.03, 0.04).finished();

void BM_puct_muzero(benchmark::State& state) {
  muzero::MuZeroNetworks net(
      muzero_options(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))));
  Puct puct({.simulations = static_cast<int>(state.range(2)), .discount = 0.997, .seed = 1});
  long long simulations = 0;
  for (auto _ : state) {
    const SearchResult r = puct.search_from_observation(net, kObservation);
    simulations += r.simulations;
    benchmark::DoNotOptimize(r.action);
  }
  state.counters["simulations_per_second"] =
      benchmark::Counter(static_cast<double>(simulations), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_puct_muzero)
    ->ArgsProduct({{32, 64}, {64, 128}, {50, 200}})
    ->ArgNames({"latent", "width", "simulations"})
    ->Unit(benchmark::kMicrosecond);

// The model alone: one recurrent inference (dynamics + prediction of
// MuZeroNetworks, as pUCT calls it), to split a simulation's time between
// the network and the tree.
void BM_MuZeroRecurrentInference(benchmark::State& state) {
  muzero::MuZeroNetworks net(
      muzero_options(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))));
  Inference out;
  for (auto _ : state) {
    net.begin_search();
    net.initial_inference_from_observation(kObservation, out);
    net.recurrent_inference(out.state, 1, out);
    benchmark::DoNotOptimize(out.value);
  }
  state.counters["inferences_per_second"] = benchmark::Counter(
      2.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MuZeroRecurrentInference)
    ->ArgsProduct({{32, 64}, {64, 128}})
    ->ArgNames({"latent", "width"})
    ->Unit(benchmark::kMicrosecond);

// Times a batched search (BatchedPuct or BatchedGumbel) over one tree per
// option from CartPole's observation.
template <class Batched, class Options>
void time_batched(benchmark::State& state, muzero::MuZeroNetworks& net,
                  std::vector<Options> options) {
  const std::size_t trees = options.size();
  Batched batched(std::move(options));
  const std::vector<Vec> observations(trees, kObservation);
  long long simulations = 0;
  for (auto _ : state) {
    const auto results = batched.search_from_observations(net, observations);
    for (const SearchResult& r : results) simulations += r.simulations;
    benchmark::DoNotOptimize(results.front().action);
  }
  state.counters["simulations_per_second"] =
      benchmark::Counter(static_cast<double>(simulations), benchmark::Counter::kIsRate);
}

// BatchedPuct over B trees on MuZeroNetworks itself: each simulation step
// is one recurrent_inference_batch, i.e. one matrix product per layer for
// the B leaves, in the search precision (0: float64, 1: float32).
void BM_puct_muzero_batched(benchmark::State& state) {
  muzero::MuZeroNetworks net(
      muzero_options(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))));
  net.set_search_precision(state.range(3) == 0 ? nn::Precision::Float64 : nn::Precision::Float32);
  const int trees = static_cast<int>(state.range(2));
  std::vector<PuctOptions> options;
  for (int i = 0; i < trees; ++i)
    options.push_back(
        {.simulations = 200, .discount = 0.997, .seed = static_cast<std::uint64_t>(i)});
  time_batched<BatchedPuct>(state, net, std::move(options));
}
BENCHMARK(BM_puct_muzero_batched)
    ->ArgsProduct({{32}, {64}, {1, 16, 64}, {0, 1}})
    ->ArgsProduct({{64}, {128}, {64}, {0, 1}})
    ->ArgNames({"latent", "width", "trees", "float32"})
    ->Unit(benchmark::kMicrosecond);

// BatchedGumbel likewise (16 simulations per tree, 2 considered actions).
void BM_gumbel_muzero_batched(benchmark::State& state) {
  muzero::MuZeroNetworks net(muzero_options(32, 64));
  net.set_search_precision(state.range(1) == 0 ? nn::Precision::Float64 : nn::Precision::Float32);
  const int trees = static_cast<int>(state.range(0));
  std::vector<GumbelOptions> options;
  for (int i = 0; i < trees; ++i)
    options.push_back({.simulations = 16, .seed = static_cast<std::uint64_t>(i)});
  time_batched<BatchedGumbel>(state, net, std::move(options));
}
BENCHMARK(BM_gumbel_muzero_batched)
    ->ArgsProduct({{1, 64}, {0, 1}})
    ->ArgNames({"trees", "float32"})
    ->Unit(benchmark::kMicrosecond);
#endif

}  // namespace

BENCHMARK_MAIN();
