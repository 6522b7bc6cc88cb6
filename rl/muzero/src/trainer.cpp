#include <lookahead/rl/muzero/trainer.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/interrupt.hpp>

#include <lookahead/rl/muzero/config.hpp>

#include "selfplay.hpp"

namespace lookahead::muzero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Clock = std::chrono::steady_clock;

std::string num(double v) {
  return format_number(v);
}
std::string ints(const std::vector<int>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s + "]";
}

}  // namespace

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  Rng a(seed ^ (0x9e3779b97f4a7c15ULL * (stream + 1)));
  Rng b(a() ^ (0xd1b54a32d192ed03ULL * (index + 1)));
  return b();
}

double default_solve_threshold(const std::string& env_id) {
  if (env_id == "CartPole-v1") return 475.0;
  if (env_id == "CartPole-v0") return 195.0;
  if (env_id == "FrozenLake-v1") return 0.7;
  if (env_id == "FrozenLake8x8-v1") return 0.85;
  throw make_error("no registered solve threshold for '", env_id,
                   "'; set TrainerOptions::solve_threshold");
}

TrainerOptions default_trainer_options(const std::string& env_name) {
  const auto& names = muzero_environment_names();
  if (std::find(names.begin(), names.end(), env_name) == names.end())
    throw make_error("default_trainer_options: unknown environment '", env_name,
                     "' (valid: ", join(names), ")");
  TrainerOptions o;
  if (muzero_environment_spec(env_name).one_hot) {  // the lakes
    // A sparse reward in [0, 1] (docs/rl.md, "MuZero on FrozenLake"): a
    // discount under which a detour costs more than the network's noise, and
    // a min-max floor so that near-equal values do not become a full
    // preference before the first success.
    o.replay.discount = o.agent.puct.discount = o.agent.gumbel.discount = o.agent.depth.discount =
        kFrozenLakeDiscount;
    o.agent.puct.min_max_range = o.agent.gumbel.min_max_range = kFrozenLakeMinMaxRange;
  }
  return o;
}

std::string trainer_status_name(TrainerStatus status) {
  switch (status) {
    case TrainerStatus::Running:
      return "running";
    case TrainerStatus::EnvStepLimit:
      return "env_step_limit";
    case TrainerStatus::EpisodeLimit:
      return "episode_limit";
    case TrainerStatus::WallTimeLimit:
      return "wall_time_limit";
    case TrainerStatus::Solved:
      return "solved";
    case TrainerStatus::NonFiniteLoss:
      return "non_finite_loss";
  }
  return "?";
}

