// `lookahead search`: act in a discrete world by tree search over the true
// simulator (UCT, pUCT, Gumbel root, naive depth search or the prior alone)
// and report returns and search speed. Pendulum-v1 is searched through a
// discretised torque set with a fitted cost-to-go (`--value`) at the leaves.
#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/dynamics/statistics.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/pendulum_search.hpp>
#include <lookahead/rl/search/search_factory.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"

namespace lookahead::cli {

namespace {

// The most simulator steps a run may take by its pre-flight estimate (a few
// million a second here): about an hour.
constexpr double kMaxSearchSteps = 1e10;

struct SearchArgs {
  std::string env = "cartpole";
  std::string map;
  bool slippery = false;
  std::string algorithm = "puct";
  int simulations = 100;
  int depth = 3;
  int rollout_depth = 50;
  std::optional<double> exploration;
  double discount = 1.0;
  int episodes = 3;
  int max_steps = 500;
  std::uint64_t seed = 0;
  std::string json;
  bool quiet = false;
  bool reuse_tree = false;
  int rollouts_per_leaf = 1;
  double c1 = 1.25;
  std::string value;  // pendulum: the value file
  int torques = 5;    // pendulum: size of the torque set
  std::string init;   // start state after reset, e.g. "3.14159,0"
};

// Refuses a run that cannot end in reasonable time: every move runs
// --simulations simulations, each a tree step plus (without a value file)
// --rollouts-per-leaf rollouts of up to --rollout-depth steps.
void check_search_size(const SearchArgs& a) {
  const double rollout = a.value.empty() ? static_cast<double>(a.rollouts_per_leaf) *
                                               std::min(a.rollout_depth, a.max_steps)
                                         : 0.0;
  const double steps =
      static_cast<double>(a.episodes) * a.max_steps * a.simulations * (1.0 + rollout);
  if (steps <= kMaxSearchSteps) return;
  std::ostringstream os;
  os.precision(3);
  os << "search: up to " << steps << " simulator steps (--episodes " << a.episodes
     << " x --max-steps " << a.max_steps << " x --simulations " << a.simulations;
  if (a.value.empty())
    os << " x --rollouts-per-leaf " << a.rollouts_per_leaf << " x --rollout-depth "
       << std::min(a.rollout_depth, a.max_steps);
  os << "), more than the limit of " << kMaxSearchSteps << " (about an hour)";
  throw Error(os.str());
}

int run_search(const SearchArgs& a, const std::string& command_line) {
  // The output target is checked before any work.
  OutputSet outputs;
  const auto json_out = add_optional_output(outputs, "--json", a.json);
  check_search_size(a);
  const bool pendulum = a.env == "pendulum";
  if (pendulum && a.value.empty())
    throw make_error(
        "--env pendulum: tree search needs a discrete action set and a leaf value; "
        "pass --value FILE (from `lookahead value-fit`) and optionally --torques N");
  if (!pendulum && !a.value.empty())
    throw make_error("--value: a value file applies to --env pendulum only, not ", a.env);
  std::unique_ptr<Environment> env;
  std::unique_ptr<PeriodicValueFunction> value;
  if (pendulum) {
    value = std::make_unique<PeriodicValueFunction>(search::load_pendulum_value(a.value));
    env = std::make_unique<search::DiscretizedActions>(
        std::make_unique<TimeLimit>(std::make_unique<PendulumEnv>(), a.max_steps),
        search::torque_set(a.torques));
  } else {
    EnvSpec spec;
    spec.name = a.env;
    spec.map = a.map;
    spec.slippery = a.slippery;
    env = make_environment(spec);
  }
  Vec init;
  if (!a.init.empty()) init = parse_vector(a.init, "--init");
  search::SearchConfig config;
  config.algorithm = search::parse_search_algorithm(a.algorithm);
  config.uct.simulations = config.puct.simulations = config.gumbel.simulations = a.simulations;
  config.uct.seed = config.puct.seed = config.gumbel.seed = a.seed;
  config.uct.discount = config.puct.discount = config.gumbel.discount = a.discount;
  if (a.exploration) config.uct.exploration = *a.exploration;
  config.puct.reuse_tree = a.reuse_tree;
  config.puct.c1 = config.gumbel.c1 = a.c1;
  if (pendulum) config.puct.dirichlet_fraction = 0.0;  // a deterministic control task
  config.depth.depth = a.depth;
  config.depth.discount = a.discount;
  const auto searcher = search::make_search(config);
  search::SimulatorModelOptions mo;
  mo.rollout_depth = a.rollout_depth;
  mo.discount = a.discount;
  mo.seed = a.seed;
  mo.rollouts_per_leaf = a.rollouts_per_leaf;
  // The value file holds the cost still to pay; a reward is −cost.
  if (value)
    mo.value_function = [&value](const Environment& e) { return -value->value(e.state()); };
  search::SimulatorModel model(*env, mo);

  nlohmann::json episodes = nlohmann::json::array();
  double total_return = 0.0;
  int total_steps = 0;
  long long total_simulations = 0;
  std::vector<double> move_seconds;
  const auto start = std::chrono::steady_clock::now();
  for (int e = 0; e < a.episodes; ++e) {
    const search::EpisodeResult r =
        search::run_episode(*searcher, model, *env, a.seed + static_cast<std::uint64_t>(e),
                            a.max_steps, init.size() > 0 ? &init : nullptr);
    total_return += r.total_reward;
    total_steps += r.steps;
    total_simulations += r.simulations;
    move_seconds.insert(move_seconds.end(), r.move_seconds.begin(), r.move_seconds.end());
    episodes.push_back({{"seed", a.seed + static_cast<std::uint64_t>(e)},
                        {"steps", r.steps},
                        {"return", r.total_reward},
                        {"terminated", r.terminated},
                        {"truncated", r.truncated},
                        {"mean_root_value", r.mean_root_value},
                        {"max_depth", r.max_depth}});
    if (!a.quiet)
      std::cerr << "episode " << e + 1 << "/" << a.episodes << ": " << r.steps << " steps, return "
                << r.total_reward << "\n";
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double us_per_move = 1e6 * seconds / total_steps;
  double search_seconds = 0.0;
  for (const double t : move_seconds) search_seconds += t;
  const double us_median = 1e6 * median(move_seconds);
  const double sims_per_second = search_seconds > 0 ? total_simulations / search_seconds : 0.0;
  if (json_out != kNoOutput) {
    nlohmann::json j;
    j["command"] = command_line;
    j["version"] = LOOKAHEAD_VERSION;
    j["env"] = env->name();
    j["algorithm"] = std::string(search::search_algorithm_name(config.algorithm));
    j["algo"] = j["algorithm"];
    j["simulations"] = a.simulations;
    j["rollout_depth"] = a.rollout_depth;
    j["episodes"] = episodes;
    j["mean_return"] = total_return / a.episodes;
    j["move_time_us_mean"] = us_per_move;
    j["move_time_us_median"] = us_median;
    j["simulations_per_second"] = sims_per_second;
    j["reuse_tree"] = a.reuse_tree;
    j["rollouts_per_leaf"] = a.rollouts_per_leaf;
    j["value"] = a.value.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.value);
    if (pendulum) j["torques"] = a.torques;
    j["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()}};
    j["wall_seconds"] = seconds;
    outputs.set(json_out, json_text(j));
  }
  outputs.commit();
  if (!a.quiet) {
    std::ostringstream os;
    os << "search " << search::search_algorithm_name(config.algorithm) << " on " << env->name()
       << " (" << a.simulations << " simulations, rollouts of " << a.rollout_depth
       << "): mean return " << total_return / a.episodes << " over " << a.episodes
       << " episodes\n  " << us_per_move << " us per move (median search " << us_median << " us), "
       << sims_per_second << " simulations per second\n";
    if (!a.json.empty()) os << "  summary " << a.json << "\n";
    std::cout << os.str();
  }
  return 0;
}

}  // namespace

Runner add_search_command(CLI::App& app, const std::string& command_line) {
  auto args = std::make_shared<SearchArgs>();
  auto* cmd = app.add_subcommand(
      "search",
      "Act in a discrete world by tree search over the true simulator (clone + step, leaf values "
      "from random rollouts) and report the returns and the time per move");
  cmd->add_option("--env", args->env,
                  "World: cartpole (default), cartpole-v0, frozenlake, frozenlake8x8, pendulum "
                  "(needs --value)")
      ->check(refuse_empty);
  cmd->add_option("--value", args->value,
                  "pendulum: value file from `lookahead value-fit`; its -V is the leaf value")
      ->check(refuse_empty);
  add_number(cmd, "--torques", args->torques, "pendulum: torques spread over [-2, 2] (default 5)",
             2, 1000);
  cmd->add_option("--init", args->init,
                  "Start state after each reset, e.g. 3.141592653589793,0 (pendulum: theta, "
                  "thetadot)")
      ->check(refuse_empty);
  add_number(cmd, "--rollouts-per-leaf", args->rollouts_per_leaf,
             "Random rollouts averaged per leaf (default 1)", 1, 10000);
  add_number(cmd, "--c1", args->c1, "pUCT's c1 (default 1.25)", 1e-9, 1e6);
  cmd->add_option("--map", args->map, "FrozenLake map: 4x4, 8x8 or a file")->check(refuse_empty);
  cmd->add_flag("--slippery", args->slippery, "FrozenLake: slippery ice");
  cmd->add_option("--algorithm", args->algorithm,
                  "uct, puct (default), gumbel, depth (naive full-width search) or prior")
      ->check(refuse_empty);
  add_number(cmd, "--simulations", args->simulations, "Simulations per move (default 100)", 1,
             1000000);
  add_number(cmd, "--depth", args->depth, "Depth of --algorithm depth (default 3)", 1, 100);
  add_number(cmd, "--rollout-depth", args->rollout_depth,
             "Steps of each random rollout at a leaf (default 50)", 1, 1000000);
  add_number(cmd, "--exploration", args->exploration,
             "UCT's c (default sqrt 2; scale with the return range, e.g. 20 for CartPole)", 0.0,
             1e6);
  add_number(cmd, "--discount", args->discount, "Discount of backups and rollouts (default 1)", 0.0,
             1.0);
  add_number(cmd, "--episodes", args->episodes, "Episodes, from reset(seed + i) (default 3)", 1,
             10000);
  add_number(cmd, "--max-steps", args->max_steps, "Steps per episode at most (default 500)", 1,
             1000000);
  add_number(cmd, "--seed", args->seed, "Seed of resets, searches and rollouts (default 0)",
             std::uint64_t{0}, kMaxFlagSeed);
  cmd->add_option("--json", args->json, "Write a JSON summary here")->check(refuse_empty);
  cmd->add_flag("--reuse-tree,!--no-reuse-tree", args->reuse_tree,
                "puct: keep the chosen child's subtree as the next root (default off)");
  cmd->add_flag("--quiet", args->quiet, "No progress or summary");
  return [args, command_line] { return run_search(*args, command_line); };
}

}  // namespace lookahead::cli
