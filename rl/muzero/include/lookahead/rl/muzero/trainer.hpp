#pragma once
/// \file
/// The MuZero learning loop on any discrete-action Environment: self-play
/// episodes by the Agent, whole trajectories into the ReplayBuffer, training
/// steps interleaved at a set ratio of training steps to environment steps,
/// periodic greedy evaluation, a CSV log, progress callbacks and atomic
/// checkpoints from which a run resumes exactly.
///
/// After each training step with prioritised replay (replay.priority_alpha >
/// 0) the sampled positions' priorities become |v_0 - z_0| (+ epsilon) from
/// the learner's per-sample value errors.
///
/// Determinism: episode i is reset with a seed derived from (seed, i) and the
/// agent is reseeded per episode, the replay buffer's generator and
/// priorities are part of the checkpoint, reanalyse takes the first samples of
/// each batch (no generator), and training happens only between rounds of
/// episodes (TrainerOptions::episodes_per_round, 1 by default; a round is
/// played in groups of TrainerOptions::selfplay_batch episodes in lockstep,
/// whose boundaries depend only on the options). So a run that is
/// stopped (at a round boundary) and resumed from its checkpoint produces
/// the same numbers as an uninterrupted run with the same seed; only wall
/// times differ.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/environment.hpp>
#include <lookahead/rl/muzero/agent.hpp>
#include <lookahead/rl/muzero/networks.hpp>
#include <lookahead/rl/muzero/replay_buffer.hpp>
#include <lookahead/rl/muzero/training.hpp>

namespace lookahead::muzero {

struct TrainerOptions {
  /// Architecture; observation_size and num_actions are filled from the
  /// environment (times replay.stack_frames) when left 0. The seed is
  /// derived from `seed` below, whatever it says here.
  MuZeroNetworksOptions networks{.latent_size = 16,
                                 .representation_hidden = {64},
                                 .dynamics_hidden = {64},
                                 .prediction_hidden = {64},
                                 .value_support = 20,
                                 .reward_support = 5};
  /// Prioritised replay at alpha = 0.5 (muzero-general's value): on CartPole-v1
  /// seeds 1-15 it solved 13 within 10,000 env steps against 12 uniformly
  /// (docs/rl.md).
  ReplayOptions replay{.unroll_steps = 5, .td_steps = 50, .discount = 0.997, .priority_alpha = 0.5};
  /// Two shards on two threads: the same learning as one (CartPole-v1 seeds
  /// 1-20: 16 solved within 10,000 env steps either way) at about half the
  /// wall time on two cores (docs/rl.md).
  TrainingOptions training = [] {
    TrainingOptions t;
    t.shards = 2;
    t.threads = 2;
    return t;
  }();
  AgentOptions agent;
  /// Temperature of the self-play moves (evaluation is greedy).
  TemperatureSchedule temperature = TemperatureSchedule::constant(1.0);
  /// Samples per training step (>= 1).
  int batch_size = 128;
  /// Training steps per environment step (> 0): after each episode, training
  /// runs until training_steps >= training_ratio * env_steps.
  double training_ratio = 2.0;
  /// Environment steps stored before the first training step (>= 0).
  std::int64_t warmup_steps = 0;
  /// Reanalyse, in [0, 1] (0: off): in every training step the value targets
  /// of this fraction of the batch (round(fraction * batch_size) samples) are
  /// rebootstrapped from the current network's prediction instead of the
  /// stored search values (reanalyse_value_targets in training.hpp).
  double reanalyse_fraction = 0.0;
  /// Target network for those bootstraps, 0..kMaxTargetNetworkInterval
  /// training steps (0: the current network): the reanalysed value targets
  /// bootstrap from a copy of the weights taken before every training step
  /// whose index (learner steps so far) is a multiple of this interval, as
  /// DQN's and EfficientZero's target networks do. 1 is the current network
  /// exactly. Needs reanalyse_fraction > 0 (an Error otherwise: it would
  /// change nothing). The copy is part of a checkpoint.
  std::int64_t target_network_interval = 0;
  /// Full reanalyse (MuZero Reanalyse), in [0, kMaxReanalyseRate] (0: off):
  /// stored positions searched again with the current network, per
  /// environment step. Before each round's training, the positions due
  /// (floor(rate * env_steps) less those searched so far) are taken in
  /// storage order, oldest first and round again
  /// (ReplayBuffer::next_reanalyse_positions), searched greedily (no root
  /// noise) by the agent's own search, kReanalyseBatch at a time, and their
  /// stored root value and visit policy replaced: the value targets then
  /// bootstrap from fresh root values and the policy targets are fresh
  /// visit distributions. At the last step of a truncated episode, o_T is
  /// searched too and refreshes final_value. The i-th search of a round
  /// (o_T searches counted) is seeded derive_seed(derive_seed(seed, 8, c), 0,
  /// i), c the positions searched before the round.
  double reanalyse_search_rate = 0.0;
  /// Simulations of those searches, 0..kMaxReanalyseSimulations (0: the
  /// agent's own simulations, agent.simulations or agent.gumbel_simulations).
  int reanalyse_simulations = 0;