void TrainerOptions::validate() const {
  replay.validate();
  training.validate();
  agent.validate();
  temperature.validate();
  // Only pUCT searches chance nodes (the policy head alone needs none).
  if (networks.chance_outcomes > 0 &&
      (agent.mode == ActingMode::Gumbel || agent.mode == ActingMode::Naive))
    throw make_error("TrainerOptions: network.chance_outcomes = ", networks.chance_outcomes,
                     " (a stochastic model) plans with pUCT's chance nodes; agent.search = '",
                     acting_mode_name(agent.mode),
                     "' plans over deterministic models only (use 'mcts' or 'policy')");
  if (batch_size < 1)
    throw make_error("TrainerOptions: batch_size = ", batch_size, " must be >= 1");
  if (!(training_ratio > 0.0) || !std::isfinite(training_ratio))
    throw make_error("TrainerOptions: training_ratio = ", training_ratio,
                     " must be finite and > 0");
  if (warmup_steps < 0)
    throw make_error("TrainerOptions: warmup_steps = ", warmup_steps, " must be >= 0");
  if (!(reanalyse_fraction >= 0.0 && reanalyse_fraction <= 1.0))
    throw make_error("TrainerOptions: reanalyse_fraction = ", reanalyse_fraction,
                     " must be in [0, 1]");
  if (target_network_interval < 0 || target_network_interval > kMaxTargetNetworkInterval)
    throw make_error("TrainerOptions: target_network_interval = ", target_network_interval,
                     " must be in [0, ", kMaxTargetNetworkInterval, "] (0: the current network)");
  if (target_network_interval > 0 && !(reanalyse_fraction > 0.0))
    throw make_error("TrainerOptions: target_network_interval = ", target_network_interval,
                     " needs reanalyse_fraction > 0 (the target network computes the reanalysed "
                     "value targets; with reanalyse_fraction = 0 it would change nothing)");
  if (!(reanalyse_search_rate >= 0.0 && reanalyse_search_rate <= kMaxReanalyseRate))
    throw make_error("TrainerOptions: reanalyse_search_rate = ", reanalyse_search_rate,
                     " must be in [0, ", kMaxReanalyseRate, "]");
  if (reanalyse_simulations < 0 || reanalyse_simulations > kMaxReanalyseSimulations)
    throw make_error("TrainerOptions: reanalyse_simulations = ", reanalyse_simulations,
                     " must be in [0, ", kMaxReanalyseSimulations, "] (0: the agent's)");
  if (max_env_steps < 0)
    throw make_error("TrainerOptions: max_env_steps = ", max_env_steps, " must be >= 0");
  if (max_episodes < 0)
    throw make_error("TrainerOptions: max_episodes = ", max_episodes, " must be >= 0");
  if (max_env_steps == 0 && max_episodes == 0)
    throw make_error("TrainerOptions: max_env_steps and max_episodes are both 0 (no budget)");
  if (!(max_wall_seconds >= 0.0))
    throw make_error("TrainerOptions: max_wall_seconds = ", max_wall_seconds, " must be >= 0");
  if (eval_interval_steps < 0)
    throw make_error("TrainerOptions: eval_interval_steps = ", eval_interval_steps,
                     " must be >= 0");
  if (eval_episodes < 1)
    throw make_error("TrainerOptions: eval_episodes = ", eval_episodes, " must be >= 1");
  if (solve_threshold && !std::isfinite(*solve_threshold))
    throw make_error("TrainerOptions: solve_threshold = ", *solve_threshold, " must be finite");
  if (episodes_per_round < 1 || episodes_per_round > 100000)
    throw make_error("TrainerOptions: episodes_per_round = ", episodes_per_round,
                     " must be in [1, 100000]");
  if (selfplay_batch < 1 || selfplay_batch > kMaxSelfPlayBatch)
    throw make_error("TrainerOptions: selfplay_batch = ", selfplay_batch, " must be in [1, ",
                     kMaxSelfPlayBatch, "]");
  if (diagnostics_interval < 0 || diagnostics_interval > kMaxDiagnosticsInterval)
    throw make_error("TrainerOptions: diagnostics_interval = ", diagnostics_interval,
                     " must be in [0, ", kMaxDiagnosticsInterval, "] (0: off)");
  if (checkpoint_interval_episodes < 1)
    throw make_error("TrainerOptions: checkpoint_interval_episodes = ",
                     checkpoint_interval_episodes, " must be >= 1");
}

int TrainerOptions::selfplay_group() const {
  return std::max(1, std::min(selfplay_batch, episodes_per_round));
}

CsvTable log_table(const std::vector<LogRow>& rows) {
  CsvTable t;
  t.header = {"episode",     "env_steps",   "training_steps", "wall_seconds", "return",
              "length",      "temperature", "loss_total",     "loss_policy",  "loss_value",
              "loss_reward", "eval_mean",   "eval_std"};
  for (const LogRow& r : rows)
    t.rows.push_back({static_cast<double>(r.episode), static_cast<double>(r.env_steps),
                      static_cast<double>(r.training_steps), r.wall_seconds, r.episode_return,
                      static_cast<double>(r.episode_length), r.temperature, r.loss_total,
                      r.loss_policy, r.loss_value, r.loss_reward, r.eval_mean_return,
                      r.eval_std_return});
  return t;
}

