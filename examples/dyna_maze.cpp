// Dyna-Q on Sutton & Barto's 6x9 Dyna maze (Figure 8.2): n = 50 planning steps
// per real step, alpha 0.1, gamma 0.95, epsilon 0.1. Prints the steps of every
// episode and the first episode whose greedy policy is the 14-step path,
// checked exactly against the maze's MDP.
#include <iostream>

#include <lookahead/dynamics/maze.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>
#include <lookahead/rl/tabular/training.hpp>

int main() {
  using namespace lookahead;
  GridMazeEnv env = make_maze("dyna-maze");
  const tabular::TabularMdp mdp = tabular::TabularMdp::from_environment(env, env.num_states());
  const int shortest = env.maze().shortest_path().value();

  tabular::DynaQOptions options;
  options.alpha = 0.1;
  options.gamma = 0.95;
  options.exploration = tabular::ExplorationOptions::epsilon_greedy(0.1);
  options.planning_steps = 50;
  tabular::DynaQAgent agent(mdp.num_states(), mdp.num_actions(), options, /*seed=*/1);

  tabular::TrainOptions train;
  train.episodes = 30;
  train.seed = 1;
  train.oracle = &mdp;
  train.eval_horizon = shortest;  // "optimal" = reaches the goal in the shortest path's steps
  const tabular::TrainingResult r = tabular::train(agent, env, train);

  std::cout << "Dyna-Q n=50 on the Dyna maze (shortest path " << shortest << " steps), seed 1\n";
  for (const auto& e : r.episodes)
    std::cout << "  episode " << e.episode << ": " << e.steps << " steps"
              << (e.greedy_optimal ? " (greedy policy optimal)" : "") << "\n";
  if (r.first_optimal_episode)
    std::cout << "greedy policy optimal (" << shortest << " steps) at episode "
              << *r.first_optimal_episode << "\n";
  return r.first_optimal_episode ? 0 : 1;
}
