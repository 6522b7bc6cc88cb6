// `lookahead muzero train|eval`: the MuZero learning loop (rl/muzero) on a
// discrete world, configured by a TOML file, with checkpoints, resume and a
// JSON summary; and the greedy evaluation of a checkpoint by any search.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <lookahead/dist/ranks.hpp>
#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/lab/experiment.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "config.hpp"
#include "flags.hpp"
#include "muzero_config.hpp"
#include "muzero_selfplay.hpp"

namespace lookahead::cli {

namespace {

const std::vector<std::string>& kEnvNames = muzero::muzero_environment_names();

// --max-memory: the GiB a run may hold by its pre-flight estimate, as the
// other commands' (the built-in CartPole configuration needs about 0.03).
constexpr double kDefaultMaxMemoryGib = 4.0;
// eval: episodes x steps x simulations, about a day at a few microseconds each.
constexpr double kMaxEvalSimulations = 1e10;

// What `muzero train` writes into its --out directory (rl/muzero config.hpp):
// the marker says the directory is a run of this program, so train refuses
// any other non-empty directory and a user's files are never replaced.
using muzero::kRunMarker;
using muzero::kRunMarkerText;

std::unique_ptr<Environment> build_env(const std::string& name) {
  return muzero::make_muzero_environment(name);
}

nlohmann::json summary_json(const std::string& env, std::uint64_t seed,
                            const muzero::TrainerSummary& s, const std::string& command_line) {
  nlohmann::json j;
  j["command"] = command_line;
  j["version"] = LOOKAHEAD_VERSION;
  j["env"] = env;
  j["seed"] = seed;
  for (const muzero::SummaryEntry& e : muzero::summary_entries(s)) {
    nlohmann::json& v = j[e.key];
    if (const auto* i = std::get_if<std::int64_t>(&e.value)) v = *i;
    // A number not finite yet (no evaluation) is null, as an unset optional.
    else if (const auto* d = std::get_if<double>(&e.value))
      v = std::isfinite(*d) ? nlohmann::json(*d) : nlohmann::json(nullptr);
    else if (const auto* t = std::get_if<std::string>(&e.value))
      v = *t;
    else
      v = nullptr;
  }
  // The message only when there is one.
  if (s.message.empty()) j.erase("message");
  j["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()}};
  return j;
}

// ------------------------------------------------------------ pre-flight

// What a run of `o` on `env` holds in memory at its peak, roughly and from
// below: the networks (a stochastic model's six) with gradients and Adam
// moments, one training batch unrolled (activations and their gradients),
// the replay buffer when full and the log, the last two twice at a
// checkpoint (the state and its serialised copy). The parts name the settings they grow with.
struct MemoryEstimate {
  double networks = 0, batch = 0, replay = 0, log = 0;
  double total() const { return networks + batch + replay + log; }
};

MemoryEstimate estimate_memory(const muzero::TrainerOptions& o, const Environment& env,
                               int time_limit) {
  const auto& n = o.networks;
  const double obs = env.observation_dim(), actions = env.action_space().n;
  double params = 0, widths = 0;
  const auto mlp = [&](double in, const std::vector<int>& hidden, double out) {
    double from = in;
    for (const int h : hidden) {
      params += from * h + h + (n.layer_norm ? 2.0 * h : 0.0);
      widths += h;
      from = h;
    }
    params += from * out + out;
    widths += out;
  };
  const auto head = [](int support) { return support == 0 ? 1.0 : 2.0 * support + 1; };
  const double stack = obs * o.replay.stack_frames, c = n.chance_outcomes;
  mlp(stack, n.representation_hidden, n.latent_size);
  mlp(n.latent_size + (c > 0 ? c : actions), n.dynamics_hidden,
      n.latent_size + head(n.reward_support));
  mlp(n.latent_size, n.prediction_hidden, actions + head(n.value_support));
  if (c > 0) {  // a stochastic model's afterstate dynamics, afterstate prediction and encoder
    mlp(n.latent_size + actions, n.dynamics_hidden, n.latent_size);
    mlp(n.latent_size, n.prediction_hidden, c + head(n.value_support));
    mlp(2 * stack, n.representation_hidden, c);
  }
  MemoryEstimate m;
  m.networks = params * 8.0 * 4;  // parameters, gradients, two Adam moments
  m.batch = static_cast<double>(o.batch_size) * (o.replay.unroll_steps + 1) * widths * 8.0 * 2;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double steps_budget =
      std::min(o.max_env_steps > 0 ? static_cast<double>(o.max_env_steps) : kInf,
               o.max_episodes > 0 ? static_cast<double>(o.max_episodes) * time_limit : kInf);
  double held = std::min(static_cast<double>(o.replay.capacity_steps), steps_budget);
  if (o.replay.capacity_trajectories > 0)
    held = std::min(held, static_cast<double>(o.replay.capacity_trajectories) * time_limit);
  // A step: its observation and search policy (two heap vectors), action,
  // reward, root value and priority.
  m.replay = held * (8.0 * (obs + actions) + 96) * 2;
  // A log row per episode, and an episode is at least one step.
  const double episodes =
      std::min(o.max_episodes > 0 ? static_cast<double>(o.max_episodes) : kInf,
               o.max_env_steps > 0 ? static_cast<double>(o.max_env_steps) : kInf);
  m.log = episodes * 13 * 8 * 2;
  return m;
}

// Error naming the settings of the largest part when the run's estimate
// exceeds --max-memory: better now than as bad_alloc hours into training.
void check_run_memory(const muzero::TrainerOptions& o, const Environment& env, int time_limit,
                      const std::string& source, double max_memory_gib) {
  const MemoryEstimate m = estimate_memory(o, env, time_limit);
  const std::pair<double, const char*> parts[] = {
      {m.replay,
       "the replay buffer (replay.capacity_steps, capacity_trajectories, and the budget)"},
      {m.networks, "the networks ([network] latent_size and the hidden layers)"},
      {m.batch, "a training batch (train.batch_size x replay.unroll_steps x the layer widths)"},
      {m.log, "the log, a row per episode (budget.max_env_steps without budget.max_episodes)"}};
  const auto* largest = &parts[0];
  for (const auto& p : parts)
    if (p.first > largest->first) largest = &p;
  check_memory(m.total(), max_memory_gib,
               source + ": this run, most of it for " + largest->second + ",", "--max-memory");
}

// -------------------------------------------------------- run directories

void check_run_directory(const std::string& out) {
  muzero::check_run_directory(out, "--out");
}

// Error when the output `resolved` (of `flag`) is one of the run's files in
// `dir`: a summary must never replace the checkpoint it describes.
void refuse_run_file(const std::string& flag, const std::string& path, const std::string& resolved,
                     const std::string& dir, const std::string& dir_flag) {
  namespace fs = std::filesystem;
  std::vector<std::string> files = muzero::run_file_names();
  files.push_back(kRunMarker);
  for (const std::string& f : files) {
    std::error_code ec;
    const fs::path p = fs::weakly_canonical(fs::absolute(fs::path(dir) / f), ec);
    if (!ec && p.string() == resolved)
      throw make_error(flag, ": '", path, "' is the run's ", f, " (", dir_flag, " '", dir,
                       "'): give the summary a file of its own");
  }
}

// The canonical form of an input file, to compare with an output's.
std::string canonical_input(const std::string& path) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  return ec ? std::string() : p.string();
}

std::string dump(const nlohmann::json& j) {
  // The command line and paths may hold bytes that are not UTF-8: shown as
  // U+FFFD rather than failing after the work.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// ------------------------------------------------------------------ train

struct TrainArgs {
  std::string env = "cartpole";
  std::string config;
  bool config_set = false;
  std::string out;
  bool resume = false;
  bool stop_when_solved = false;
  std::optional<long long> seed;
  std::optional<long long> diagnostics;
  std::string json;
  bool json_set = false;
  bool quiet = false;
  double max_memory_gib = kDefaultMaxMemoryGib;
};

int run_train(const TrainArgs& a, const std::string& command_line) {
  namespace fs = std::filesystem;
  // Under mpirun rank 0 is the learner and ranks 1..N-1 self-play actors;
  // every rank reads the same configuration.
  const dist::World& world = dist::world();
  const int actors = world.size > 1 ? world.size - 1 : 1;
  muzero::TrainerOptions o = load_config(a.config, a.env, "--config", a.config_set, actors);
  if (a.seed) o.seed = static_cast<std::uint64_t>(*a.seed);
  if (a.stop_when_solved) o.stop_when_solved = true;
  if (a.diagnostics) o.diagnostics_interval = *a.diagnostics;
  o.checkpoint_dir = a.out;
  const auto env = build_env(a.env);
  check_run_memory(o, *env, registered_time_limit(muzero::muzero_environment_spec(a.env).name),
                   a.config_set ? a.config : "(defaults)", a.max_memory_gib);
  if (!world.root()) {
    serve_self_play(*env, o);
    return 0;
  }
  std::optional<dist::Scheduler> remote;
  if (world.size > 1) remote.emplace();  // stops the actors on every way out
  SelfPlayTraffic traffic;

  // Every output is checked before training starts: the run directory, each
  // file in it, and --json (which must be none of them, nor the config).
  check_run_directory(a.out);
  OutputSet start;
  const auto marker = start.add("--out", (fs::path(a.out) / kRunMarker).string());
  const auto config_copy = start.add("--out", (fs::path(a.out) / "config.toml").string());
  const auto run_file = start.add("--out", (fs::path(a.out) / "run.toml").string());
  for (const char* f : {"checkpoint.bin", "log.csv"})
    start.add("--out", (fs::path(a.out) / f).string());  // checked, written by the trainer
  if (o.diagnostics_interval > 0)
    start.add("--out", (fs::path(a.out) / "diagnostics.csv").string());
  OutputSet finish;
  std::optional<OutputSet::Handle> json;
  if (a.json_set) {
    start.add("--json", a.json);  // two outputs on one file: an error now
    json = finish.add("--json", a.json);
    if (a.config_set && finish.resolved(*json) == canonical_input(a.config))
      throw make_error("--json: '", a.json, "' is the --config file: give the summary its own");
  }

  muzero::Trainer trainer(*env, o);
  if (remote) trainer.set_round_player(remote_round_player(*remote, traffic, o.selfplay_group()));
  if (a.resume) {
    if (!muzero::Trainer::has_checkpoint(a.out))
      throw make_error("--resume: no checkpoint in '", a.out, "'");
    // A slippery lake and its plain map share Gymnasium's id, which is all
    // the checkpoint records: run.toml names the world the run trained on.
    if (fs::exists(fs::path(a.out) / "run.toml")) {
      const std::string before = muzero::load_run(a.out, "--resume").env;
      if (before != a.env)
        throw make_error("--resume: the run in '", a.out, "' trained on --env ", before, ", not ",
                         a.env);
    }
    trainer.load_checkpoint(a.out);
  } else if (muzero::Trainer::has_checkpoint(a.out)) {
    throw make_error("--out '", a.out,
                     "' already holds a checkpoint: pass --resume to continue it, or another "
                     "directory");
  }
  // What eval needs to rebuild the run: the environment, the seed and the configuration.
  start.set(marker, kRunMarkerText);
  start.set(config_copy, a.config_set ? read_text_file(a.config) : std::string());
  start.set(run_file, muzero::run_file_text(a.env, o));
  start.commit();

  const bool tty = ::isatty(2) == 1;
  if (!a.quiet)
    trainer.set_progress([tty, last = -1e9](const muzero::TrainerProgress& p) mutable {
      const bool evaluated = !std::isnan(p.row.eval_mean_return);
      // A live line on a terminal; in a log a line per evaluation or per 10 s.
      if (!tty && !evaluated && p.row.wall_seconds - last < 10.0) return;
      last = p.row.wall_seconds;
      std::ostringstream os;
      os << (tty ? "\r" : "") << "episode " << p.row.episode << "  env steps " << p.row.env_steps
         << "  training steps " << p.row.training_steps << "  return " << p.row.episode_return
         << "  eval "
         << (std::isnan(p.summary.eval_mean_return)
                 ? std::string("-")
                 : lab::format_quoted(p.summary.eval_mean_return))
         << "  " << lab::format_quoted(p.row.wall_seconds) << " s" << (tty ? "   " : "\n");
      std::cerr << os.str() << std::flush;
    });
  const muzero::TrainerSummary s = trainer.run();
  if (remote) remote->stop();
  if (!a.quiet && tty) std::cerr << "\n";
  if (json) {
    nlohmann::json j = summary_json(env->name(), o.seed, s, command_line);
    j["selfplay"] = selfplay_json(traffic, remote ? remote->workers() : 0, o.episodes_per_round,
                                  o.selfplay_group(), s);
    finish.set(*json, dump(j));
    finish.commit();
  }
  if (!a.quiet) {
    std::ostringstream os;
    os << "muzero train on " << env->name() << " (seed " << o.seed
       << "): " << muzero::trainer_status_name(s.status) << " after " << s.env_steps
       << " env steps, " << s.episodes << " episodes, " << s.training_steps << " training steps, "
       << lab::format_quoted(s.wall_seconds) << " s\n  last eval "
       << lab::format_quoted(s.eval_mean_return) << ", solved (>= " << s.solve_threshold << ") "
       << (s.env_steps_to_solve ? "at " + std::to_string(*s.env_steps_to_solve) + " env steps"
                                : std::string("never"));
    if (s.kept_at_env_steps)
      os << "\n  deployed: the best evaluation's network (kept at " << *s.kept_at_env_steps
         << " env steps), held-out eval " << lab::format_quoted(s.final_eval_mean_return);
    else
      os << "\n  deployed: the last network";
    os << "\n  checkpoint " << a.out << "/checkpoint.bin, log " << a.out << "/log.csv\n";
    if (!s.message.empty()) os << "  " << s.message << "\n";
    std::cout << os.str();
  }
  return s.status == muzero::TrainerStatus::NonFiniteLoss ? 1 : 0;
}

// ------------------------------------------------------------------- eval

struct EvalArgs {
  std::string checkpoint;
  int episodes = 20;
  std::string search = "mcts";
  std::optional<int> simulations;
  std::string json;
  bool json_set = false;
  bool quiet = false;
  double max_memory_gib = kDefaultMaxMemoryGib;
};

int run_eval(const EvalArgs& a, const std::string& command_line) {
  namespace fs = std::filesystem;
  const muzero::ActingMode mode = muzero::parse_acting_mode(a.search);
  if (a.simulations && mode != muzero::ActingMode::Mcts && mode != muzero::ActingMode::Gumbel)
    throw make_error("--simulations: --search ", a.search,
                     " runs no simulations (only mcts and gumbel do)");
  // The summary is checked before the work, and must not be one of the run's files.
  OutputSet outputs;
  std::optional<OutputSet::Handle> json;
  if (a.json_set) {
    json = outputs.add("--json", a.json);
    refuse_run_file("--json", a.json, outputs.resolved(*json), a.checkpoint, "--checkpoint");
  }
  const muzero::SavedRun saved = muzero::load_run(a.checkpoint, "--checkpoint");
  const std::string env_name = muzero::muzero_environment_spec(saved.env).name;
  const muzero::TrainerOptions& o = saved.options;
  const auto env = build_env(saved.env);
  check_run_memory(o, *env, registered_time_limit(env_name), saved.source, a.max_memory_gib);
  muzero::Trainer trainer(*env, o);
  trainer.load_checkpoint(a.checkpoint);
  // The network a user of the run gets: the kept best with eval.keep_best.
  trainer.networks().set_all_parameters(trainer.deployed_parameters());
  muzero::AgentOptions agent = o.agent;
  agent.mode = mode;
  if (a.simulations) agent.puct.simulations = agent.gumbel.simulations = *a.simulations;
  // Evaluation keeps no checkpoint: work that would take days is refused
  // rather than started (a simulation costs microseconds).
  const double simulations = mode == muzero::ActingMode::Mcts     ? agent.puct.simulations
                             : mode == muzero::ActingMode::Gumbel ? agent.gumbel.simulations
                                                                  : 1.0;
  const double work = double(a.episodes) * registered_time_limit(env_name) * simulations;
  if (work > kMaxEvalSimulations)
    throw make_error("--episodes ", a.episodes, " x ", registered_time_limit(env_name), " steps x ",
                     simulations,
                     " simulations (--simulations or the config's) = ", lab::format_quoted(work),
                     " simulations, more than an evaluation may run (",
                     lab::format_quoted(kMaxEvalSimulations), ": days of work)");
  const auto start = std::chrono::steady_clock::now();
  const muzero::EvaluationResult e =
      muzero::evaluate(trainer.networks(), *env, agent, a.episodes, o.replay.stack_frames,
                       muzero::derive_seed(o.seed, 99));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const muzero::TrainerSummary& s = trainer.summary();
  if (json) {
    nlohmann::json j = summary_json(env->name(), o.seed, s, command_line);
    j["search"] = muzero::acting_mode_name(agent.mode);
    j["eval_episodes"] = a.episodes;
    j["eval_simulations"] =
        agent.mode == muzero::ActingMode::Gumbel ? nlohmann::json(agent.gumbel.simulations)
        : agent.mode == muzero::ActingMode::Mcts ? nlohmann::json(agent.puct.simulations)
                                                 : nlohmann::json(nullptr);
    j["eval_mean_return"] = e.mean_return;
    j["eval_std_return"] = e.std_return;
    j["eval_returns"] = e.returns;
    j["eval_lengths"] = e.lengths;
    j["eval_wall_seconds"] = seconds;
    outputs.set(*json, dump(j));
    outputs.commit();
  }
  if (!a.quiet) {
    std::ostringstream os;
    os << "muzero eval of " << a.checkpoint << " (" << env->name() << ", " << s.env_steps
       << " env steps trained) by " << muzero::acting_mode_name(agent.mode) << ": mean return "
       << lab::format_quoted(e.mean_return) << " (std " << lab::format_quoted(e.std_return)
       << ") over " << a.episodes << " episodes\n  returns";
    for (double r : e.returns) os << " " << r;
    os << "\n";
    std::cout << os.str();
  }
  return 0;
}

}  // namespace

void check_muzero_config(const std::string& text, const std::string& source,
                         const std::string& env) {
  muzero::parse_trainer_config(text, source, env);
}

Runner add_muzero_command(CLI::App& app, const std::string& command_line) {
  auto* cmd = app.add_subcommand(
      "muzero", "MuZero: learn a model, value and policy from self-play with search (rl/muzero)");
  cmd->require_subcommand(1);
  auto train = std::make_shared<TrainArgs>();
  auto* t = cmd->add_subcommand(
      "train", "Self-play and training interleaved, periodic greedy evaluation, checkpoints");
  t->add_option("--env", train->env,
                "World: cartpole (default), cartpole-v0, frozenlake (4x4), frozenlake8x8 "
                "(non-slippery lakes), frozenlake-slippery, frozenlake8x8-slippery")
      ->check(CLI::IsMember(kEnvNames));
  auto* config = t->add_option("--config", train->config,
                               "TOML configuration (default: the built-in one of --env, as "
                               "examples/configs/muzero_cartpole.toml; on the lakes discount "
                               "0.97 and agent.min_max_range 0.1)");
  t->add_option("--out", train->out,
                "Directory of the checkpoint, log.csv and run files: new, empty, or an earlier "
                "run's (marked by its .lookahead-run)")
      ->required();
  t->add_flag("--resume", train->resume, "Continue the checkpoint in --out exactly");
  add_number(t, "--seed", train->seed, "Seed (overrides the file's)", 0LL, kMaxRunSeed);
  add_number(t, "--diagnostics", train->diagnostics,
             "Write diagnostics.csv in --out: losses, gradient norm, learning rate, value and "
             "root-value errors against the n-step targets, priority quantiles and visit entropy "
             "every N training steps (as log.diagnostics_interval; 0: off, the default)",
             0LL, static_cast<long long>(muzero::kMaxDiagnosticsInterval));
  t->add_flag(
      "--stop-when-solved", train->stop_when_solved,
      "Stop at the first evaluation at or above the solve threshold (as eval.stop_when_solved)");
  auto* train_json = t->add_option("--json", train->json, "Write a JSON summary here");
  t->add_flag("--quiet", train->quiet, "No progress or summary");
  add_number(t, "--max-memory", train->max_memory_gib,
             "GiB the run may hold by its pre-flight estimate (networks, a training batch, the "
             "replay buffer and the log); a larger one is refused before it starts (default 4)",
             0.001, 1024.0);
  auto eval = std::make_shared<EvalArgs>();
  auto* e = cmd->add_subcommand("eval", "Greedy evaluation of a checkpoint by any search");
  e->add_option("--checkpoint", eval->checkpoint, "A `muzero train --out` directory")->required();
  add_number(e, "--episodes", eval->episodes, "Evaluation episodes (default 20)", 1,
             kMaxEvalEpisodes);
  e->add_option("--search", eval->search, "mcts (default), gumbel, naive or policy")
      ->check(CLI::IsMember(muzero::acting_mode_names()));
  add_number(e, "--simulations", eval->simulations,
             "Simulations of mcts / gumbel (default: the configuration's agent.simulations or "
             "agent.gumbel_simulations)",
             1, kMaxSimulations);
  auto* eval_json = e->add_option("--json", eval->json, "Write a JSON summary here");
  e->add_flag("--quiet", eval->quiet, "No summary");
  add_number(e, "--max-memory", eval->max_memory_gib,
             "GiB the run may hold by its pre-flight estimate (networks, a training batch, the "
             "replay buffer and the log); a larger one is refused before it starts (default 4)",
             0.001, 1024.0);
  return [train, eval, t, config, train_json, eval_json, command_line] {
    train->config_set = config->count() > 0;
    train->json_set = train_json->count() > 0;
    eval->json_set = eval_json->count() > 0;
    if (t->parsed()) return run_train(*train, command_line);
    return run_eval(*eval, command_line);
  };
}

}  // namespace lookahead::cli