Trainer::Trainer(const Environment& environment, TrainerOptions options)
    : env_(detail::checked_discrete(environment).clone()),
      options_((options.validate(), std::move(options))),
      networks_(detail::resolve_networks(options_, *env_)),
      replay_(networks_.observation_size() / options_.replay.stack_frames, networks_.num_actions(),
              options_.replay, derive_seed(options_.seed, 2)),
      learner_(networks_, options_.training),
      agents_(static_cast<std::size_t>(options_.selfplay_group()), Agent(options_.agent)) {
  if (networks_.observation_size() != env_->observation_dim() * options_.replay.stack_frames)
    throw make_error("TrainerOptions: networks.observation_size = ", networks_.observation_size(),
                     " but ", env_->name(), " observations have ", env_->observation_dim(),
                     " entries x ", options_.replay.stack_frames, " stacked frames");
  if (networks_.num_actions() != env_->action_space().n)
    throw make_error("TrainerOptions: networks.num_actions = ", networks_.num_actions(), " but ",
                     env_->name(), " has ", env_->action_space().n, " actions");
  summary_.solve_threshold =
      options_.solve_threshold ? *options_.solve_threshold : default_solve_threshold(env_->name());
  summary_.eval_mean_return = kNaN;
  summary_.best_eval_mean_return = kNaN;
  summary_.final_eval_mean_return = summary_.final_eval_std_return = kNaN;
  if (options_.reanalyse_search_rate > 0.0) {
    AgentOptions a = options_.agent;
    if (options_.reanalyse_simulations > 0)
      a.puct.simulations = a.gumbel.simulations = options_.reanalyse_simulations;
    reanalysers_.assign(kReanalyseBatch, Agent(a));
  }
  next_eval_at_ = options_.eval_interval_steps;
  networks_.set_search_precision(options_.search_precision);
  if (options_.target_network_interval > 0)
    target_networks_ = std::make_unique<MuZeroNetworks>(networks_);
}

Trainer::~Trainer() = default;

void Trainer::set_budget(std::int64_t max_env_steps, std::int64_t max_episodes,
                         double max_wall_seconds) {
  TrainerOptions o = options_;
  o.max_env_steps = max_env_steps;
  o.max_episodes = max_episodes;
  o.max_wall_seconds = max_wall_seconds;
  o.validate();
  options_ = std::move(o);
}

