// One MuZero optimiser step (unrolled loss, backward through the three
// networks, gradient clip, Adam) at the CartPole-v1 defaults: latent 16,
// width 64, ELU, categorical value (41 bins) and reward (11 bins) heads, on a
// random batch of B samples unrolled K steps, with importance weights. The homework notebook's
// update is 57 ms at B = 64, K = 7 (measured side by side, docs/performance.md). shards/threads:
// TrainingOptions::shards and threads (wall time, since two threads share the work).
//   bench_muzero --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/muzero/networks.hpp>
#include <lookahead/rl/muzero/replay_buffer.hpp>
#include <lookahead/rl/muzero/training.hpp>

using namespace lookahead;
using namespace lookahead::muzero;

namespace {

MuZeroNetworksOptions cartpole_networks() {
  MuZeroNetworksOptions o;
  o.observation_size = 4;
  o.num_actions = 2;
  o.latent_size = 16;
  o.representation_hidden = {64};
  o.dynamics_hidden = {64};
  o.prediction_hidden = {64};
  o.activation = Activation::Elu;
  o.value_support = 20;
  o.reward_support = 5;
  o.seed = 1;
  return o;
}

// Targets of the kind replay produces: returns up to 100, rewards 1,
// normalised visit-count policies.
Batch random_batch(int batch, int unroll, std::uint64_t seed) {
  Rng rng(seed);
  Batch b;
  b.observations.resize(4, batch);
  for (Eigen::Index i = 0; i < b.observations.size(); ++i) b.observations.data()[i] = rng.normal();
  b.actions.resize(unroll, batch);
  for (Eigen::Index i = 0; i < b.actions.size(); ++i)
    b.actions.data()[i] = static_cast<int>(rng.uniform() < 0.5);
  b.target_values.resize(unroll + 1, batch);
  for (Eigen::Index i = 0; i < b.target_values.size(); ++i)
    b.target_values.data()[i] = 100.0 * rng.uniform();
  b.target_rewards = Mat::Ones(unroll + 1, batch);
  b.target_rewards.row(0).setZero();
  for (int k = 0; k <= unroll; ++k) {
    Mat p(2, batch);
    for (Eigen::Index j = 0; j < batch; ++j) {
      const double u = rng.uniform();
      p(0, j) = u;
      p(1, j) = 1.0 - u;
    }
    b.target_policies.push_back(p);
  }
  // Importance weights of prioritised replay (the default alpha 0.5),
  // normalised by their maximum as the buffer does.
  b.weights.resize(1, batch);
  for (Eigen::Index j = 0; j < batch; ++j) b.weights(0, j) = 0.5 + 0.5 * rng.uniform();
  b.weights /= b.weights.maxCoeff();
  return b;
}

void BM_MuZeroTrainStep(benchmark::State& state) {
  MuZeroNetworks net(cartpole_networks());
  TrainingOptions options;
  options.shards = static_cast<int>(state.range(2));
  options.threads = static_cast<int>(state.range(3));
  Learner learner(net, options);
  const int batch = static_cast<int>(state.range(0));
  const Batch b = random_batch(batch, static_cast<int>(state.range(1)), 5);
  double loss = 0.0;
  for (auto _ : state) {
    const LossParts parts = learner.train_step(b);
    loss = parts.total;
    benchmark::ClobberMemory();
  }
  state.counters["samples_per_second"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * batch, benchmark::Counter::kIsRate);
  state.SetLabel("last loss " + std::to_string(loss));
}
BENCHMARK(BM_MuZeroTrainStep)
    ->Args({128, 5, 1, 1})
    ->Args({128, 5, 2, 1})
    ->Args({128, 5, 2, 2})
    ->Args({64, 7, 1, 1})
    ->Args({64, 7, 2, 2})
    ->ArgNames({"batch", "unroll", "shards", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
