// `lookahead dyna`: trains a tabular agent (Q-learning, Dyna-Q and its
// variants, prioritized sweeping) on a FrozenLake over several seeds; writes
// the per-episode records as CSV and a JSON summary of the medians.
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/maze.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>
#include <lookahead/rl/tabular/shaping.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"

namespace lookahead::cli {

namespace {

// The most episodes a run records (seeds x episodes): a million rows is
// about 200 MB held and a 25 MB CSV.
constexpr double kMaxEpisodeRecords = 1e6;
// The most work a run may take by its pre-flight estimate, in state updates
// (about 5e8 a second here): roughly half an hour.
constexpr double kMaxDynaWork = 1e12;

struct DynaArgs {
  tabular::DynaRunConfig config;
  std::string agent = "dyna";
  std::string shaping = "none";
  std::string time_limit = "registered";
  std::string planning_schedule;
  double planning_end = 0.0;
  double planning_time = 100.0;
  int planning_confidence = 0;
  std::string csv;
  std::string json;
  bool quiet = false;
};

std::string text_or_never(const std::optional<double>& v) {
  if (!v) return "never (more than half the seeds)";
  std::ostringstream os;
  os << *v;
  return os.str();
}

// States of the world the run trains on (the map is read here too, so a bad
// one is found before any work).
int world_states(const tabular::DynaRunConfig& c) {
  if (!c.maze.empty()) return make_maze(c.maze).num_states();
  const bool named = c.map == "4x4" || c.map == "8x8";
  return (named ? FrozenLakeMap::named(c.map) : FrozenLakeMap::from_file(c.map)).num_states();
}

// Refuses a run whose records or work cannot fit: every episode ends with
// an exact evaluation of the greedy policy (states x the time limit sweeps;
// without a limit, counted as 10 x states) and takes up to a time limit of
// real steps, each with 1 + --planning updates; the time-aware agent instead
// plans over every (state, action, steps left) once per episode.
void check_dyna_size(const tabular::DynaRunConfig& c) {
  const double episodes = static_cast<double>(c.seeds) * c.episodes;
  if (episodes > kMaxEpisodeRecords)
    throw make_error("dyna: --seeds ", c.seeds, " x --episodes ", c.episodes, " = ", episodes,
                     " episodes, more than the limit of ", kMaxEpisodeRecords);
  const double states = world_states(c);
  const double registered = c.maze.empty() ? (c.map == "4x4" ? 100.0 : 200.0) : 10.0 * states;
  const double horizon = !c.time_limit       ? 10.0 * states
                         : *c.time_limit > 0 ? static_cast<double>(*c.time_limit)
                                             : registered;
  const bool time_aware = c.agent == tabular::DynaAgent::TimeAware;
  const double per_step = time_aware ? 1.0 + 4.0 * states : 1.0 + c.planning;
  const double work = episodes * (states * horizon + horizon * per_step);
  if (work > kMaxDynaWork) {
    std::ostringstream os;
    os.precision(3);
    os << "dyna: about " << work << " updates (--seeds " << c.seeds << " x --episodes "
       << c.episodes << " on " << states << " states, " << horizon
       << " steps per episode by --time-limit, --planning " << c.planning
       << "), more than the limit of " << kMaxDynaWork << " (about half an hour)";
    throw Error(os.str());
  }
}

int run_dyna_command(DynaArgs a, const std::string& command_line) {
  tabular::DynaRunConfig& c = a.config;
  // Every output target is checked before any work.
  OutputSet outputs;
  const auto csv_out = add_optional_output(outputs, "--csv", a.csv);
  const auto json_out = add_optional_output(outputs, "--json", a.json);
  if (a.time_limit == "none") {
    c.time_limit.reset();
  } else if (a.time_limit == "registered") {
    c.time_limit = 0;
  } else {
    try {
      c.time_limit = static_cast<int>(parse_integer(a.time_limit, "--time-limit", 1, 100000));
    } catch (const Error& e) {
      throw make_error(e.what(), " (N, none or registered)");
    }
  }
  if (!a.planning_schedule.empty()) {
    tabular::Schedule s;
    s.shape = tabular::schedule_shape_from_string(a.planning_schedule);
    s.start = c.planning;
    s.end = a.planning_end;
    s.time = a.planning_time;
    s.clock = tabular::ScheduleClock::Episode;
    c.planning_schedule = s;
  }
  if (a.planning_confidence != 0) {
    tabular::ConfidencePlanning p;
    p.min_steps = 0;
    p.max_steps = c.planning;
    p.confirmations = a.planning_confidence;
    c.planning_confidence = p;
  }
  c.agent = tabular::parse_dyna_agent(a.agent, "agent");
  c.shaping = tabular::shaping_from_string(a.shaping);
  c.validate();
  check_dyna_size(c);
  const tabular::DynaRun run = tabular::run_dyna(c);
  const tabular::DynaSummary& m = run.summary;
  if (csv_out != kNoOutput) outputs.set(csv_out, to_csv(tabular::episodes_table(run)));
  if (json_out != kNoOutput) {
    nlohmann::json j;
    j["command"] = command_line;
    j["version"] = LOOKAHEAD_VERSION;
    j["agent"] = tabular::to_string(m.agent);
    j["map"] = m.map;
    j["maze"] = c.maze.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.maze);
    j["slippery"] = m.slippery;
    j["episodes"] = m.episodes;
    j["seeds"] = m.seeds;
    j["seed"] = c.seed;
    j["explore"] = c.explore;
    j["exploration"] = m.exploration_description;
    j["shaping"] = tabular::to_string(c.shaping);
    j["shaping_changes_task"] = m.shaping_changes_task;
    j["planning"] = c.planning;
    j["planning_schedule"] =
        c.planning_schedule
            ? nlohmann::json{{"shape", tabular::to_string(c.planning_schedule->shape)},
                             {"start", c.planning_schedule->start},
                             {"end", c.planning_schedule->end},
                             {"time_episodes", c.planning_schedule->time}}
            : nlohmann::json(nullptr);
    j["planning_confidence"] =
        c.planning_confidence
            ? nlohmann::json{{"max_steps", c.planning_confidence->max_steps},
                             {"confirmations", c.planning_confidence->confirmations}}
            : nlohmann::json(nullptr);
    j["time_limit"] = m.time_limit ? nlohmann::json(*m.time_limit) : nlohmann::json(nullptr);
    j["alpha"] = c.alpha;
    j["gamma"] = c.gamma;
    j["run_to_empty"] = c.run_to_empty;
    j["kappa"] =
        c.agent == tabular::DynaAgent::DynaPlus ? nlohmann::json(c.kappa) : nlohmann::json(nullptr);
    for (const tabular::SummaryNumber& n : tabular::summary_numbers(m))
      j[n.name] = !n.value  ? nlohmann::json(nullptr)
                  : n.whole ? nlohmann::json(static_cast<std::int64_t>(*n.value))
                            : nlohmann::json(*n.value);
    j["threads"] = c.threads;
    outputs.set(json_out, json_text(j));
  }
  outputs.commit();
  if (!a.quiet) {
    std::ostringstream os;
    os.precision(6);
    os << "dyna " << tabular::to_string(m.agent) << " n=" << c.planning
       << (c.planning_schedule     ? " (scheduled)"
           : c.planning_confidence ? " (max, by model confidence)"
                                   : "")
       << " on " << m.map
       << (!c.maze.empty() ? " (maze)"
           : m.slippery    ? " slippery"
                           : " non-slippery")
       << ", " << m.seeds << " seeds x " << m.episodes << " episodes, explore " << c.explore
       << ", shaping " << tabular::to_string(c.shaping)
       << (m.shaping_changes_task ? " (changes the task)" : "") << "\n"
       << "  N1 (first goal)        median " << text_or_never(m.n1_median) << " (" << m.n1_reached
       << " of " << m.seeds << " seeds reached it)\n"
       << "  N2 (to second goal)    median " << text_or_never(m.n2_median) << "\n"
       << "  first optimal episode  median " << text_or_never(m.first_optimal_episode_median)
       << " (" << m.optimal_reached << " of " << m.seeds << " seeds; optimal = "
       << (m.shortest_path ? std::to_string(*m.shortest_path) + "-step path"
           : c.agent == tabular::DynaAgent::TimeAware
               ? std::string("the best success probability within the limit")
               : std::string("best success probability without a limit"))
       << ")\n"
       << "  updates to optimal     median " << text_or_never(m.updates_to_optimal_median) << " ("
       << text_or_never(m.changing_updates_to_optimal_median)
       << " changed a value; after the first goal "
       << text_or_never(m.updates_after_first_goal_median) << ", "
       << text_or_never(m.changing_updates_after_first_goal_median) << " changing)\n"
       << "  final greedy success   median " << m.final_success_probability_median
       << " (exact, within " << (m.time_limit ? std::to_string(*m.time_limit) : "no")
       << " steps; best possible " << m.optimal_success_probability << ")\n"
       << "  speed                  " << m.updates_per_second << " value updates/s, "
       << m.total_updates << " updates, " << m.wall_seconds << " s wall\n";
    if (!a.csv.empty()) os << "  episodes               " << a.csv << "\n";
    if (!a.json.empty()) os << "  summary                " << a.json << "\n";
    std::cout << os.str();
  }
  return 0;
}

}  // namespace

