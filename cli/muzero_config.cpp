// `lookahead muzero`'s configuration: muzero_config.hpp.
#include "muzero_config.hpp"

#include <cstdint>
#include <vector>

#include <lookahead/dynamics/error.hpp>

#include "commands.hpp"
#include "config.hpp"

namespace lookahead::cli {

namespace {

void read_ints(ConfigSection& s, const std::string& key, std::vector<int>& v, int lo, int hi) {
  if (s.has(key)) s.read(key, v, lo, hi);
}

// Reads every key of a MuZero configuration file into options that start
// from muzero::default_trainer_options(env); unknown keys are errors.
// `path` empty: the built-in configuration; `flag` names the file's origin
// in errors about the file itself (a directory, a device).
// `actors`: the self-play processes of this run (the MPI worker ranks, 1
// without mpirun): selfplay.episodes_per_round = 0 (the default) means
// actors x selfplay.batch (one batch per actor and round).
muzero::TrainerOptions read_config(ConfigFile& file, const std::string& env, int actors) {
  muzero::TrainerOptions o = muzero::default_trainer_options(env);
  ConfigSection root = file.root();
  long long seed = static_cast<long long>(o.seed);
  root.read("seed", seed, 0, kMaxRunSeed);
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
  tr.read("shards", o.training.shards, 1, muzero::kMaxTrainingShards);
  tr.read("threads", o.training.threads, 1, muzero::kMaxTrainingShards);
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
  ag.read("simulations", o.agent.puct.simulations, 1, kMaxSimulations);
  ag.read("c1", o.agent.puct.c1, 1e-9, 1e6);
  ag.read("c2", o.agent.puct.c2, 1e-9, 1e12);
  ag.read("dirichlet_alpha", o.agent.puct.dirichlet_alpha, 1e-9, 1e6);
  ag.read("dirichlet_fraction", o.agent.puct.dirichlet_fraction, 0.0, 1.0);
  ag.read("gumbel_simulations", o.agent.gumbel.simulations, 1, kMaxSimulations);
  ag.read("gumbel_considered", o.agent.gumbel.max_considered_actions, 1, 1000);
  ag.read("gumbel_scale", o.agent.gumbel.gumbel_scale, 0.0, 1e6);
  ag.read("naive_depth", o.agent.depth.depth, 1, 30);
  ag.read("naive_epsilon", o.agent.depth.epsilon, 0.0, 1.0);
  std::string precision = nn::to_string(o.search_precision);
  ag.read("search_precision", precision, {"float64", "float32"});
  o.search_precision = nn::parse_precision(precision, "agent.search_precision");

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

  ConfigSection sp = root.section("selfplay");
  sp.read("batch", o.selfplay_batch, 1, muzero::kMaxSelfPlayBatch);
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

  file.finish();
  // The searches back up with the discount the value targets use.
  o.agent.puct.discount = o.agent.gumbel.discount = o.agent.depth.discount = o.replay.discount;
  o.validate();
  return o;
}

}  // namespace

muzero::TrainerOptions load_config(const std::string& path, const std::string& env,
                                   const std::string& flag, bool use_file, int actors) {
  ConfigFile file = use_file ? ConfigFile::load(path, flag) : ConfigFile();
  return read_config(file, env, actors);
}

void check_muzero_config(const std::string& text, const std::string& source,
                         const std::string& env) {
  ConfigFile file = ConfigFile::parse(text, source);
  read_config(file, env, 1);
}

}  // namespace lookahead::cli
