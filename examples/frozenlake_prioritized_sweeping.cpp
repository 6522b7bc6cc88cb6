// Prioritized sweeping against Dyna-Q on the non-slippery FrozenLake 8x8, both
// with n = 10 and optimistic initial values (Q0 = 1), then stochastic
// prioritized sweeping (expected backups over the learned counts) on the
// slippery 8x8. Prints the value updates each needed until its greedy policy
// was optimal, and the slippery policy's exact success probability.
#include <iostream>
#include <memory>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/prioritized_sweeping.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>
#include <lookahead/rl/tabular/training.hpp>

namespace {

using namespace lookahead;

struct Lake {
  tabular::TabularMdp mdp;
  TimeLimit env;
};

Lake make_lake(bool slippery) {
  FrozenLakeOptions lake;
  lake.slippery = slippery;
  auto frozen = std::make_unique<FrozenLakeEnv>(FrozenLakeMap::named("8x8"), lake);
  tabular::TabularMdp mdp = tabular::TabularMdp::from_frozen_lake(*frozen);
  return {std::move(mdp), TimeLimit(std::move(frozen), 200)};  // FrozenLake8x8-v1's limit
}

}  // namespace

int main() {
  Lake lake = make_lake(false);
  tabular::TrainOptions train;
  train.episodes = 200;
  train.seed = 1;
  train.oracle = &lake.mdp;
  train.eval_horizon = tabular::shortest_success_steps(lake.mdp, 64);  // optimal = shortest
  train.stop_when_optimal = true;

  tabular::PrioritizedSweepingOptions ps;
  ps.planning_steps = 10;
  ps.initial_q = 1.0;
  ps.theta = 1e-4;
  ps.exploration = tabular::ExplorationOptions::epsilon_greedy(0.0);
  tabular::PrioritizedSweepingAgent sweeping(lake.mdp.num_states(), lake.mdp.num_actions(), ps, 1);
  const tabular::TrainingResult rs = tabular::train(sweeping, lake.env, train);

  tabular::DynaQOptions dq;
  dq.planning_steps = 10;
  dq.initial_q = 1.0;
  dq.exploration = tabular::ExplorationOptions::epsilon_greedy(0.0);
  tabular::DynaQAgent dyna(lake.mdp.num_states(), lake.mdp.num_actions(), dq, 1);
  Lake lake2 = make_lake(false);
  const tabular::TrainingResult rd = tabular::train(dyna, lake2.env, train);

  const auto show = [](const auto& v) { return v ? std::to_string(*v) : std::string("never"); };
  std::cout << "FrozenLake8x8 (not slippery), n = 10, Q0 = 1, seed 1\n"
            << "  prioritized sweeping: optimal at episode " << show(rs.first_optimal_episode)
            << " after " << show(rs.updates_to_optimal) << " value updates\n"
            << "  Dyna-Q:               optimal at episode " << show(rd.first_optimal_episode)
            << " after " << show(rd.updates_to_optimal) << " value updates\n";

  // The slippery lake: expected backups over the counts; gamma 0.995 stands in
  // best for the 200-step limit (see docs/rl.md).
  Lake slippery = make_lake(true);
  tabular::PrioritizedSweepingOptions st = ps;
  st.model = tabular::SweepModel::Stochastic;
  st.gamma = 0.995;
  st.initial_q = 0.5;
  st.exploration = tabular::ExplorationOptions::epsilon_greedy(0.1);
  tabular::PrioritizedSweepingAgent stochastic(slippery.mdp.num_states(),
                                               slippery.mdp.num_actions(), st, 1);
  tabular::TrainOptions ts;
  ts.episodes = 1000;
  ts.seed = 1;
  const tabular::TrainingResult rst = tabular::train(stochastic, slippery.env, ts);
  const double success =
      tabular::policy_success_probability(slippery.mdp, stochastic.greedy_policy(), 200);
  std::cout << "FrozenLake8x8 (slippery), stochastic prioritized sweeping, 1000 episodes\n"
            << "  greedy success within 200 steps " << success << " (optimum "
            << tabular::optimal_success_probability(slippery.mdp, 200) << ") after "
            << rst.episodes.back().cumulative_updates << " value updates\n";
  const bool ok = rs.updates_to_optimal && rd.updates_to_optimal &&
                  *rs.updates_to_optimal < *rd.updates_to_optimal && success > 0.8;
  if (ok) std::cout << "prioritized sweeping needed fewer updates\n";
  return ok ? 0 : 1;
}
