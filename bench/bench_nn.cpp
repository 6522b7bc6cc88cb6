// Cost of the small dense networks the searches call once per simulation:
// forward and forward+backward of the default MuZero-sized MLP (8 -> 64 ->
// 64 -> 8, ReLU) at batch 1 (tree search) and batch 128 (training), per call.
// BM_Gemm*: the dense matrix product those layers reduce to, as flops/s.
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

// The roofline's ceiling: Eigen's GEMM C = A B (m x k times k x n) in double
// and float, as flops per second (2 m n k per product). Square sizes give
// this core's attainable peak; the MuZero shapes (64 x 18 by 18 x 64: the
// CartPole dynamics layer over 64 leaves; 64 x 34 by 34 x 64 at latent 32)
// say what the networks' layers can reach.
template <class S>
void gemm(benchmark::State& state) {
  using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index m = state.range(0), k = state.range(1), n = state.range(2);
  const M a = random_batch(m, k, 1).cast<S>();
  const M b = random_batch(k, n, 2).cast<S>();
  M c(m, n);
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.counters["flops"] = benchmark::Counter(
      2.0 * static_cast<double>(m * n * k) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}
void BM_GemmDouble(benchmark::State& state) {
  gemm<double>(state);
}
void BM_GemmFloat(benchmark::State& state) {
  gemm<float>(state);
}
// The ceiling's shapes, then the networks' own (a dynamics layer over 64
// leaves at latent 16 and 32, a hidden layer over a batch of 128).
void gemm_shapes(benchmark::internal::Benchmark* b) {
  b->Args({256, 256, 256})
      ->Args({512, 512, 512})
      ->Args({64, 18, 64})
      ->Args({64, 34, 64})
      ->Args({64, 64, 128})
      ->ArgNames({"m", "k", "n"});
}
BENCHMARK(BM_GemmDouble)->Apply(gemm_shapes);
BENCHMARK(BM_GemmFloat)->Apply(gemm_shapes);

}  // namespace

BENCHMARK_MAIN();
