// Cost of the small dense networks the searches call once per simulation:
// forward and forward+backward of the default MuZero-sized MLP (8 -> 64 ->
// 64 -> 8, ReLU) at batch 1 (tree search) and batch 128 (training), per call.
//   bench_nn --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/nn/layers.hpp>
#include <lookahead/rl/nn/mlp.hpp>

using namespace lookahead;
using namespace lookahead::nn;

namespace {

Mat random_batch(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  Rng rng(seed);
  Mat m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

Mlp default_network() {
  return Mlp(make_mlp_spec({8, 64, 64, 8}, "relu"), 1);
}

void BM_MlpForward(benchmark::State& state) {
  Mlp mlp = default_network();
  const Mat x = random_batch(8, state.range(0), 2);
  for (auto _ : state) {
    const Mat& y = mlp.forward(x);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_MlpForward)->Arg(1)->Arg(128)->Unit(benchmark::kMicrosecond);

void BM_MlpForwardBackward(benchmark::State& state) {
  Mlp mlp = default_network();
  const Mat x = random_batch(8, state.range(0), 2);
  const Mat dy = random_batch(8, state.range(0), 3);
  for (auto _ : state) {
    mlp.zero_grad();
    mlp.forward(x);
    const Mat& dx = mlp.backward(dy);
    benchmark::DoNotOptimize(dx.data());
    benchmark::DoNotOptimize(mlp.gradients().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_MlpForwardBackward)->Arg(1)->Arg(128)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