std::vector<std::pair<std::string, std::string>> Trainer::fingerprint() const {
  const TrainerOptions& o = options_;
  const MuZeroNetworksOptions& n = networks_.options();
  const TrainingOptions& t = o.training;
  const AgentOptions& a = o.agent;
  std::vector<std::pair<std::string, std::string>> f = {
      {"env", env_->name()},
      {"env.observation_dim", std::to_string(env_->observation_dim())},
      {"env.actions", std::to_string(env_->action_space().n)},
      {"seed", std::to_string(o.seed)},
      {"network.observation_size", std::to_string(n.observation_size)},
      {"network.latent_size", std::to_string(n.latent_size)},
      {"network.representation_hidden", ints(n.representation_hidden)},
      {"network.dynamics_hidden", ints(n.dynamics_hidden)},
      {"network.prediction_hidden", ints(n.prediction_hidden)},
      {"network.activation", to_string(n.activation)},
      {"network.layer_norm", n.layer_norm ? "true" : "false"},
      {"network.value_support", std::to_string(n.value_support)},
      {"network.reward_support", std::to_string(n.reward_support)},
      {"network.support_epsilon", num(n.support_epsilon)},
      {"replay.unroll_steps", std::to_string(o.replay.unroll_steps)},
      {"replay.td_steps", std::to_string(o.replay.td_steps)},
      {"replay.discount", num(o.replay.discount)},
      {"replay.stack_frames", std::to_string(o.replay.stack_frames)},
      {"replay.capacity_steps", std::to_string(o.replay.capacity_steps)},
      {"replay.capacity_trajectories", std::to_string(o.replay.capacity_trajectories)},
      {"replay.priority_alpha", num(o.replay.priority_alpha)},
      {"replay.priority_beta", num(o.replay.priority_beta)},
      {"replay.priority_epsilon", num(o.replay.priority_epsilon)},
      {"train.policy_loss_weight", num(t.policy_loss_weight)},
      {"train.value_loss_weight", num(t.value_loss_weight)},
      {"train.reward_loss_weight", num(t.reward_loss_weight)},
      {"train.dynamics_gradient_scale", num(t.dynamics_gradient_scale)},
      {"train.max_gradient_norm", num(t.max_gradient_norm)},
      {"train.learning_rate", num(t.adam.learning_rate)},
      {"train.beta1", num(t.adam.beta1)},
      {"train.beta2", num(t.adam.beta2)},
      {"train.adam_epsilon", num(t.adam.epsilon)},
      {"train.weight_decay", num(t.adam.weight_decay)},
      {"train.schedule",
       t.schedule
           ? std::to_string(static_cast<int>(t.schedule->kind)) + "," + num(t.schedule->base_rate) +
                 "," + std::to_string(t.schedule->warmup_steps) + "," +
                 std::to_string(t.schedule->step_size) + "," + num(t.schedule->gamma) + "," +
                 std::to_string(t.schedule->decay_steps) + "," + num(t.schedule->min_rate)
           : "none"},
      {"train.batch_size", std::to_string(o.batch_size)},
      {"train.training_ratio", num(o.training_ratio)},
      {"train.warmup_steps", std::to_string(o.warmup_steps)},
      {"replay.reanalyse_fraction", num(o.reanalyse_fraction)},
      {"agent.search", acting_mode_name(a.mode)},
      {"agent.simulations", std::to_string(a.puct.simulations)},
      {"agent.discount", num(a.puct.discount)},
      {"agent.c1", num(a.puct.c1)},
      {"agent.c2", num(a.puct.c2)},
      {"agent.dirichlet_alpha", num(a.puct.dirichlet_alpha)},
      {"agent.dirichlet_fraction", num(a.puct.dirichlet_fraction)},
      {"agent.unvisited_value", std::to_string(static_cast<int>(a.puct.unvisited_value))},
      {"agent.max_tree_depth", std::to_string(a.puct.max_tree_depth)},
      {"agent.gumbel_simulations", std::to_string(a.gumbel.simulations)},
      {"agent.gumbel_considered", std::to_string(a.gumbel.max_considered_actions)},
      {"agent.gumbel_discount", num(a.gumbel.discount)},
      {"agent.gumbel_c_visit", num(a.gumbel.c_visit)},
      {"agent.gumbel_c_scale", num(a.gumbel.c_scale)},
      {"agent.gumbel_scale", num(a.gumbel.gumbel_scale)},
      {"agent.gumbel_interior", std::to_string(static_cast<int>(a.gumbel.interior))},
      {"agent.naive_depth", std::to_string(a.depth.depth)},
      {"agent.naive_discount", num(a.depth.discount)},
      {"agent.naive_epsilon", num(a.depth.epsilon)},
      {"temperature.by", schedule_by_name(o.temperature.by)},
      {"temperature.initial", num(o.temperature.initial)},
      {"eval.interval_steps", std::to_string(o.eval_interval_steps)},
      {"eval.episodes", std::to_string(o.eval_episodes)},
      {"eval.solve_threshold", num(summary_.solve_threshold)},
  };
  // Only a value other than the serial loop's, so that checkpoints from
  // before rounds existed still match.
  if (o.episodes_per_round != 1)
    f.emplace_back("selfplay.episodes_per_round", std::to_string(o.episodes_per_round));
  // Likewise only a batched self-play's group size and a sharded step's
  // shard count (what changes the numbers; threads do not).
  if (o.selfplay_group() != 1) f.emplace_back("selfplay.batch", std::to_string(o.selfplay_group()));
  if (o.training.shards != 1) f.emplace_back("train.shards", std::to_string(o.training.shards));
  if (o.search_precision != nn::Precision::Float64)
    f.emplace_back("agent.search_precision", nn::to_string(o.search_precision));
  if (o.keep_best) f.emplace_back("eval.keep_best", "true");
  // Only when on, so that runs from before the term existed still match.
  if (o.training.consistency_loss_weight > 0.0)
    f.emplace_back("train.consistency_loss_weight", num(o.training.consistency_loss_weight));
  if (a.puct.min_max_range > 0.0 || a.gumbel.min_max_range > 0.0) {
    f.emplace_back("agent.min_max_range", num(a.puct.min_max_range));
    f.emplace_back("agent.gumbel_min_max_range", num(a.gumbel.min_max_range));
  }
  if (o.target_network_interval > 0)
    f.emplace_back("replay.target_network_interval", std::to_string(o.target_network_interval));
  if (a.root_value_best) f.emplace_back("agent.root_value", "best");
  if (n.chance_outcomes > 0) {
    f.emplace_back("network.chance_outcomes", std::to_string(n.chance_outcomes));
    f.emplace_back("train.chance_loss_weight", num(t.chance_loss_weight));
    f.emplace_back("train.commitment_loss_weight", num(t.commitment_loss_weight));
  }
  if (o.reanalyse_search_rate > 0.0) {
    f.emplace_back("replay.reanalyse_search_rate", num(o.reanalyse_search_rate));
    f.emplace_back("replay.reanalyse_simulations", std::to_string(o.reanalyse_simulations));
  }
  std::string steps;
  for (const auto& [threshold, value] : o.temperature.steps)
    steps += (steps.empty() ? "" : ";") + std::to_string(threshold) + ":" + num(value);
  f.emplace_back("temperature.steps", steps);
  return f;
}

