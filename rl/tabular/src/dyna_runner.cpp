#include <lookahead/rl/tabular/dyna_runner.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/maze.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/dynamics/statistics.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/prioritized_sweeping.hpp>
#include <lookahead/rl/tabular/time_aware.hpp>

namespace lookahead::tabular {

namespace {

template <typename T>
std::optional<double> as_double(const std::optional<T>& v) {
  if (!v) return std::nullopt;
  return static_cast<double>(*v);
}

constexpr DynaAgent kAgents[] = {DynaAgent::QLearning,
                                 DynaAgent::Dyna,
                                 DynaAgent::DynaStochastic,
                                 DynaAgent::DynaStochasticExpected,
                                 DynaAgent::DynaPlus,
                                 DynaAgent::PrioritizedSweeping,
                                 DynaAgent::PrioritizedSweepingStochastic,
                                 DynaAgent::TimeAware};

bool is_sweeping(DynaAgent agent) {
  return agent == DynaAgent::PrioritizedSweeping ||
         agent == DynaAgent::PrioritizedSweepingStochastic;
}

// The Dyna-Q agents: those a planning schedule or confidence budget applies to.
bool plans_by_dyna(DynaAgent agent) {
  return agent != DynaAgent::QLearning && agent != DynaAgent::TimeAware && !is_sweeping(agent);
}

FrozenLakeMap load_map(const std::string& map) {
  if (map == "4x4" || map == "8x8") return FrozenLakeMap::named(map);
  return FrozenLakeMap::from_file(map);
}

std::unique_ptr<TabularAgent> make_agent(const DynaRunConfig& c, int ns, int na,
                                         std::optional<int> limit, std::uint64_t seed) {
  ExplorationPreset preset = exploration_preset(c.explore);
  ExplorationOptions ex = preset.options;
  if (c.epsilon) {
    ex.epsilon.start = *c.epsilon;
    if (ex.epsilon.shape == ScheduleShape::Constant) ex.epsilon.end = *c.epsilon;
  }
  if (c.temperature) ex.temperature = *c.temperature;
  if (c.bonus) ex.bonus = *c.bonus;
  const double q0 = c.initial_q ? *c.initial_q : preset.initial_q.value_or(0.0);
  if (c.agent == DynaAgent::TimeAware) {
    TimeAwareOptions o;
    o.horizon = *limit;  // validate() made sure there is one
    o.exploration = ex;
    o.initial_q = q0;
    return std::make_unique<TimeAwareAgent>(ns, na, o, seed);
  }
  if (is_sweeping(c.agent)) {
    PrioritizedSweepingOptions o;
    o.alpha = c.alpha;
    o.gamma = c.gamma;
    o.exploration = ex;
    o.planning_steps = c.planning;
    o.theta = c.theta;
    o.run_to_empty = c.run_to_empty;
    o.initial_q = q0;
    o.model = c.agent == DynaAgent::PrioritizedSweeping ? SweepModel::Deterministic
                                                        : SweepModel::Stochastic;
    return std::make_unique<PrioritizedSweepingAgent>(ns, na, o, seed);
  }
  DynaQOptions o;
  o.alpha = c.alpha;
  o.gamma = c.gamma;
  o.exploration = ex;
  o.planning_steps = c.agent == DynaAgent::QLearning ? 0 : c.planning;
  if (c.agent != DynaAgent::QLearning) {
    o.planning_schedule = c.planning_schedule;
    o.planning_confidence = c.planning_confidence;
  }
  o.initial_q = q0;
  if (c.agent == DynaAgent::DynaStochastic) o.model = PlanningModel::StochasticSample;
  if (c.agent == DynaAgent::DynaStochasticExpected) o.model = PlanningModel::StochasticExpected;
  if (c.agent == DynaAgent::DynaPlus) o.kappa = c.kappa;
  return std::make_unique<DynaQAgent>(ns, na, o, seed);
}

}  // namespace

std::string to_string(DynaAgent agent) {
  switch (agent) {
    case DynaAgent::QLearning:
      return "q";
    case DynaAgent::Dyna:
      return "dyna";
    case DynaAgent::DynaStochastic:
      return "dyna-stoch";
    case DynaAgent::DynaStochasticExpected:
      return "dyna-stoch-expected";
    case DynaAgent::DynaPlus:
      return "dyna-plus";
    case DynaAgent::PrioritizedSweeping:
      return "ps";
    case DynaAgent::PrioritizedSweepingStochastic:
      return "ps-stoch";
    case DynaAgent::TimeAware:
      return "time-aware";
  }
  return "unknown";
}

std::vector<std::string> dyna_agent_names() {
  std::vector<std::string> names;
  for (const DynaAgent a : kAgents) names.push_back(to_string(a));
  return names;
}

DynaAgent parse_dyna_agent(const std::string& text, const std::string& field) {
  for (const DynaAgent a : kAgents)
    if (to_string(a) == text) return a;
  throw make_error("unknown ", field, " '", text, "' (valid: ", join(dyna_agent_names()), ")");
}

void DynaRunConfig::validate() const {
  exploration_preset(explore);  // throws for an unknown name
  if (planning < 0) throw make_error("planning = ", planning, " must be >= 0");
  if (is_sweeping(agent) && planning < 1) {
    throw make_error("planning = ", planning, " must be >= 1 for agent ", to_string(agent));
  }
  if (planning_schedule && !plans_by_dyna(agent)) {
    throw make_error("a planning schedule needs a dyna agent, not ", to_string(agent));
  }
  if (planning_confidence) {
    planning_confidence->validate("planning_confidence");
    if (!plans_by_dyna(agent))
      throw make_error("a planning budget by model confidence needs a dyna agent, not ",
                       to_string(agent));
    if (planning_schedule)
      throw make_error("planning_confidence and planning_schedule are exclusive");
  }
  if (run_to_empty && !is_sweeping(agent))
    throw make_error("run_to_empty needs a prioritized-sweeping agent, not ", to_string(agent));
  if (episodes < 1) throw make_error("episodes = ", episodes, " must be >= 1");
  if (seeds < 1) throw make_error("seeds = ", seeds, " must be >= 1");
  if (time_limit && *time_limit < 0) {
    throw make_error("time_limit = ", *time_limit, " must be >= 1 (0: the registered limit)");
  }
  if (threads < 1) throw make_error("threads = ", threads, " must be >= 1");
  if (agent == DynaAgent::TimeAware && (!time_limit || (*time_limit == 0 && !maze.empty())))
    throw make_error("agent time-aware plans over the steps left: it needs a time limit (",
                     maze.empty() ? "time_limit = none" : "a maze has none unless one is given",
                     ")");
  if (!maze.empty()) {
    make_maze(maze);  // throws for an unknown name, listing the valid ones
    if (slippery) throw make_error("maze = ", maze, ": mazes are deterministic (no --slippery)");
  }
}

DynaRun run_dyna(const DynaRunConfig& config) {
  config.validate();
  const auto started = std::chrono::steady_clock::now();
  // The world: a FrozenLake by map, or a Sutton & Barto maze by name.
  std::unique_ptr<Environment> prototype;
  if (config.maze.empty()) {
    FrozenLakeOptions lake_options;
    lake_options.slippery = config.slippery;
    prototype =
        std::make_unique<FrozenLakeEnv>(load_map(config.map), lake_options,
                                        config.map == "8x8" ? "FrozenLake8x8-v1" : "FrozenLake-v1");
  } else {
    prototype = std::make_unique<GridMazeEnv>(make_maze(config.maze));
  }
  const TabularMdp mdp =
      config.maze.empty()
          ? TabularMdp::from_frozen_lake(static_cast<const FrozenLakeEnv&>(*prototype))
          : TabularMdp::from_environment(*prototype,
                                         static_cast<const GridMazeEnv&>(*prototype).num_states());
  std::optional<int> limit;
  if (config.time_limit && (*config.time_limit > 0 || config.maze.empty()))
    limit = *config.time_limit > 0 ? *config.time_limit : config.map == "4x4" ? 100 : 200;
  ShapingOptions shaping_options;
  shaping_options.kind = config.shaping;
  shaping_options.gamma = config.gamma;
  if (config.maze.empty())
    shaping_options.grid_columns = static_cast<const FrozenLakeEnv&>(*prototype).map().cols();
  const RewardShaping shaping(mdp, shaping_options);

  DynaRun run;
  run.config = config;
  DynaSummary& sum = run.summary;
  sum.agent = config.agent;
  sum.map = config.maze.empty() ? config.map : config.maze;
  sum.slippery = config.slippery;
  sum.episodes = config.episodes;
  sum.seeds = config.seeds;
  sum.time_limit = limit;
  sum.shaping_changes_task = changes_task(shaping_options.kind);
  sum.exploration_description = exploration_preset(config.explore).description;
  // Optimal: on a deterministic lake the shortest path (success within its
  // length); on a slippery one the best success probability without a limit,
  // which a stationary greedy policy can reach (the time-dependent optimum
  // within the limit cannot be) - except for the time-aware agent, whose
  // policy is time-dependent: for it, the optimum within the limit.
  std::optional<std::optional<int>> optimality_horizon;
  if (!config.slippery) {
    sum.shortest_path = shortest_success_steps(mdp, mdp.num_states() + 1);
    if (sum.shortest_path) optimality_horizon = sum.shortest_path;
  } else if (config.agent == DynaAgent::TimeAware) {
    optimality_horizon = limit;  // its goal: the optimum within the limit
  } else {
    optimality_horizon = std::optional<int>();
  }
  sum.optimal_success_probability = optimal_success_probability(mdp, limit);

  run.results.resize(static_cast<std::size_t>(config.seeds));
  run.agents.resize(static_cast<std::size_t>(config.seeds));
  parallel_for(config.seeds, config.threads, [&](int i) {
    const std::uint64_t seed = config.seed + static_cast<std::uint64_t>(i);
    std::unique_ptr<Environment> env = prototype->clone();
    if (limit) env = std::make_unique<TimeLimit>(std::move(env), *limit);
    auto agent = make_agent(config, mdp.num_states(), mdp.num_actions(), limit, seed);
    TrainOptions t;
    t.episodes = config.episodes;
    t.seed = seed;
    t.oracle = &mdp;
    t.eval_horizon = limit;
    t.optimality_horizon = optimality_horizon;
    t.optimality_tolerance = 1e-7;
    t.shaping = shaping_options.kind == ShapingKind::None ? nullptr : &shaping;
    run.results[static_cast<std::size_t>(i)] = train(*agent, *env, t);
    run.agents[static_cast<std::size_t>(i)] = std::move(agent);
  });

  std::vector<std::optional<double>> n1, n2, first_optimal, updates_to_optimal;
  std::vector<std::optional<double>> changing_to_optimal, after_goal, changing_after_goal;
  std::vector<std::optional<double>> final_success;
  double learning_seconds = 0.0;
  for (const TrainingResult& r : run.results) {
    n1.push_back(as_double(r.n1));
    n2.push_back(as_double(r.n2));
    first_optimal.push_back(as_double(r.first_optimal_episode));
    updates_to_optimal.push_back(as_double(r.updates_to_optimal));
    changing_to_optimal.push_back(as_double(r.changing_updates_to_optimal));
    const bool both = r.updates_to_optimal && r.updates_at_first_goal;
    after_goal.push_back(
        both ? std::optional<double>(double(*r.updates_to_optimal - *r.updates_at_first_goal))
             : std::nullopt);
    changing_after_goal.push_back(
        both ? std::optional<double>(
                   double(*r.changing_updates_to_optimal - *r.changing_updates_at_first_goal))
             : std::nullopt);
    final_success.push_back(r.episodes.back().greedy_success);
    if (r.n1) ++sum.n1_reached;
    if (r.first_optimal_episode) ++sum.optimal_reached;
    sum.total_updates += r.episodes.back().cumulative_updates;
    learning_seconds += r.learning_seconds;
  }
  sum.n1_median = median_or_never(n1);
  sum.n2_median = median_or_never(n2);
  sum.first_optimal_episode_median = median_or_never(first_optimal);
  sum.updates_to_optimal_median = median_or_never(updates_to_optimal);
  sum.changing_updates_to_optimal_median = median_or_never(changing_to_optimal);
  sum.updates_after_first_goal_median = median_or_never(after_goal);
  sum.changing_updates_after_first_goal_median = median_or_never(changing_after_goal);
  sum.final_success_probability_median = median_or_never(final_success).value_or(0.0);
  sum.updates_per_second =
      learning_seconds > 0.0 ? static_cast<double>(sum.total_updates) / learning_seconds : 0.0;
  sum.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return run;
}

std::vector<SummaryNumber> summary_numbers(const DynaSummary& s) {
  const auto count = [](const char* name, double v) { return SummaryNumber{name, v, true}; };
  return {
      {"n1_median", s.n1_median},
      {"n2_median", s.n2_median},
      {"first_optimal_episode_median", s.first_optimal_episode_median},
      {"updates_to_optimal_median", s.updates_to_optimal_median},
      {"changing_updates_to_optimal_median", s.changing_updates_to_optimal_median},
      {"updates_after_first_goal_median", s.updates_after_first_goal_median},
      {"changing_updates_after_first_goal_median", s.changing_updates_after_first_goal_median},
      {"final_success_probability_median", s.final_success_probability_median},
      {"optimal_success_probability", s.optimal_success_probability},
      {"shortest_path", s.shortest_path ? std::optional<double>(*s.shortest_path) : std::nullopt,
       true},
      count("n1_reached_seeds", s.n1_reached),
      count("optimal_seeds", s.optimal_reached),
      count("total_updates", static_cast<double>(s.total_updates)),
      {"updates_per_second", s.updates_per_second},
      {"wall_seconds", s.wall_seconds},
  };
}

CsvTable episodes_table(const DynaRun& run) {
  CsvTable t;
  t.header = {"seed",    "episode",        "steps",          "return",          "success",
              "updates", "greedy_success", "greedy_optimal", "changing_updates"};
  for (std::size_t i = 0; i < run.results.size(); ++i) {
    const double seed = static_cast<double>(run.config.seed + i);
    for (const EpisodeRecord& e : run.results[i].episodes) {
      t.rows.push_back({seed, double(e.episode), double(e.steps), e.episode_return,
                        e.reached_goal ? 1.0 : 0.0, double(e.cumulative_updates), e.greedy_success,
                        e.greedy_optimal ? 1.0 : 0.0, double(e.cumulative_changing_updates)});
    }
  }
  return t;
}

}  // namespace lookahead::tabular