  /// Budget: the run stops at the first episode boundary where one is reached
  /// (0 turns a limit off; at least one of steps and episodes must be on).
  std::int64_t max_env_steps = 10000;
  std::int64_t max_episodes = 0;
  /// Wall-clock limit in seconds (0: none). Where it stops depends on the
  /// machine, so it breaks the resume guarantee; tests leave it 0.
  double max_wall_seconds = 0.0;

  /// Greedy evaluation every this many environment steps (0: never) over
  /// eval_episodes episodes (>= 1) with the agent's own search.
  std::int64_t eval_interval_steps = 500;
  int eval_episodes = 20;
  /// An evaluation mean at or above this counts as solved. nullopt: the
  /// environment's registered threshold (CartPole-v1 475, CartPole-v0 195,
  /// FrozenLake-v1 0.7, FrozenLake8x8-v1 0.85).
  std::optional<double> solve_threshold;
  /// Stop at the first solved evaluation.
  bool stop_when_solved = false;
  /// Keep the best-evaluated network as the one deployed (eval.keep_best):
  /// at each evaluation whose mean is at least the best so far, the current
  /// weights are kept (Trainer::deployed_parameters); training goes on from
  /// the current ones. When run() returns, the kept network is evaluated once
  /// more on eval_episodes episodes of seeds no periodic evaluation uses
  /// (TrainerSummary::final_eval_mean_return): the score of what a user
  /// deploys, measured on episodes it was not selected on. Off: the last
  /// network is deployed and no final evaluation runs. On by default since
  /// issue 20's session 13 (on CartPole-v1 the kept network holds >= 475 on
  /// 19 of seeds 1-20, the last one on 15): a checkpoint of a run from before
  /// is refused with the hint that `[eval] keep_best = false` loads it.
  bool keep_best = true;

