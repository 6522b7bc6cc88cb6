// Tabular value-update throughput (rl/tabular) on FrozenLake 8x8 transitions
// drawn from its P table: Q-learning (one update per real step), Dyna-Q
// planning with the deterministic model and with expected updates over the
// count model, and prioritized sweeping. Each reports value updates per
// second as a counter (real and planned backups alike, as value_updates()
// counts them); the transitions are generated before the timed loop.
//   bench_tabular --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/prioritized_sweeping.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>

using namespace lookahead;
using namespace lookahead::tabular;

namespace {

TabularMdp lake(bool slippery) {
  FrozenLakeOptions o;
  o.slippery = slippery;
  return TabularMdp::from_frozen_lake(FrozenLakeEnv(FrozenLakeMap::named("8x8"), o));
}

// Transitions from uniformly drawn non-terminal (s, a), next states drawn from P.
std::vector<Experience> transitions(const TabularMdp& mdp, std::size_t count) {
  Rng rng(7);
  std::vector<int> live;
  for (int s = 0; s < mdp.num_states(); ++s) {
    bool terminal = true;  // FrozenLake's terminal cells loop on themselves
    for (const auto& o : mdp.outcomes(s, 0))
      terminal = terminal && o.next_state == s && o.terminated;
    if (!terminal) live.push_back(s);
  }
  std::vector<Experience> out;
  out.reserve(count);
  while (out.size() < count) {
    const int s = live[rng.below(live.size())];
    const int a = static_cast<int>(rng.below(static_cast<std::uint64_t>(mdp.num_actions())));
    double u = rng.uniform();
    for (const auto& o : mdp.outcomes(s, a)) {
      u -= o.prob;
      if (u < 0.0 || &o == &mdp.outcomes(s, a).back()) {
        out.push_back({s, a, o.reward, o.next_state, o.terminated});
        break;
      }
    }
  }
  return out;
}

// Feeds the transitions round-robin; the counter is the agent's backups per second.
void feed(benchmark::State& state, TabularAgent& agent, const std::vector<Experience>& data,
          std::size_t warmup) {
  for (std::size_t i = 0; i < warmup; ++i) agent.observe(data[i % data.size()]);
  const std::int64_t before = agent.value_updates();
  std::size_t i = warmup;
  for (auto _ : state) {
    agent.observe(data[i++ % data.size()]);
    benchmark::DoNotOptimize(agent.q()(0, 0));
  }
  state.counters["updates_per_second"] = benchmark::Counter(
      static_cast<double>(agent.value_updates() - before), benchmark::Counter::kIsRate);
}

void BM_QLearning(benchmark::State& state) {
  const TabularMdp mdp = lake(false);
  const auto data = transitions(mdp, 1 << 16);
  DynaQOptions o;  // n = 0: Q-learning
  DynaQAgent agent(mdp.num_states(), mdp.num_actions(), o, 1);
  feed(state, agent, data, 0);
}
BENCHMARK(BM_QLearning);

void BM_DynaDeterministic(benchmark::State& state) {
  const TabularMdp mdp = lake(false);
  const auto data = transitions(mdp, 1 << 16);
  DynaQOptions o;
  o.planning_steps = static_cast<int>(state.range(0));
  DynaQAgent agent(mdp.num_states(), mdp.num_actions(), o, 1);
  feed(state, agent, data, 5000);  // a full model first
}
BENCHMARK(BM_DynaDeterministic)->Arg(10)->Arg(50);

void BM_DynaStochasticExpected(benchmark::State& state) {
  const TabularMdp mdp = lake(true);
  const auto data = transitions(mdp, 1 << 16);
  DynaQOptions o;
  o.planning_steps = static_cast<int>(state.range(0));
  o.model = PlanningModel::StochasticExpected;
  DynaQAgent agent(mdp.num_states(), mdp.num_actions(), o, 1);
  feed(state, agent, data, 5000);
}
BENCHMARK(BM_DynaStochasticExpected)->Arg(10)->Arg(50);

void BM_PrioritizedSweeping(benchmark::State& state) {
  const bool stochastic = state.range(0) == 1;
  const TabularMdp mdp = lake(stochastic);
  const auto data = transitions(mdp, 1 << 16);
  PrioritizedSweepingOptions o;
  o.planning_steps = 10;
  o.theta = 0.0;  // every nonzero error is queued: the budget is used
  o.gamma = 0.95;
  o.model = stochastic ? SweepModel::Stochastic : SweepModel::Deterministic;
  PrioritizedSweepingAgent agent(mdp.num_states(), mdp.num_actions(), o, 1);
  feed(state, agent, data, 5000);
  state.SetLabel(stochastic ? "stochastic (expected backups)" : "deterministic");
}
BENCHMARK(BM_PrioritizedSweeping)->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