void Trainer::train_until_ratio(LogRow& row) {
  row.loss_total = row.loss_policy = row.loss_value = row.loss_reward = kNaN;
  if (replay_.num_steps() < options_.warmup_steps || replay_.num_steps() == 0) return;
  const auto target = static_cast<std::int64_t>(
      std::floor(options_.training_ratio * static_cast<double>(summary_.env_steps)));
  double total = 0, policy = 0, value = 0, reward = 0;
  std::int64_t n = 0;
  // Reanalyse the first samples: the batch's draws are independent, so any
  // fixed subset is a random one, and no generator is spent on choosing it.
  const auto reanalysed = static_cast<int>(
      std::lround(options_.reanalyse_fraction * static_cast<double>(options_.batch_size)));
  while (learner_.steps() < target) {
    poll_interrupt();
    Batch batch = replay_.sample(options_.batch_size);
    if (reanalysed > 0) {
      MuZeroNetworks* bootstrap = &networks_;
      if (target_networks_) {
        if (learner_.steps() % options_.target_network_interval == 0)
          target_networks_->set_all_parameters(networks_.all_parameters());
        bootstrap = target_networks_.get();
      }
      summary_.reanalysed_targets +=
          reanalyse_value_targets(batch, replay_, *bootstrap, reanalysed);
    }
    const double rate_used = options_.training.schedule
                                 ? options_.training.schedule->rate(learner_.steps())
                                 : options_.training.adam.learning_rate;
    const LossParts parts = learner_.train_step(batch);
    if (!parts.applied) {
      summary_.status = TrainerStatus::NonFiniteLoss;
      summary_.message =
          make_error("training step ", learner_.steps() + 1, " after ", summary_.env_steps,
                     " env steps: loss ", parts.total, ", gradient norm ", parts.gradient_norm,
                     " (update skipped, training stopped)")
              .what();
      break;
    }
    // Diagnostics read the batch and the priorities it was drawn by, before
    // the update below changes them.
    const bool diagnose_now =
        options_.diagnostics_interval > 0 && learner_.steps() % options_.diagnostics_interval == 0;
    if (diagnose_now) diagnostics_.push_back(diagnose(batch, parts, rate_used));
    if (options_.replay.priority_alpha > 0.0)
      replay_.update_priorities(batch.positions, parts.value_errors);
    total += parts.total;
    policy += parts.policy;
    value += parts.value;
    reward += parts.reward;
    ++n;
  }
  summary_.training_steps = learner_.steps();
  if (n > 0) {
    const double dn = static_cast<double>(n);
    row.loss_total = total / dn;
    row.loss_policy = policy / dn;
    row.loss_value = value / dn;
    row.loss_reward = reward / dn;
  }
}

std::vector<SummaryEntry> summary_entries(const TrainerSummary& s) {
  using Value = decltype(SummaryEntry::value);
  const auto optional = [](const auto& v) { return v ? Value(*v) : Value(std::monostate{}); };
  return {
      {"status", trainer_status_name(s.status)},
      {"env_steps", s.env_steps},
      {"episodes", s.episodes},
      {"training_steps", s.training_steps},
      {"evaluations", s.evaluations},
      {"reanalysed_targets", s.reanalysed_targets},
      {"reanalysed_searches", s.reanalysed_searches},
      {"wall_seconds", s.wall_seconds},
      {"eval_mean_return", s.eval_mean_return},
      {"best_eval_mean_return", s.best_eval_mean_return},
      {"final_eval_mean_return", s.final_eval_mean_return},
      {"final_eval_std_return", s.final_eval_std_return},
      {"kept_at_env_steps", optional(s.kept_at_env_steps)},
      {"solve_threshold", s.solve_threshold},
      {"env_steps_to_solve", optional(s.env_steps_to_solve)},
      {"episodes_to_solve", optional(s.episodes_to_solve)},
      {"wall_seconds_to_solve", optional(s.wall_seconds_to_solve)},
      {"message", s.message},
  };
}