  /// A directory for checkpoints ("" for none): `checkpoint.bin` is rewritten
  /// atomically every checkpoint_interval episodes (>= 1) and at the end.
  std::string checkpoint_dir;
  std::int64_t checkpoint_interval_episodes = 20;
  /// Diagnostics (issue 20): every this many training steps (0: off, the
  /// default; at most kMaxDiagnosticsInterval) the step's DiagnosticsRow is
  /// kept, and with a checkpoint_dir written beside log.csv as
  /// `diagnostics.csv`. Only reads the state: the run's numbers are the same
  /// with any interval. Not part of the checkpoint (nor its fingerprint): a
  /// resumed run's file holds the rows from the resume on.
  std::int64_t diagnostics_interval = 0;
  /// Seeds the networks, the replay buffer, the episodes and the agent.
  std::uint64_t seed = 0;
  /// Self-play episodes per round, 1-100000: a round's episodes are all
  /// played with the weights of the round's start (here, or by actors in
  /// other processes: set_round_player), then stored in episode order and
  /// trained on. The numbers depend on this value, not on who played. 1 is
  /// the serial loop (train after every episode).
  int episodes_per_round = 1;
  /// Self-play episodes played at once, 1-1024 (batched self-play): a round
  /// is cut into groups of this many consecutive episodes (the last group may
  /// be smaller; a round smaller than the batch is one group), and a group's
  /// episodes are played in lockstep on one process, each move one batched
  /// search over the group's live trees (act_batch: one search::BatchedPuct
  /// or BatchedGumbel, one recurrent_inference_batch per simulation). The
  /// episodes keep their own seeds, so the numbers equal those of serial play
  /// but for the batched inferences' rounding (the same as serial at 1, the
  /// default, chosen by measurement on CartPole-v1: docs/rl.md).
  /// Actors in other processes are dealt whole groups (SelfPlayActor::play
  /// cuts its orders the same way), so the numbers depend on this value and
  /// episodes_per_round, not on who played.
  int selfplay_batch = 1;
  /// The arithmetic of the searches' network inferences (self-play and
  /// evaluation; MuZeroNetworks::set_search_precision). Float64 is
  /// bit-identical to the training passes; Float32 is faster (1.2-1.5x per
  /// simulation) and changes the run by rounding.
  nn::Precision search_precision = nn::Precision::Float64;
  /// The size of a round's groups: min(selfplay_batch, episodes_per_round).
  int selfplay_group() const;

  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// The largest TrainerOptions::reanalyse_search_rate and reanalyse_simulations.
inline constexpr double kMaxReanalyseRate = 64.0;
inline constexpr int kMaxReanalyseSimulations = 100000;
/// The largest TrainerOptions::target_network_interval.
inline constexpr std::int64_t kMaxTargetNetworkInterval = 1000000;
/// Positions a full reanalyse searches together (one batched search).
inline constexpr int kReanalyseBatch = 64;

/// The largest TrainerOptions::diagnostics_interval.
inline constexpr std::int64_t kMaxDiagnosticsInterval = 1'000'000'000;

/// The largest TrainerOptions::selfplay_batch.
inline constexpr int kMaxSelfPlayBatch = 1024;

/// FrozenLake's defaults where they differ from TrainerOptions{}: the
/// discount of the targets and of every search, and the searches' min-max
/// floor (PuctOptions::min_max_range).
inline constexpr double kFrozenLakeDiscount = 0.97;
inline constexpr double kFrozenLakeMinMaxRange = 0.1;

/// The default configuration for an environment of the registry by its
/// registry name ("cartpole", "cartpole-v0", "frozenlake", "frozenlake8x8"):
/// TrainerOptions{} (tuned on CartPole-v1), on the lakes with
/// kFrozenLakeDiscount and kFrozenLakeMinMaxRange, with the evaluation
/// threshold left to the environment. Error for another name.
TrainerOptions default_trainer_options(const std::string& env_name);

/// The registered solve threshold of an environment id (see TrainerOptions).
/// Error for an id without one.
double default_solve_threshold(const std::string& env_id);

/// Why a run stopped.
enum class TrainerStatus {
  Running,        ///< not stopped yet
  EnvStepLimit,   ///< max_env_steps reached
  EpisodeLimit,   ///< max_episodes reached
  WallTimeLimit,  ///< max_wall_seconds reached
  Solved,         ///< an evaluation reached the threshold (stop_when_solved)
  NonFiniteLoss   ///< a training loss or gradient was NaN/inf: the update was skipped and the
                  ///< run stopped; the checkpoint on disk is the last good one
};
/// "running", "env_step_limit", "episode_limit", "wall_time_limit", "solved", "non_finite_loss".
std::string trainer_status_name(TrainerStatus status);

/// One row of the log: one self-play episode, with the mean losses of the
/// training steps after it and the evaluation if one ran.
struct LogRow {
  std::int64_t episode = 0;  ///< 1-based
  std::int64_t env_steps = 0;
  std::int64_t training_steps = 0;
  double wall_seconds = 0.0;
  double episode_return = 0.0;
  std::int64_t episode_length = 0;
  double temperature = 0.0;
  double loss_total = 0.0;  ///< NaN if no training step followed the episode
  double loss_policy = 0.0;
  double loss_value = 0.0;
  double loss_reward = 0.0;
  double eval_mean_return = 0.0;  ///< NaN if no evaluation ran after the episode
  double eval_std_return = 0.0;
};
/// The log as a CSV table (column names as the LogRow fields).
CsvTable log_table(const std::vector<LogRow>& rows);

/// One training step seen from inside (TrainerOptions::diagnostics_interval).
struct DiagnosticsRow {
  std::int64_t training_step = 0;  ///< 1-based: the step just applied
  std::int64_t env_steps = 0;
  std::int64_t episode = 0;    ///< episodes stored when the step ran
  double learning_rate = 0.0;  ///< the rate the step used
  double loss_total = 0.0;     ///< the step's loss (importance-weighted with priorities)
  double loss_policy = 0.0;
  double loss_value = 0.0;
  double loss_reward = 0.0;
  /// Stochastic networks (0 otherwise): the afterstate value, outcome
  /// cross-entropy and commitment terms (LossParts).
  double loss_afterstate_value = 0.0;
  double loss_chance = 0.0;
  double loss_commitment = 0.0;
  /// Stochastic networks: exp of the entropy of the batch's code histogram,
  /// the number of outcomes the encoder effectively uses (1: it has
  /// collapsed to one code); NaN otherwise.
  double code_perplexity = 0.0;
  double gradient_norm = 0.0;  ///< before clipping
  /// |decoded v_0 - z_0| over the batch (the prediction against its n-step
  /// target; what priorities are set from): mean and largest.
  double value_error_mean = 0.0;
  double value_error_max = 0.0;
  /// |stored search root value at t - z_0| over the batch, mean: how far
  /// the value the search found when the move was played is from the target.
  double root_error_mean = 0.0;
  /// Mean of the batch's n-step targets z_0 and of its stored root values.
  double target_mean = 0.0;
  double root_value_mean = 0.0;
  /// Smallest importance weight of the batch (1 when uniform).
  double weight_min = 0.0;
  /// Every stored step's priority: smallest, quartiles, median, largest,
  /// and the share of the sampling mass on the top 10% of steps (0.1 when
  /// all priorities are equal or replay is uniform).
  double priority_min = 0.0;
  double priority_q1 = 0.0;
  double priority_median = 0.0;
  double priority_q3 = 0.0;
  double priority_max = 0.0;
  double priority_top10_mass = 0.0;
  /// Mean entropy (nats) of the root visit distributions of the newest
  /// stored episode (the most recent searches), and their mean largest share.
  double visit_entropy = 0.0;
  double visit_max_share = 0.0;
};
/// The diagnostics as a CSV table (column names as the DiagnosticsRow fields).
CsvTable diagnostics_table(const std::vector<DiagnosticsRow>& rows);

/// Counters and results of a run so far.
struct TrainerSummary {
  TrainerStatus status = TrainerStatus::Running;
  std::int64_t env_steps = 0;
  std::int64_t episodes = 0;
  std::int64_t training_steps = 0;
  std::int64_t evaluations = 0;
  /// Value targets recomputed by reanalyse so far.
  std::int64_t reanalysed_targets = 0;
  /// Stored positions searched again by full reanalyse so far (the o_T of
  /// truncated episodes not counted).
  std::int64_t reanalysed_searches = 0;
  /// Wall time of the training so far, across resumed sessions.
  double wall_seconds = 0.0;
  /// The last evaluation's mean return (NaN before the first).
  double eval_mean_return = 0.0;
  double best_eval_mean_return = 0.0;
  double solve_threshold = 0.0;
  /// keep_best: the kept network's final evaluation (NaN otherwise, or
  /// before any evaluation) and the env steps at which it was kept.
  double final_eval_mean_return = 0.0;
  double final_eval_std_return = 0.0;
  std::optional<std::int64_t> kept_at_env_steps;
  /// The first solved evaluation, if any.
  std::optional<std::int64_t> env_steps_to_solve;
  std::optional<std::int64_t> episodes_to_solve;
  std::optional<double> wall_seconds_to_solve;
  /// Describes the NonFiniteLoss stop (empty otherwise).
  std::string message;
};

/// One entry of a run's summary as the program's --json and the Python
/// package report it: an integer, a number (not finite before the first
/// evaluation: the writer decides how to show it), a text, or nothing (an
/// optional field that is unset).
struct SummaryEntry {
  std::string key;
  std::variant<std::monostate, std::int64_t, double, std::string> value;
};
/// The summary's entries, in a fixed order: status, counters, wall time,
/// evaluations (last, best, keep_best's final and where it kept), the solve
/// threshold and first solve, and the message ("" unless non_finite_loss).
std::vector<SummaryEntry> summary_entries(const TrainerSummary& summary);

/// Greedy evaluation of a fixed network.
struct EvaluationResult {
  std::vector<double> returns;
  std::vector<std::int64_t> lengths;
  double mean_return = 0.0;
  double std_return = 0.0;
};
/// `episodes` (>= 1) greedy episodes (temperature 0) acting by `agent`
/// from `prototype`'s clones, episode j reset with a seed derived from (seed,
/// j); `stack_frames` observations form the network input.
EvaluationResult evaluate(MuZeroNetworks& networks, const Environment& prototype,
                          const AgentOptions& agent, int episodes, int stack_frames,
                          std::uint64_t seed);

/// What the progress callback sees after every episode.
struct TrainerProgress {
  const TrainerSummary& summary;
  const LogRow& row;
  const TrainerOptions& options;
};
using ProgressCallback = std::function<void(const TrainerProgress&)>;

/// One episode of a round: its index in the run (which seeds its reset and
/// its agent) and the temperature of its moves.
struct EpisodeOrder {
  std::int64_t index = 0;
  double temperature = 1.0;
};

/// Plays a round's episodes with the network weights `parameters`
/// (MuZeroNetworks::all_parameters) and returns one trajectory per order, in
/// order: exactly what SelfPlayActor::play returns for them.
using RoundPlayer = std::function<std::vector<Trajectory>(const Vec& parameters,
                                                          const std::vector<EpisodeOrder>& orders)>;

/// The learning loop. Holds its own clone of the environment.
class Trainer {
 public:
  /// Error if the options are invalid or the environment is not discrete.
  Trainer(const Environment& environment, TrainerOptions options);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  void set_progress(ProgressCallback callback) { progress_ = std::move(callback); }
  /// Who plays each round's episodes (default: this trainer, one after the
  /// other). The player must return what SelfPlayActor would: the run's
  /// numbers stay the same whoever plays.
  void set_round_player(RoundPlayer player) { round_player_ = std::move(player); }
  /// Runs until a budget is reached, the run is solved (if asked) or a loss is
  /// not finite; may be called again after raising the budget.
  TrainerSummary run();

