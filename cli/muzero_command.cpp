// `lookahead muzero train|eval`: the MuZero learning loop (rl/muzero) on a
// discrete world, configured by a TOML file, with checkpoints, resume and a
// JSON summary; and the greedy evaluation of a checkpoint by any search.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/lab/experiment.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "config.hpp"

namespace lookahead::cli {

namespace {

const std::vector<std::string> kEnvNames = {"cartpole", "cartpole-v0", "frozenlake",
                                            "frozenlake8x8"};

void read_ints(ConfigSection& s, const std::string& key, std::vector<int>& v, int lo, int hi) {
  if (s.has(key)) s.read(key, v, lo, hi);
}

// Reads every key of a MuZero configuration file into options that start
// from muzero::default_trainer_options(env); unknown keys are errors.
muzero::TrainerOptions load_config(const std::string& path, const std::string& env) {
  muzero::TrainerOptions o = muzero::default_trainer_options(env);
  ConfigFile file = path.empty() ? ConfigFile() : ConfigFile::load(path);
  ConfigSection root = file.root();
  long long seed = static_cast<long long>(o.seed);
  root.read("seed", seed, 0, std::numeric_limits<long long>::max());
  o.seed = static_cast<std::uint64_t>(seed);

  ConfigSection net = root.section("network");
  net.read("latent_size", o.networks.latent_size, 2, 4096);
  read_ints(net, "representation_hidden", o.networks.representation_hidden, 1, 4096);
  read_ints(net, "dynamics_hidden", o.networks.dynamics_hidden, 1, 4096);
  read_ints(net, "prediction_hidden", o.networks.prediction_hidden, 1, 4096);
  std::string activation = muzero::to_string(o.networks.activation);
  net.read("activation", activation, {"relu", "elu", "tanh"});
  o.networks.activation = muzero::parse_activation(activation, "network.activation");
  net.read("layer_norm", o.networks.layer_norm);
  net.read("value_support", o.networks.value_support, 0, 1000);
  net.read("reward_support", o.networks.reward_support, 0, 1000);

  ConfigSection rep = root.section("replay");
  rep.read("unroll_steps", o.replay.unroll_steps, 1, 100);
  rep.read("td_steps", o.replay.td_steps, 1, 10000);
  rep.read("discount", o.replay.discount, 0.0, 1.0);
  rep.read("stack_frames", o.replay.stack_frames, 1, 64);
  long long capacity = o.replay.capacity_steps;
  rep.read("capacity_steps", capacity, 1, 1'000'000'000);
  o.replay.capacity_steps = capacity;
  long long capacity_trajectories = o.replay.capacity_trajectories;
  rep.read("capacity_trajectories", capacity_trajectories, 0, 1'000'000'000);
  o.replay.capacity_trajectories = capacity_trajectories;
  rep.read("priority_alpha", o.replay.priority_alpha, 0.0, 1.0);
  rep.read("priority_beta", o.replay.priority_beta, 0.0, 1.0);
  rep.read("priority_epsilon", o.replay.priority_epsilon, 1e-300, 1e6);
  rep.read("reanalyse_fraction", o.reanalyse_fraction, 0.0, 1.0);

  ConfigSection tr = root.section("train");
  tr.read("batch_size", o.batch_size, 1, 65536);
  tr.read("training_ratio", o.training_ratio, 1e-6, 1000.0);
  long long warmup = o.warmup_steps;
  tr.read("warmup_steps", warmup, 0, 1'000'000'000);
  o.warmup_steps = warmup;
  tr.read("learning_rate", o.training.adam.learning_rate, 0.0, 10.0);
  tr.read("weight_decay", o.training.adam.weight_decay, 0.0, 1.0);
  tr.read("max_gradient_norm", o.training.max_gradient_norm, 1e-12, 1e300);
  tr.read("policy_loss_weight", o.training.policy_loss_weight, 0.0, 1e6);
  tr.read("value_loss_weight", o.training.value_loss_weight, 0.0, 1e6);
  tr.read("reward_loss_weight", o.training.reward_loss_weight, 0.0, 1e6);
  tr.read("dynamics_gradient_scale", o.training.dynamics_gradient_scale, 0.0, 1.0);
  std::string schedule = o.training.schedule ? "cosine" : "constant";
  if (o.training.schedule && o.training.schedule->kind == nn::LrSchedule::Kind::Step)
    schedule = "step";
  tr.read("lr_schedule", schedule, {"constant", "step", "cosine"});
  nn::LrSchedule lr = o.training.schedule.value_or(nn::LrSchedule{});
  long long lr_warmup = lr.warmup_steps, lr_decay = lr.decay_steps, lr_step = lr.step_size;
  tr.read("lr_warmup_steps", lr_warmup, 0, 1'000'000'000);
  tr.read("lr_decay_steps", lr_decay, 1, 1'000'000'000);
  tr.read("lr_step_size", lr_step, 1, 1'000'000'000);
  tr.read("lr_gamma", lr.gamma, 1e-12, 1.0);
  tr.read("lr_min", lr.min_rate, 0.0, 10.0);
  if (schedule == "constant") {
    o.training.schedule.reset();
  } else {
    lr.kind = schedule == "step" ? nn::LrSchedule::Kind::Step : nn::LrSchedule::Kind::Cosine;
    lr.base_rate = o.training.adam.learning_rate;
    lr.warmup_steps = lr_warmup;
    lr.decay_steps = lr_decay;
    lr.step_size = lr_step;
    if (lr.min_rate > lr.base_rate)
      throw make_error(file.source(), ": train.lr_min = ", lr.min_rate,
                       " exceeds train.learning_rate = ", lr.base_rate);
    o.training.schedule = lr;
  }

  ConfigSection ag = root.section("agent");
  std::string search = muzero::acting_mode_name(o.agent.mode);
  ag.read("search", search, {"mcts", "gumbel", "naive", "policy"});
  o.agent.mode = muzero::parse_acting_mode(search);
  ag.read("simulations", o.agent.puct.simulations, 1, 100000);
  ag.read("c1", o.agent.puct.c1, 1e-9, 1e6);
  ag.read("c2", o.agent.puct.c2, 1e-9, 1e12);
  ag.read("dirichlet_alpha", o.agent.puct.dirichlet_alpha, 1e-9, 1e6);
  ag.read("dirichlet_fraction", o.agent.puct.dirichlet_fraction, 0.0, 1.0);
  ag.read("gumbel_simulations", o.agent.gumbel.simulations, 1, 100000);
  ag.read("gumbel_considered", o.agent.gumbel.max_considered_actions, 1, 1000);
  ag.read("gumbel_scale", o.agent.gumbel.gumbel_scale, 0.0, 1e6);
  ag.read("naive_depth", o.agent.depth.depth, 1, 30);
  ag.read("naive_epsilon", o.agent.depth.epsilon, 0.0, 1.0);

  ConfigSection te = root.section("temperature");
  std::string by = muzero::schedule_by_name(o.temperature.by);
  te.read("by", by, {"episode", "training_step"});
  o.temperature.by = muzero::parse_schedule_by(by);
  te.read("initial", o.temperature.initial, 0.0, 1e6);
  std::vector<int> thresholds;
  std::vector<double> values;
  for (const auto& [t, v] : o.temperature.steps) {
    thresholds.push_back(static_cast<int>(t));
    values.push_back(v);
  }
  if (te.has("thresholds")) te.read("thresholds", thresholds, 0, 2'000'000'000);
  if (te.has("values")) te.read("values", values, 0.0, 1e6);
  if (thresholds.size() != values.size())
    throw make_error(file.source(), ": temperature.thresholds has ", thresholds.size(),
                     " entries and temperature.values ", values.size(), "; they must pair up");
  o.temperature.steps.clear();
  for (std::size_t i = 0; i < thresholds.size(); ++i)
    o.temperature.steps.emplace_back(thresholds[i], values[i]);

  ConfigSection bu = root.section("budget");
  long long max_steps = o.max_env_steps, max_episodes = o.max_episodes;
  bu.read("max_env_steps", max_steps, 0, 1'000'000'000'000);
  bu.read("max_episodes", max_episodes, 0, 1'000'000'000'000);
  bu.read("max_wall_seconds", o.max_wall_seconds, 0.0, 1e9);
  o.max_env_steps = max_steps;
  o.max_episodes = max_episodes;

  ConfigSection ev = root.section("eval");
  long long interval = o.eval_interval_steps;
  ev.read("interval_steps", interval, 0, 1'000'000'000);
  o.eval_interval_steps = interval;
  ev.read("episodes", o.eval_episodes, 1, 100000);
  if (ev.has("solve_threshold")) {
    double threshold = 0.0;
    ev.read("solve_threshold", threshold, -1e12, 1e12);
    o.solve_threshold = threshold;
  }
  ev.read("stop_when_solved", o.stop_when_solved);

  ConfigSection ck = root.section("checkpoint");
  long long every = o.checkpoint_interval_episodes;
  ck.read("interval_episodes", every, 1, 1'000'000'000);
  o.checkpoint_interval_episodes = every;

  file.finish();
  // The searches back up with the discount the value targets use.
  o.agent.puct.discount = o.agent.gumbel.discount = o.agent.depth.discount = o.replay.discount;
  o.validate();
  return o;
}

std::unique_ptr<Environment> build_env(const std::string& name) {
  EnvSpec spec;
  spec.name = name;
  // FrozenLake's observation is the state index; the networks get it one-hot.
  spec.one_hot = name == "frozenlake" || name == "frozenlake8x8";
  return make_environment(spec);
}

nlohmann::json optional_json(const std::optional<std::int64_t>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json number_json(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json summary_json(const std::string& env, std::uint64_t seed,
                            const muzero::TrainerSummary& s, const std::string& command_line) {
  nlohmann::json j;
  j["command"] = command_line;
  j["version"] = LOOKAHEAD_VERSION;
  j["env"] = env;
  j["seed"] = seed;
  j["status"] = muzero::trainer_status_name(s.status);
  j["env_steps"] = s.env_steps;
  j["episodes"] = s.episodes;
  j["training_steps"] = s.training_steps;
  j["evaluations"] = s.evaluations;
  j["reanalysed_targets"] = s.reanalysed_targets;
  j["wall_seconds"] = s.wall_seconds;
  j["eval_mean_return"] = number_json(s.eval_mean_return);
  j["best_eval_mean_return"] = number_json(s.best_eval_mean_return);
  j["solve_threshold"] = s.solve_threshold;
  j["env_steps_to_solve"] = optional_json(s.env_steps_to_solve);
  j["episodes_to_solve"] = optional_json(s.episodes_to_solve);
  j["wall_seconds_to_solve"] = optional_json(s.wall_seconds_to_solve);
  j["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()}};
  if (!s.message.empty()) j["message"] = s.message;
  return j;
}

struct TrainArgs {
  std::string env = "cartpole";
  std::string config;
  std::string out;
  bool resume = false;
  bool stop_when_solved = false;
  long long seed = -1;
  std::string json;
  bool quiet = false;
};

int run_train(const TrainArgs& a, const std::string& command_line) {
  if (a.out.empty()) throw make_error("--out: a directory is required");
  muzero::TrainerOptions o = load_config(a.config, a.env);
  if (a.seed >= 0) o.seed = static_cast<std::uint64_t>(a.seed);
  if (a.stop_when_solved) o.stop_when_solved = true;
  o.checkpoint_dir = a.out;
  const auto env = build_env(a.env);
  muzero::Trainer trainer(*env, o);
  if (a.resume) {
    if (!muzero::Trainer::has_checkpoint(a.out))
      throw make_error("--resume: no checkpoint in '", a.out, "'");
    trainer.load_checkpoint(a.out);
  } else if (muzero::Trainer::has_checkpoint(a.out)) {
    throw make_error("--out '", a.out,
                     "' already holds a checkpoint: pass --resume to continue it, or another "
                     "directory");
  }
  // What eval needs to rebuild the run: the environment, the seed and the configuration.
  std::filesystem::create_directories(a.out);
  const std::string config_text = a.config.empty() ? std::string() : read_text_file(a.config);
  std::ostringstream run;
  run << "env = \"" << a.env << "\"\nseed = " << o.seed << "\n";
  write_output(a.out + "/config.toml", config_text);
  write_output(a.out + "/run.toml", run.str());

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
  if (!a.quiet && tty) std::cerr << "\n";
  if (!a.json.empty())
    write_output(a.json, summary_json(env->name(), o.seed, s, command_line).dump(2) + "\n");
  if (!a.quiet) {
    std::ostringstream os;
    os << "muzero train on " << env->name() << " (seed " << o.seed
       << "): " << muzero::trainer_status_name(s.status) << " after " << s.env_steps
       << " env steps, " << s.episodes << " episodes, " << s.training_steps << " training steps, "
       << lab::format_quoted(s.wall_seconds) << " s\n  last eval "
       << lab::format_quoted(s.eval_mean_return) << ", solved (>= " << s.solve_threshold << ") "
       << (s.env_steps_to_solve ? "at " + std::to_string(*s.env_steps_to_solve) + " env steps"
                                : std::string("never"))
       << "\n  checkpoint " << a.out << "/checkpoint.bin, log " << a.out << "/log.csv\n";
    if (!s.message.empty()) os << "  " << s.message << "\n";
    std::cout << os.str();
  }
  return s.status == muzero::TrainerStatus::NonFiniteLoss ? 1 : 0;
}

struct EvalArgs {
  std::string checkpoint;
  int episodes = 20;
  std::string search = "mcts";
  int simulations = 0;
  std::string json;
  bool quiet = false;
};

int run_eval(const EvalArgs& a, const std::string& command_line) {
  if (a.episodes < 1) throw make_error("--episodes: ", a.episodes, " must be >= 1");
  const std::string run_path = a.checkpoint + "/run.toml";
  if (!std::filesystem::exists(run_path))
    throw make_error("--checkpoint '", a.checkpoint, "': no run.toml (not a muzero train --out)");
  ConfigFile run = ConfigFile::load(run_path);
  std::string env_name;
  long long seed = 0;
  run.root().read("env", env_name, kEnvNames);
  run.root().read("seed", seed, 0, std::numeric_limits<long long>::max());
  run.finish();
  const std::string config_path = a.checkpoint + "/config.toml";
  muzero::TrainerOptions o = load_config(
      std::filesystem::exists(config_path) && std::filesystem::file_size(config_path) > 0
          ? config_path
          : std::string(),
      env_name);
  o.seed = static_cast<std::uint64_t>(seed);
  const auto env = build_env(env_name);
  muzero::Trainer trainer(*env, o);
  trainer.load_checkpoint(a.checkpoint);
  muzero::AgentOptions agent = o.agent;
  agent.mode = muzero::parse_acting_mode(a.search);
  if (a.simulations > 0) agent.puct.simulations = agent.gumbel.simulations = a.simulations;
  const auto start = std::chrono::steady_clock::now();
  const muzero::EvaluationResult e =
      muzero::evaluate(trainer.networks(), *env, agent, a.episodes, o.replay.stack_frames,
                       muzero::derive_seed(o.seed, 99));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const muzero::TrainerSummary& s = trainer.summary();
  if (!a.json.empty()) {
    nlohmann::json j = summary_json(env->name(), o.seed, s, command_line);
    j["search"] = muzero::acting_mode_name(agent.mode);
    j["eval_episodes"] = a.episodes;
    j["eval_mean_return"] = e.mean_return;
    j["eval_std_return"] = e.std_return;
    j["eval_returns"] = e.returns;
    j["eval_wall_seconds"] = seconds;
    write_output(a.json, j.dump(2) + "\n");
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

Runner add_muzero_command(CLI::App& app, const std::string& command_line) {
  auto* cmd = app.add_subcommand(
      "muzero", "MuZero: learn a model, value and policy from self-play with search (rl/muzero)");
  cmd->require_subcommand(1);
  auto train = std::make_shared<TrainArgs>();
  auto* t = cmd->add_subcommand(
      "train", "Self-play and training interleaved, periodic greedy evaluation, checkpoints");
  t->add_option("--env", train->env, "World: cartpole (default), cartpole-v0, frozenlake")
      ->check(CLI::IsMember(kEnvNames));
  t->add_option("--config", train->config,
                "TOML configuration (default: the built-in CartPole configuration, as "
                "examples/configs/muzero_cartpole.toml)");
  t->add_option("--out", train->out, "Directory of the checkpoint, log.csv and run files")
      ->required();
  t->add_flag("--resume", train->resume, "Continue the checkpoint in --out exactly");
  t->add_option("--seed", train->seed, "Seed (overrides the file's)");
  t->add_flag(
      "--stop-when-solved", train->stop_when_solved,
      "Stop at the first evaluation at or above the solve threshold (as eval.stop_when_solved)");
  t->add_option("--json", train->json, "Write a JSON summary here");
  t->add_flag("--quiet", train->quiet, "No progress or summary");
  auto eval = std::make_shared<EvalArgs>();
  auto* e = cmd->add_subcommand("eval", "Greedy evaluation of a checkpoint by any search");
  e->add_option("--checkpoint", eval->checkpoint, "A `muzero train --out` directory")->required();
  e->add_option("--episodes", eval->episodes, "Evaluation episodes (default 20)");
  e->add_option("--search", eval->search, "mcts (default), gumbel, naive or policy")
      ->check(CLI::IsMember(muzero::acting_mode_names()));
  e->add_option("--simulations", eval->simulations,
                "Simulations of mcts / gumbel (default: the configuration's)");
  e->add_option("--json", eval->json, "Write a JSON summary here");
  e->add_flag("--quiet", eval->quiet, "No summary");
  return [train, eval, t, command_line] {
    if (t->parsed()) return run_train(*train, command_line);
    return run_eval(*eval, command_line);
  };
}

}  // namespace lookahead::cli
