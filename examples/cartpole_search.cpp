// Balance CartPole-v1 by tree search over the true simulator: before every
// move, UCT or pUCT searches from the current state, SimulatorModel cloning
// and stepping the environment inside the tree and valuing each new leaf by
// random rollouts; nothing is learned.
//
//   cartpole_search [uct|puct]   (default puct)
//
// Both search 200 simulations per move, and each move's search starts afresh.
// UCT averages 16 rollouts per leaf with c = 30: one rollout from a balanced
// state lasts about 20 steps give or take 10, too noisy to tell apart moves
// whose expected survival differs by a step or two, and c is scaled to
// returns that count steps (sqrt 2 suits returns in [0, 1]). pUCT normalises
// values to the tree's own min-max range, so its default c1 needs no scaling,
// and it holds the limit with one rollout per leaf.
//
// Prints the steps balanced and the median search time per move; prints
// "balanced to the 500-step limit" and exits 0 only when the pole stayed up
// for the whole episode, exits 1 when it fell or the cart left the track.
#include <algorithm>
#include <iostream>
#include <memory>
#include <string_view>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/search_factory.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

int main(int argc, char** argv) {
  using namespace lookahead;
  try {
    // Only these two are tuned here; make_search also builds Gumbel, depth and prior searches.
    const std::string_view name = argc > 1 ? argv[1] : "puct";
    if (name != "uct" && name != "puct") {
      std::cerr << "cartpole_search: '" << name << "' is not uct or puct\n";
      return 2;
    }
    search::SearchConfig config;
    config.algorithm = search::parse_search_algorithm(name);
    config.uct.simulations = 200;   // simulations per move
    config.uct.exploration = 30.0;  // c of UCB1, in units of the return (steps survived)
    config.uct.discount = 1.0;      // CartPole's return: the steps balanced
    config.uct.seed = 0;            // expansion order and tie-breaks
    config.puct.simulations = 200;
    config.puct.discount = 1.0;
    config.puct.c1 = 1.25;  // MuZero's exploration constants
    config.puct.c2 = 19652.0;
    config.puct.dirichlet_fraction = 0.0;  // no root noise: acting, not generating training data
    config.puct.temperature = 0.0;         // play the most visited move
    config.puct.seed = 0;
    const std::unique_ptr<search::TreeSearch> searcher = search::make_search(config);

    EnvSpec spec;
    spec.name = "cartpole";  // CartPole-v1: reward 1 per step, 500-step limit
    const std::unique_ptr<Environment> env = make_environment(spec);
    search::SimulatorModelOptions model_options;
    model_options.discount = 1.0;      // the search's discount
    model_options.rollout_depth = 50;  // random steps per rollout at most
    model_options.rollouts_per_leaf = config.algorithm == search::SearchAlgorithm::Uct ? 16 : 1;
    model_options.seed = 7;  // rollout actions
    search::SimulatorModel model(*env, model_options);

    const search::EpisodeResult ep =
        search::run_episode(*searcher, model, *env, /*seed=*/42, /*max_steps=*/500);
    std::vector<double> ms = ep.move_seconds;
    std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
    std::cout << searcher->name() << " on CartPole-v1, " << ep.simulations / ep.steps
              << " simulations per move: " << ep.steps << " steps, median search "
              << 1e3 * ms[ms.size() / 2] << " ms per move, deepest node " << ep.max_depth << "\n";
    if (!ep.truncated) {
      std::cout << "fell at step " << ep.steps << "\n";
      return 1;
    }
    std::cout << "balanced to the " << ep.steps << "-step limit\n";
    return 0;
  } catch (const Error& e) {
    std::cerr << "cartpole_search: " << e.what() << "\n";
    return 2;
  }
}