  /// Writes the whole state to `dir`/checkpoint.bin (creating `dir`)
  /// atomically: a failed write leaves the previous file intact.
  void save_checkpoint(const std::string& dir) const;
  /// Restores a state written by save_checkpoint. Error naming the file when
  /// it is missing, damaged (truncated, bad magic or version, checksum
  /// mismatch) or written with another configuration (naming the first field
  /// that differs). The budget fields may differ: a resumed run can go on.
  void load_checkpoint(const std::string& dir);
  /// Whether `dir` holds a checkpoint file.
  static bool has_checkpoint(const std::string& dir);

  const TrainerOptions& options() const { return options_; }
  /// Replaces the budget (max_env_steps, max_episodes, max_wall_seconds)
  /// only; Error if it is invalid.
  void set_budget(std::int64_t max_env_steps, std::int64_t max_episodes, double max_wall_seconds);
  const TrainerSummary& summary() const { return summary_; }
  /// The weights a user of the run gets (MuZeroNetworks::all_parameters
  /// layout): with keep_best those of the best evaluation so far (the
  /// current ones before any), otherwise the current ones. `muzero eval`
  /// and a loaded run act with these.
  Vec deployed_parameters() const;
  const std::vector<LogRow>& log() const { return log_; }
  /// The diagnostics rows of this session (TrainerOptions::diagnostics_interval).
  const std::vector<DiagnosticsRow>& diagnostics() const { return diagnostics_; }
  MuZeroNetworks& networks() { return networks_; }
  const MuZeroNetworks& networks() const { return networks_; }
  const ReplayBuffer& replay() const { return replay_; }
  const Environment& environment() const { return *env_; }
  /// The configuration as "key = value" lines: what a checkpoint must match.
  std::vector<std::pair<std::string, std::string>> fingerprint() const;

