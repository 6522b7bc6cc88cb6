// MuZero's configuration file and run directories: config.hpp.
#include <lookahead/rl/muzero/config.hpp>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <sstream>
#include <vector>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/dynamics/registry.hpp>

namespace lookahead::muzero {

namespace {

void read_ints(ConfigSection& s, const std::string& key, std::vector<int>& v, int lo, int hi) {
  if (s.has(key)) s.read(key, v, lo, hi);
}

}  // namespace

TrainerOptions read_trainer_config(ConfigFile& file, const std::string& env, int actors) {
  TrainerOptions o = default_trainer_options(env);
  ConfigSection root = file.root();
  long long seed = static_cast<long long>(o.seed);
  root.read("seed", seed, 0, kMaxConfigSeed);
  o.seed = static_cast<std::uint64_t>(seed);

  ConfigSection net = root.section("network");
  net.read("latent_size", o.networks.latent_size, 2, 4096);
  read_ints(net, "representation_hidden", o.networks.representation_hidden, 1, 4096);
  read_ints(net, "dynamics_hidden", o.networks.dynamics_hidden, 1, 4096);
  read_ints(net, "prediction_hidden", o.networks.prediction_hidden, 1, 4096);
  std::string activation = to_string(o.networks.activation);
  net.read("activation", activation, {"relu", "elu", "tanh"});
  o.networks.activation = parse_activation(activation, "network.activation");
  net.read("layer_norm", o.networks.layer_norm);
  net.read("value_support", o.networks.value_support, 0, 1000);
  net.read("reward_support", o.networks.reward_support, 0, 1000);
  net.read("chance_outcomes", o.networks.chance_outcomes, 0, kMaxChanceOutcomes);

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
  long long target_interval = o.target_network_interval;
  rep.read("target_network_interval", target_interval, 0, kMaxTargetNetworkInterval);
  o.target_network_interval = target_interval;
  rep.read("reanalyse_search_rate", o.reanalyse_search_rate, 0.0, kMaxReanalyseRate);
  rep.read("reanalyse_simulations", o.reanalyse_simulations, 0, kMaxReanalyseSimulations);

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
  tr.read("consistency_loss_weight", o.training.consistency_loss_weight, 0.0, 1e6);
  tr.read("chance_loss_weight", o.training.chance_loss_weight, 0.0, 1e6);
  tr.read("commitment_loss_weight", o.training.commitment_loss_weight, 0.0, 1e6);
  tr.read("dynamics_gradient_scale", o.training.dynamics_gradient_scale, 0.0, 1.0);
  tr.read("shards", o.training.shards, 1, kMaxTrainingShards);
  tr.read("threads", o.training.threads, 1, kMaxTrainingShards);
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
  std::string search = acting_mode_name(o.agent.mode);
  ag.read("search", search, {"mcts", "gumbel", "naive", "policy"});
  o.agent.mode = parse_acting_mode(search);
  ag.read("simulations", o.agent.puct.simulations, 1, kMaxSimulations);
  ag.read("c1", o.agent.puct.c1, 1e-9, 1e6);
  ag.read("c2", o.agent.puct.c2, 1e-9, 1e12);
  ag.read("dirichlet_alpha", o.agent.puct.dirichlet_alpha, 1e-9, 1e6);
  ag.read("dirichlet_fraction", o.agent.puct.dirichlet_fraction, 0.0, 1.0);
  ag.read("min_max_range", o.agent.puct.min_max_range, 0.0, 1e6);
  o.agent.gumbel.min_max_range = o.agent.puct.min_max_range;
  ag.read("gumbel_simulations", o.agent.gumbel.simulations, 1, kMaxSimulations);
  ag.read("gumbel_considered", o.agent.gumbel.max_considered_actions, 1, 1000);
  ag.read("gumbel_scale", o.agent.gumbel.gumbel_scale, 0.0, 1e6);
  ag.read("naive_depth", o.agent.depth.depth, 1, 30);
  ag.read("naive_epsilon", o.agent.depth.epsilon, 0.0, 1.0);
  std::string root_value = o.agent.root_value_best ? "best" : "mean";
  ag.read("root_value", root_value, {"mean", "best"});
  o.agent.root_value_best = root_value == "best";
  std::string precision = nn::to_string(o.search_precision);
  ag.read("search_precision", precision, {"float64", "float32"});
  o.search_precision = nn::parse_precision(precision, "agent.search_precision");

  ConfigSection te = root.section("temperature");
  std::string by = schedule_by_name(o.temperature.by);
  te.read("by", by, {"episode", "training_step"});
  o.temperature.by = parse_schedule_by(by);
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
  if (max_steps == 0 && max_episodes == 0)
    throw make_error(file.source(),
                     ": budget.max_env_steps and budget.max_episodes are both 0: training would "
                     "never end (give one of them a limit)");

  ConfigSection ev = root.section("eval");
  long long interval = o.eval_interval_steps;
  ev.read("interval_steps", interval, 0, 1'000'000'000);
  o.eval_interval_steps = interval;
  ev.read("episodes", o.eval_episodes, 1, kMaxEvalEpisodes);
  if (ev.has("solve_threshold")) {
    double threshold = 0.0;
    ev.read("solve_threshold", threshold, -1e12, 1e12);
    o.solve_threshold = threshold;
  }
  ev.read("stop_when_solved", o.stop_when_solved);
  ev.read("keep_best", o.keep_best);

  ConfigSection sp = root.section("selfplay");
  sp.read("batch", o.selfplay_batch, 1, kMaxSelfPlayBatch);
  int per_round = 0;
  sp.read("episodes_per_round", per_round, 0, 100000);
  if (per_round == 0) {
    // One group of `batch` episodes per actor and round.
    const long long round = static_cast<long long>(actors) * o.selfplay_batch;
    if (round > 100000)
      throw make_error(file.source(), ": selfplay.batch = ", o.selfplay_batch, " x ", actors,
                       " actors = ", round,
                       " episodes per round, more than selfplay.episodes_per_round allows "
                       "(100000)");
    per_round = static_cast<int>(round);
  }
  o.episodes_per_round = per_round;

  ConfigSection ck = root.section("checkpoint");
  long long every = o.checkpoint_interval_episodes;
  ck.read("interval_episodes", every, 1, 1'000'000'000);
  o.checkpoint_interval_episodes = every;

  ConfigSection lg = root.section("log");
  long long diagnostics = o.diagnostics_interval;
  lg.read("diagnostics_interval", diagnostics, 0, kMaxDiagnosticsInterval);
  o.diagnostics_interval = diagnostics;

  file.finish();
  // The searches back up with the discount the value targets use.
  o.agent.puct.discount = o.agent.gumbel.discount = o.agent.depth.discount = o.replay.discount;
  o.validate();
  return o;
}

TrainerOptions load_trainer_config(const std::string& path, const std::string& env,
                                   const std::string& flag, bool use_file, int actors) {
  ConfigFile file = use_file ? ConfigFile::load(path, flag) : ConfigFile();
  return read_trainer_config(file, env, actors);
}

TrainerOptions parse_trainer_config(const std::string& text, const std::string& source,
                                    const std::string& env, int actors) {
  ConfigFile file = ConfigFile::parse(text, source);
  return read_trainer_config(file, env, actors);
}

const std::vector<std::string>& muzero_environment_names() {
  static const std::vector<std::string> names = {
      "cartpole",      "cartpole-v0",         "frozenlake",
      "frozenlake8x8", "frozenlake-slippery", "frozenlake8x8-slippery"};
  return names;
}

EnvSpec muzero_environment_spec(const std::string& name) {
  const auto& names = muzero_environment_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw make_error("MuZero trains on a discrete world: env '", name,
                     "' is not one (valid: ", join(names), ")");
  static const std::string kSlippery = "-slippery";
  EnvSpec spec;
  spec.slippery = name.size() > kSlippery.size() && name.ends_with(kSlippery);
  spec.name = spec.slippery ? name.substr(0, name.size() - kSlippery.size()) : name;
  // FrozenLake's observation is the state index; the networks get it one-hot.
  spec.one_hot = spec.name == "frozenlake" || spec.name == "frozenlake8x8";
  return spec;
}

std::unique_ptr<Environment> make_muzero_environment(const std::string& name) {
  return make_environment(muzero_environment_spec(name));
}

const std::vector<std::string>& run_file_names() {
  // checkpoint.bin and log.csv are the trainer's (checkpoint.cpp), config.toml
  // and run.toml what load_run rebuilds the run from.
  static const std::vector<std::string> files = {"checkpoint.bin", "log.csv", "diagnostics.csv",
                                                 "config.toml", "run.toml"};
  return files;
}

void check_run_directory(const std::string& out, const std::string& flag) {
  namespace fs = std::filesystem;
  check_output_directory(flag, out);
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  std::vector<std::string> names;
  fs::directory_iterator it(out, ec), end;
  for (; !ec && it != end; it.increment(ec)) names.push_back(it->path().filename().string());
  if (ec) throw make_error(flag, ": cannot list '", out, "': ", ec.message());
  std::sort(names.begin(), names.end());
  if (names.empty()) return;
  if (std::find(names.begin(), names.end(), kRunMarker) != names.end()) {
    const std::string marker = (fs::path(out) / kRunMarker).string();
    std::string text;
    std::error_code kind;
    if (fs::is_regular_file(fs::symlink_status(marker, kind))) {
      try {
        text = read_text_file(marker);
      } catch (const Error& e) {
        throw make_error(flag, ": ", e.what());
      }
    }
    if (text != kRunMarkerText)
      throw make_error(flag, ": '", marker,
                       "' is not the marker of a MuZero run of this format (expected: ",
                       "kind = \"lookahead muzero train\", format = 1)");
    return;
  }
  // A run's own file, or the temporary of one that a killed write left.
  const auto own = [](const std::string& name) {
    for (const std::string& f : run_file_names())
      if (name == f || name.rfind("." + f + ".tmp.", 0) == 0) return true;
    return false;
  };
  const bool legacy = std::all_of(names.begin(), names.end(), own) &&
                      std::find(names.begin(), names.end(), "checkpoint.bin") != names.end();
  if (legacy) return;
  throw make_error(flag, ": '", out, "' is not a MuZero run directory (it holds '", names.front(),
                   "' and no ", kRunMarker,
                   " marker); give a new or empty directory so nothing of yours is replaced");
}

std::string run_file_text(const std::string& env, const TrainerOptions& options) {
  std::ostringstream run;
  run << "env = \"" << env << "\"\nseed = " << options.seed << "\n";
  if (options.episodes_per_round != 1)
    run << "episodes_per_round = " << options.episodes_per_round << "\n";
  if (options.selfplay_group() != 1) run << "selfplay_batch = " << options.selfplay_group() << "\n";
  return run.str();
}

SavedRun load_run(const std::string& dir, const std::string& flag) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw make_error(flag, ": the path is empty");
  std::error_code ec;
  const auto kind = fs::status(dir, ec).type();
  if (kind != fs::file_type::not_found) {
    if (ec) throw make_error(flag, ": cannot use '", dir, "': ", ec.message());
    if (kind != fs::file_type::directory)
      throw make_error(flag, ": '", dir,
                       "' is not a directory (give a `muzero train --out` directory)");
  }
  const std::string run_path = (fs::path(dir) / "run.toml").string();
  if (fs::symlink_status(run_path, ec).type() == fs::file_type::not_found)
    throw make_error(flag, " '", dir, "': no run.toml (not a muzero train --out)");
  ConfigFile run = ConfigFile::load(run_path, flag);
  SavedRun out;
  long long seed = 0;
  run.root().read("env", out.env, muzero_environment_names());
  // Whatever seed an earlier version wrote.
  run.root().read("seed", seed, 0, std::numeric_limits<long long>::max());
  // The round size and self-play batch the run trained with (each written
  // when it was not 1).
  int per_round = 1, batch = 1;
  run.root().read("episodes_per_round", per_round, 1, 100000);
  run.root().read("selfplay_batch", batch, 1, kMaxSelfPlayBatch);
  run.finish();
  const std::string config_path = (fs::path(dir) / "config.toml").string();
  // An empty config.toml is a run on the built-in configuration; anything
  // else there (a link loop, a directory) is loaded and refused by name.
  const auto config_kind = fs::symlink_status(config_path, ec).type();
  const bool has_config =
      config_kind != fs::file_type::not_found &&
      !(config_kind == fs::file_type::regular && fs::file_size(config_path, ec) == 0);
  out.options = load_trainer_config(config_path, out.env, flag, has_config);
  out.options.seed = static_cast<std::uint64_t>(seed);
  out.options.episodes_per_round = per_round;
  out.options.selfplay_batch = batch;
  out.source = has_config ? config_path : run_path;
  return out;
}

}  // namespace lookahead::muzero
