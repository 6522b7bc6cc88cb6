// Dyna-Q on the non-slippery FrozenLake 8x8: n = 10 planning steps per real
// step, optimistic initial values (Q0 = 1) for exploration. Prints N1 (episodes
// to the first goal), N2 (from the first to the second) and the first episode
// whose greedy policy is the 14-step shortest path, checked exactly.
#include <iostream>
#include <memory>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>
#include <lookahead/rl/tabular/training.hpp>

int main() {
  using namespace lookahead;
  FrozenLakeOptions lake;
  lake.slippery = false;
  auto frozen = std::make_unique<FrozenLakeEnv>(FrozenLakeMap::named("8x8"), lake);
  const tabular::TabularMdp mdp = tabular::TabularMdp::from_frozen_lake(*frozen);
  TimeLimit env(std::move(frozen), 200);  // FrozenLake8x8-v1's registered limit

  tabular::DynaQOptions options;
  options.planning_steps = 10;
  options.initial_q = 1.0;  // optimism: every untried action looks like the goal
  options.exploration = tabular::ExplorationOptions::epsilon_greedy(0.0);
  tabular::DynaQAgent agent(mdp.num_states(), mdp.num_actions(), options, /*seed=*/1);

  tabular::TrainOptions train;
  train.episodes = 200;
  train.seed = 1;
  train.oracle = &mdp;
  // A horizon of the shortest path makes "optimal" mean "shortest".
  train.eval_horizon = tabular::shortest_success_steps(mdp, 64);
  const tabular::TrainingResult r = tabular::train(agent, env, train);

  const auto show = [](const auto& v) { return v ? std::to_string(*v) : std::string("never"); };
  std::cout << "Dyna-Q n=10 on FrozenLake8x8 (not slippery), seed 1\n"
            << "  N1 = " << show(r.n1) << " episodes to the first goal\n"
            << "  N2 = " << show(r.n2) << " episodes from the first to the second\n"
            << "  greedy policy optimal (" << *train.eval_horizon << " steps) at episode "
            << show(r.first_optimal_episode) << " after " << show(r.updates_to_optimal)
            << " value updates\n";
  return r.first_optimal_episode ? 0 : 1;
}