 private:
  void train_until_ratio(LogRow& row);
  void reanalyse_searches();
  void maybe_evaluate(LogRow& row);
  void final_evaluation();
  DiagnosticsRow diagnose(const Batch& batch, const LossParts& parts, double rate) const;

  std::unique_ptr<Environment> env_;
  TrainerOptions options_;
  MuZeroNetworks networks_;
  ReplayBuffer replay_;
  Learner learner_;
  std::vector<Agent> agents_;       // one per episode of a self-play group
  std::vector<Agent> reanalysers_;  // one per position of a full reanalyse batch
  TrainerSummary summary_;
  std::vector<LogRow> log_;
  std::vector<DiagnosticsRow> diagnostics_;
  std::int64_t next_eval_at_ = 0;
  Vec kept_parameters_;  // keep_best: the best evaluation's weights (empty before one)
  // target_network_interval > 0: the network holding the last copy (taken at
  // the first training step, so the initial weights until then).
  std::unique_ptr<MuZeroNetworks> target_networks_;
  ProgressCallback progress_;
  RoundPlayer round_player_;
};

/// Self-play without a learner: plays the episodes a trainer of the same
/// environment and options would play with the same weights, e.g. on another
/// MPI rank. Holds its own networks, agent and environment.
class SelfPlayActor {
 public:
  SelfPlayActor(const Environment& environment, TrainerOptions options);
  ~SelfPlayActor();
  SelfPlayActor(const SelfPlayActor&) = delete;
  SelfPlayActor& operator=(const SelfPlayActor&) = delete;
  /// Plays `orders` in groups of options.selfplay_group() consecutive ones
  /// (a trainer deals an actor whole groups). Error when `parameters` has
  /// the wrong size.
  std::vector<Trajectory> play(const Vec& parameters, const std::vector<EpisodeOrder>& orders);

 private:
  std::unique_ptr<Environment> env_;
  TrainerOptions options_;
  MuZeroNetworks networks_;
  std::vector<Agent> agents_;
};

/// A round's request (weights and orders) and its trajectories as bytes,
/// exact (every double's bits), for sending between processes. Decoding
/// errors say what is malformed.
std::string encode_round(const Vec& parameters, const std::vector<EpisodeOrder>& orders);
void decode_round(const std::string& bytes, Vec& parameters, std::vector<EpisodeOrder>& orders);
std::string encode_trajectories(const std::vector<Trajectory>& trajectories);
std::vector<Trajectory> decode_trajectories(const std::string& bytes);

/// A stable mix of two seeds (the trainer's derived seeds).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index = 0);

}  // namespace lookahead::muzero