Runner add_dyna_command(CLI::App& app, const std::string& command_line) {
  auto args = std::make_shared<DynaArgs>();
  tabular::DynaRunConfig& c = args->config;
  c.episodes = 500;
  auto* cmd = app.add_subcommand(
      "dyna",
      "Train a tabular agent (Q-learning, Dyna-Q, Dyna-Q+, prioritized sweeping, a time-aware "
      "planner over the steps left) on FrozenLake "
      "over several seeds; success is always measured on the true reward, exactly (the greedy "
      "policy's success probability within the time limit, from the P table).");
  cmd->add_option("--map", c.map, "4x4, 8x8 (default) or a map file (rows of S F H G)")
      ->check(refuse_empty);
  cmd->add_flag("--slippery", c.slippery, "Slippery ice (default: not slippery)");
  cmd->add_option("--maze", c.maze,
                  "Train on a Sutton & Barto maze instead of a lake: " + join(maze_names()) +
                      " (no time limit unless --time-limit N)")
      ->check(refuse_empty);
  cmd->add_option("--agent", args->agent,
                  "Agent: " + join(tabular::dyna_agent_names()) + " (default dyna)")
      ->check(refuse_empty);
  add_number(cmd, "--planning,-n", c.planning,
             "Planning budget n per real step (default 10; q and time-aware ignore it)", 0, 100000);
  cmd->add_option("--planning-schedule", args->planning_schedule,
                  "Change n over episodes: linear, exp or inverse from --planning to "
                  "--planning-end (grow or shrink)")
      ->check(refuse_empty);
  add_number(cmd, "--planning-end", args->planning_end, "Final n of --planning-schedule", 0.0,
             100000.0);
  add_number(cmd, "--planning-time", args->planning_time,
             "Time scale of --planning-schedule in episodes (default 100)", 1e-3, 1e9);
  add_number(cmd, "--planning-confidence", args->planning_confidence,
             "K: n = round(--planning x the fraction of observed pairs whose model is "
             "confident: K agreeing outcomes in a row, or K observations for a count model; "
             "0 = off, the default)",
             0, 1000);
  add_number(cmd, "--episodes", c.episodes,
             "Episodes per seed (default 500; --seeds x --episodes at most 1000000)", 1, 1000000);
  add_number(cmd, "--seeds", c.seeds, "Seeds (independent runs, default 10)", 1, 1000);
  add_number(cmd, "--seed", c.seed, "First seed (default 0); run i uses seed + i", std::uint64_t{0},
             kMaxFlagSeed);
  cmd->add_option("--explore", c.explore,
                  "Behaviour policy: " + join(tabular::exploration_names()) + " (default epsilon)")
      ->check(refuse_empty);
  add_number(cmd, "--epsilon", c.epsilon, "epsilon (constant) or its start (schedules)", 0.0, 1.0);
  add_number(cmd, "--temperature", c.temperature, "boltzmann: temperature (default 0.05)", 1e-9,
             1e6);
  add_number(cmd, "--bonus", c.bonus, "ucb: bonus scale c (default 0.1)", 0.0, 1e6);
  add_number(cmd, "--q0", c.initial_q,
             "Q baseline: initial Q of every pair (default 0; optimistic: 1); time-aware: the "
             "value of a pair not yet tried",
             -1e6, 1e6);
  cmd->add_option("--shaping", args->shaping,
                  "Reward shaping: " + join(tabular::shaping_names()) +
                      " (potential keeps the optimal policy; the others change the task)")
      ->check(refuse_empty);
  cmd->add_option("--time-limit", args->time_limit,
                  "Steps per episode: N (1 to 100000), none, or registered (default: 100 on 4x4, "
                  "200 else)")
      ->check(refuse_empty);
  add_number(cmd, "--alpha", c.alpha, "Step size (default 0.1)", 1e-9, 1.0);
  add_number(cmd, "--gamma", c.gamma,
             "Discount (default 0.95; time-aware plans undiscounted within the time limit)", 0.0,
             1.0);
  add_number(cmd, "--kappa", c.kappa, "dyna-plus: bonus kappa (default 0.001)", 0.0, 1e3);
  add_number(cmd, "--theta", c.theta, "ps: priority threshold (default 1e-4)", 0.0, 1e3);
  cmd->add_flag("--run-to-empty", c.run_to_empty,
                "ps: plan until the queue is empty after every real step (--planning is then "
                "ignored; needs --theta > 0)");
  add_number(cmd, "--threads", c.threads, "Threads across seeds (default 1; same results)", 1, 256);
  cmd->add_option("--csv", args->csv, "Write the per-episode records here (- for stdout)")
      ->check(refuse_empty);
  cmd->add_option("--json", args->json, "Write the JSON summary here (- for stdout)")
      ->check(refuse_empty);
  cmd->add_flag("--quiet", args->quiet, "Do not print the summary");
  return [args, command_line] { return run_dyna_command(*args, command_line); };
}

}  // namespace lookahead::cli
