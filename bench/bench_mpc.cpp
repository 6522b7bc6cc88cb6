// Time per MPC control step of each solver family on the homework's problem
// (Pendulum-v1 swing-up from hanging down, 200 steps), and batch throughput.
//   build/release/bin/bench_mpc --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Each iteration runs one whole closed-loop episode; items_per_second is
// control steps (problems) per second, so 1e6 / items_per_second is the time
// per control step in microseconds.
#include <benchmark/benchmark.h>

#include <memory>
#include <numbers>
#include <string>

#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/batch.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/solver_registry.hpp>

using namespace lookahead;

namespace {

ShootingProblem problem(int horizon) {
  return ShootingProblem(std::make_shared<GymPendulumDynamics>(),
                         std::make_shared<QuadraticCost>(pendulum_swingup_cost()), nullptr, horizon,
                         Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
}

std::unique_ptr<Environment> hanging(int) {
  auto env = std::make_unique<TimeLimit>(std::make_unique<PendulumEnv>(), 200);
  env->reset(0);
  env->set_state(Vec{{std::numbers::pi, 0.0}});
  return env;
}

void episode_benchmark(benchmark::State& state, const SolverFactory& make, int horizon,
                       const std::string& label = "") {
  const ShootingProblem p = problem(horizon);
  double reward = 0.0;
  for (auto _ : state) {
    auto env = hanging(0);
    MpcController ctl(p, make(0));
    const ClosedLoopResult r = run_closed_loop(*env, ctl, 200);
    // (DoNotOptimize on a double lvalue miscompiles with GCC in benchmark 1.7.)
    reward = r.total_reward;
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * 200);
  state.SetLabel(label + "total reward " + std::to_string(reward));
}

}  // namespace

// The homework's iLQR: lqr_iter = 5, eps = 1e-2 (mpc.pytorch's settings).
// fixed = 1: BoxIlqr's fixed-size kernel (nx = 2, nu = 1, the default);
// fixed = 0: its dynamic-size kernel forced, for the side-by-side comparison.
std::unique_ptr<TrajectorySolver> homework_ilqr(int lqr_iter, bool fixed) {
  BoxIlqrOptions o;
  o.lqr_iter = lqr_iter;
  o.eps = 1e-2;
  o.fixed_size = fixed;
  return std::make_unique<BoxIlqr>(o);
}

static void BM_IlqrControlStep(benchmark::State& state) {
  const int lqr_iter = static_cast<int>(state.range(1));
  const bool fixed = state.range(2) != 0;
  episode_benchmark(
      state, [lqr_iter, fixed](int) { return homework_ilqr(lqr_iter, fixed); },
      static_cast<int>(state.range(0)));
}
BENCHMARK(BM_IlqrControlStep)
    ->ArgNames({"T", "lqr_iter", "fixed"})
    ->Args({10, 5, 1})
    ->Args({10, 5, 0})
    ->Args({20, 5, 1})
    ->Args({30, 5, 1})
    ->Args({30, 5, 0})
    ->Args({10, 1, 1})
    ->Args({10, 10, 1})
    ->Unit(benchmark::kMillisecond);

// One control tick (MpcController::act into a reused control) and the model
// step that moves the state on (about 15 ns), without the episode's record
// and the environment: what a controller in a loop pays per step.
static void BM_IlqrTick(benchmark::State& state) {
  const int horizon = static_cast<int>(state.range(0));
  const bool fixed = state.range(1) != 0;
  const ShootingProblem p = problem(horizon);
  const GymPendulumDynamics plant;
  MpcController ctl(p, homework_ilqr(5, fixed));
  Vec x{{std::numbers::pi, 0.0}}, next(2), u(1);
  int k = 0;
  for (auto _ : state) {
    ctl.act(x, u);
    plant.step_into(x, u, next);
    std::swap(x, next);
    if (++k == 200) {  // a new swing-up every 200 ticks, as the episodes
      k = 0;
      x << std::numbers::pi, 0.0;
      ctl.reset();
    }
  }
}
BENCHMARK(BM_IlqrTick)
    ->ArgNames({"T", "fixed"})
    ->Args({10, 1})
    ->Args({10, 0})
    ->Args({30, 1})
    ->Args({30, 0})
    ->Unit(benchmark::kMicrosecond);

static void BM_SamplingControlStep(benchmark::State& state) {
  const std::string name = state.range(0) == 0 ? "cem" : "mppi";
  episode_benchmark(
      state,
      [&name](int) {
        SolverSpec spec;
        spec.name = name;
        return make_solver(spec);
      },
      20, name + " T=20, default budget: ");
}
BENCHMARK(BM_SamplingControlStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

static void BM_NloptControlStep(benchmark::State& state) {
  episode_benchmark(
      state,
      [](int) {
        SolverSpec spec;
        spec.name = "nlopt:LD_LBFGS";
        spec.iterations = 50;
        return make_solver(spec);
      },
      20);
}
BENCHMARK(BM_NloptControlStep)->Unit(benchmark::kMillisecond);

// N_BATCH closed-loop episodes on `threads` threads: problems (control steps) per second.
static void BM_IlqrBatch(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const ShootingProblem p = problem(10);
  const bool fixed = state.range(2) != 0;
  const SolverFactory make = [fixed](int) { return homework_ilqr(5, fixed); };
  const auto make_env = [](int i) {
    auto env = std::make_unique<TimeLimit>(std::make_unique<PendulumEnv>(), 200);
    env->reset(static_cast<std::uint64_t>(i));
    return std::unique_ptr<Environment>(std::move(env));
  };
  for (auto _ : state) {
    const auto r = run_closed_loop_batch(p, make, make_env, batch, 200, threads);
    benchmark::DoNotOptimize(r.front().total_reward);
  }
  state.SetItemsProcessed(state.iterations() * batch * 200);
}
BENCHMARK(BM_IlqrBatch)
    ->ArgNames({"batch", "threads", "fixed"})
    ->Args({64, 1, 1})
    ->Args({64, 2, 1})
    ->Args({64, 1, 0})
    ->Args({64, 2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
