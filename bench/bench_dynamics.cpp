// Cost of one step of each world, and of a CVODE interval with and without
// forward sensitivities (the price of exact Jacobians for the solvers).
//   build/release/bin/bench_dynamics --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/pendulum.hpp>

using namespace lookahead;

static void BM_PendulumEnvStep(benchmark::State& state) {
  PendulumEnv env;
  env.reset(0);
  const Vec u = Vec::Constant(1, 1.0);
  for (auto _ : state) benchmark::DoNotOptimize(env.step(u));
}
BENCHMARK(BM_PendulumEnvStep);

static void BM_GymPendulumJacobians(benchmark::State& state) {
  const GymPendulumDynamics f;
  const Vec x{{3.0, 0.5}};
  const Vec u = Vec::Constant(1, 1.0);
  Mat Fx, Fu;
  for (auto _ : state) {
    f.jacobians(x, u, Fx, Fu);
    benchmark::DoNotOptimize(Fx.data());
  }
}
BENCHMARK(BM_GymPendulumJacobians);

static void BM_CartPoleEnvStep(benchmark::State& state) {
  CartPoleEnv env;
  env.reset(0);
  int k = 0;
  for (auto _ : state) {
    const Step s = env.step(Vec::Constant(1, (k++) % 2));
    if (s.terminated) env.reset(static_cast<std::uint64_t>(k));
    benchmark::DoNotOptimize(s.reward);
  }
}
BENCHMARK(BM_CartPoleEnvStep);

static void BM_FrozenLakeSlipperyStep(benchmark::State& state) {
  FrozenLakeOptions o;
  o.slippery = true;
  FrozenLakeEnv env(FrozenLakeMap::named("8x8"), o);
  env.reset(0);
  int k = 0;
  for (auto _ : state) {
    const Step s = env.step(Vec::Constant(1, (k++) % 4));
    if (s.terminated) env.reset(static_cast<std::uint64_t>(k));
    benchmark::DoNotOptimize(s.reward);
  }
}
BENCHMARK(BM_FrozenLakeSlipperyStep);

// One 0.05 s interval of Gymnasium's continuous pendulum at the given tolerance.
static void BM_CvodeStep(benchmark::State& state) {
  const double tol = state.range(0) == 0 ? 1e-6 : 1e-10;
  const bool sens = state.range(1) != 0;
  const CvodeDynamics f(std::make_shared<GymPendulumOde>(), 0.05,
                        CvodeOptions{.rtol = tol, .atol = tol});
  const Vec x{{3.0, 0.5}};
  const Vec u = Vec::Constant(1, 1.0);
  long steps = 0;
  for (auto _ : state) {
    const IntegrationResult r = f.integrate(x, u, sens);
    steps += r.steps;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["cvode_steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_CvodeStep)
    ->ArgNames({"tight", "sens"})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1});

BENCHMARK_MAIN();