TrainerSummary Trainer::run() {
  const auto start = Clock::now();
  const double wall_before = summary_.wall_seconds;
  const auto update_wall = [&] {
    summary_.wall_seconds =
        wall_before + std::chrono::duration<double>(Clock::now() - start).count();
  };
  summary_.status = TrainerStatus::Running;
  for (;;) {
    poll_interrupt();
    update_wall();
    if (options_.max_env_steps > 0 && summary_.env_steps >= options_.max_env_steps) {
      summary_.status = TrainerStatus::EnvStepLimit;
      break;
    }
    if (options_.max_episodes > 0 && summary_.episodes >= options_.max_episodes) {
      summary_.status = TrainerStatus::EpisodeLimit;
      break;
    }
    if (options_.max_wall_seconds > 0 && summary_.wall_seconds >= options_.max_wall_seconds) {
      summary_.status = TrainerStatus::WallTimeLimit;
      break;
    }
    if (options_.stop_when_solved && summary_.env_steps_to_solve) {
      summary_.status = TrainerStatus::Solved;
      break;
    }
    // A round: its episodes all played with the weights of now.
    std::int64_t round = options_.episodes_per_round;
    if (options_.max_episodes > 0)
      round = std::min(round, options_.max_episodes - summary_.episodes);
    std::vector<EpisodeOrder> orders;
    for (std::int64_t j = 0; j < round; ++j)
      orders.push_back({summary_.episodes + j,
                        options_.temperature.at(summary_.episodes + j, summary_.training_steps)});
    std::vector<Trajectory> played;
    if (round_player_) {
      played = round_player_(networks_.all_parameters(), orders);
      if (played.size() != orders.size())
        throw make_error("Trainer: the round player returned ", played.size(), " trajectories for ",
                         orders.size(), " episodes");
    } else {
      played = detail::play_orders(*env_, networks_, agents_, options_, orders);
    }
    const std::int64_t episodes_before = summary_.episodes;
    for (std::size_t j = 0; j < played.size(); ++j) {
      Trajectory& tr = played[j];
      LogRow row;
      row.temperature = orders[j].temperature;
      for (double r : tr.rewards) row.episode_return += r;
      row.episode_length = static_cast<std::int64_t>(tr.steps());
      summary_.env_steps += row.episode_length;
      ++summary_.episodes;
      replay_.add(std::move(tr));
      const bool last = j + 1 == played.size();
      if (last) {
        reanalyse_searches();
        train_until_ratio(row);
      } else {
        row.loss_total = row.loss_policy = row.loss_value = row.loss_reward = kNaN;
      }
      if (summary_.status == TrainerStatus::NonFiniteLoss) {
        row.episode = summary_.episodes;
        row.env_steps = summary_.env_steps;
        row.training_steps = summary_.training_steps;
        update_wall();
        row.wall_seconds = summary_.wall_seconds;
        row.eval_mean_return = row.eval_std_return = kNaN;
        log_.push_back(row);
        final_evaluation();
        // No checkpoint: the one on disk is the last good state.
        return summary_;
      }
      update_wall();
      if (last)
        maybe_evaluate(row);
      else
        row.eval_mean_return = row.eval_std_return = kNaN;
      update_wall();
      row.episode = summary_.episodes;
      row.env_steps = summary_.env_steps;
      row.training_steps = summary_.training_steps;
      row.wall_seconds = summary_.wall_seconds;
      log_.push_back(row);
      if (progress_) progress_(TrainerProgress{summary_, log_.back(), options_});
    }
    // Checkpoints only at round boundaries, where the state is whole.
    const std::int64_t every = options_.checkpoint_interval_episodes;
    if (!options_.checkpoint_dir.empty() && summary_.episodes / every > episodes_before / every)
      save_checkpoint(options_.checkpoint_dir);
  }
  final_evaluation();
  update_wall();
  if (!options_.checkpoint_dir.empty()) save_checkpoint(options_.checkpoint_dir);
  return summary_;
}

// save_checkpoint, load_checkpoint and has_checkpoint are in checkpoint.cpp;
// evaluation and the kept network in trainer_evaluation.cpp, full reanalyse
// in trainer_reanalyse.cpp, diagnostics in trainer_diagnostics.cpp.

}  // namespace lookahead::muzero
