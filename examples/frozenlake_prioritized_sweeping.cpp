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
  rl::TabularMdp mdp;
  TimeLimit env;
};

Lake make_lake(bool slippery) {
  FrozenLakeOptions lake;
  lake.slippery = slippery;
  auto frozen = std::make_unique<FrozenLakeEnv>(FrozenLakeMap::named("8x8"), lake);
  rl::TabularMdp mdp = rl::TabularMdp::from_frozen_lake(*frozen);
  return {std::move(mdp), TimeLimit(std::move(frozen), 200)};  // FrozenLake8x8-v1's limit
}

}  // namespace

int main() {
  Lake lake = make_lake(false);
  rl::TrainOptions train;
  train.episodes = 200;
  train.seed = 1;
  train.oracle = &lake.mdp;
  train.eval_horizon = rl::shortest_success_steps(lake.mdp, 64);  // optimal = shortest
  train.stop_when_optimal = true;

  rl::PrioritizedSweepingOptions ps;
  ps.planning_steps = 10;
  ps.initial_q = 1.0;
  ps.theta = 1e-4;
  ps.exploration = rl::ExplorationOptions::epsilon_greedy(0.0);
  rl::PrioritizedSweepingAgent sweeping(lake.mdp.num_states(), lake.mdp.num_actions(), ps, 1);
  const rl::TrainingResult rs = rl::train(sweeping, lake.env, train);

  rl::DynaQOptions dq;
  dq.planning_steps = 10;
  dq.initial_q = 1.0;
  dq.exploration = rl::ExplorationOptions::epsilon_greedy(0.0);
  rl::DynaQAgent dyna(lake.mdp.num_states(), lake.mdp.num_actions(), dq, 1);
  Lake lake2 = make_lake(false);
  const rl::TrainingResult rd = rl::train(dyna, lake2.env, train);

  const auto show = [](const auto& v) { return v ? std::to_string(*v) : std::string("never"); };
  std::cout << "FrozenLake8x8 (not slippery), n = 10, Q0 = 1, seed 1\n"
            << "  prioritized sweeping: optimal at episode " << show(rs.first_optimal_episode)
            << " after " << show(rs.updates_to_optimal) << " value updates\n"
            << "  Dyna-Q:               optimal at episode " << show(rd.first_optimal_episode)
            << " after " << show(rd.updates_to_optimal) << " value updates\n";

  // The slippery lake: expected backups over the counts; gamma 0.995 stands in
  // best for the 200-step limit (see docs/rl.md).
  Lake slippery = make_lake(true);
  rl::PrioritizedSweepingOptions st = ps;
  st.model = rl::SweepModel::Stochastic;
  st.gamma = 0.995;
  st.initial_q = 0.5;
  st.exploration = rl::ExplorationOptions::epsilon_greedy(0.1);
  rl::PrioritizedSweepingAgent stochastic(slippery.mdp.num_states(), slippery.mdp.num_actions(), st,
                                          1);
  rl::TrainOptions ts;
  ts.episodes = 1000;
  ts.seed = 1;
  const rl::TrainingResult rst = rl::train(stochastic, slippery.env, ts);
  const double success =
      rl::policy_success_probability(slippery.mdp, stochastic.greedy_policy(), 200);
  std::cout << "FrozenLake8x8 (slippery), stochastic prioritized sweeping, 1000 episodes\n"
            << "  greedy success within 200 steps " << success << " (optimum "
            << rl::optimal_success_probability(slippery.mdp, 200) << ") after "
            << rst.episodes.back().cumulative_updates << " value updates\n";
  const bool ok = rs.updates_to_optimal && rd.updates_to_optimal &&
                  *rs.updates_to_optimal < *rd.updates_to_optimal && success > 0.8;
  if (ok) std::cout << "prioritized sweeping needed fewer updates\n";
  return ok ? 0 : 1;
}
