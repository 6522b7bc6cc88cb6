// The trainer's checkpoint: its whole state in one file, checkpoint.bin.
//
// Layout (binary_io.hpp's fields, all little-endian):
//   magic "LKHDMZCK" | u32 version | u64 total length |
//   u64 F | F x (str key, str value): the fingerprint |
//   3 x str: the representation, dynamics and prediction networks (serialize_mlp) |
//   i64 learner steps | 3 x Adam state (vec m, vec v, i64 t, f64 beta1^t, f64 beta2^t) |
//   4 x u64 replay generator state | u64 T | T x trajectory | f64 replay max priority |
//   u64 reanalyse cursor | the summary | i64 next evaluation | u64 R | R x log row |
//   u32 has kept | vec kept weights | vec target-network weights | u64 FNV-1a-64
//   of all before.
// A trajectory: u64 steps n | (n + 1) x vec observation |
//   n x (i64 action, f64 reward, f64 root value, vec policy) |
//   u32 terminated | f64 final value | n x f64 priority.
#include <lookahead/rl/muzero/trainer.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <string_view>
#include <utility>

#include <sys/stat.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/rl/nn/binary_io.hpp>
#include <lookahead/rl/nn/serialization.hpp>

#include "trajectory_io.hpp"

namespace lookahead::muzero {

namespace {

using nn::BinaryReader;
using nn::BinaryWriter;

constexpr char kMagic[8] = {'L', 'K', 'H', 'D', 'M', 'Z', 'C', 'K'};
// 2: replay priorities, their running maximum and the reanalyse counter.
// 3: full reanalyse's cursor (after the replay's maximum priority) and its
// counter (after the reanalyse counter); keep_best's final evaluation and
// where it kept (after the solve fields) and the kept weights (after the
// log). Version 2 files load exactly: they were written before either
// existed, so the counters are 0 and nothing was kept.
// 4: the target network's weights (after the kept weights; empty when
// replay.target_network_interval is 0). Versions 2 and 3 were written
// before it existed: their runs had no target network.
// 5: a stochastic model's afterstate dynamics, afterstate prediction and
// encoder with their Adam states (after the target network; a count of 0
// for a deterministic model). Versions 2 to 4 were written before: their
// runs are deterministic.
constexpr std::uint32_t kCheckpointVersion = 5;
constexpr std::uint32_t kOldestReadableVersion = 2;
constexpr const char* kCheckpointFile = "checkpoint.bin";
// Where the total length sits: after the magic and the version.
constexpr std::size_t kLengthOffset = sizeof kMagic + sizeof(std::uint32_t);
constexpr std::size_t kHeaderBytes = kLengthOffset + sizeof(std::uint64_t);
constexpr std::size_t kChecksumBytes = sizeof(std::uint64_t);
constexpr const char* kWhat = "checkpoint";

void write_adam(BinaryWriter& w, const nn::AdamState& a) {
  w.vec(a.m);
  w.vec(a.v);
  w.i64(a.t);
  w.f64(a.beta1_power);
  w.f64(a.beta2_power);
}

nn::AdamState read_adam(BinaryReader& r) {
  nn::AdamState a;
  a.m = r.vec();
  a.v = r.vec();
  a.t = r.i64();
  a.beta1_power = r.f64();
  a.beta2_power = r.f64();
  return a;
}

// An optional as a u32 flag and the value (0 when absent), fixed size either way.
void write_optional(BinaryWriter& w, const std::optional<std::int64_t>& v) {
  w.u32(v ? 1 : 0);
  w.i64(v.value_or(0));
}

void write_optional(BinaryWriter& w, const std::optional<double>& v) {
  w.u32(v ? 1 : 0);
  w.f64(v.value_or(0.0));
}

std::optional<std::int64_t> read_optional_i64(BinaryReader& r) {
  const bool has = r.u32() != 0;
  const std::int64_t v = r.i64();
  return has ? std::optional<std::int64_t>(v) : std::nullopt;
}

std::optional<double> read_optional_f64(BinaryReader& r) {
  const bool has = r.u32() != 0;
  const double v = r.f64();
  return has ? std::optional<double>(v) : std::nullopt;
}

void write_replay(BinaryWriter& w, const ReplayBuffer& replay) {
  const Rng::State rs = replay.rng().state();
  for (const std::uint64_t s : rs.s) w.u64(s);
  w.u64(replay.num_trajectories());
  for (std::size_t i = 0; i < replay.num_trajectories(); ++i) {
    detail::write_trajectory(w, replay.trajectory(i));
    for (const double p : replay.priorities(i)) w.f64(p);
  }
  w.f64(replay.max_priority());
  w.u64(replay.reanalyse_cursor());
}

// Fills `replay` (empty, of the trainer's shape) with the stored trajectories;
// add() validates each one.
void read_replay(BinaryReader& r, const std::string& path, std::uint32_t version,
                 ReplayBuffer& replay) {
  Rng::State rs{};
  for (std::uint64_t& s : rs.s) s = r.u64();
  const std::size_t n = r.count(8);
  for (std::size_t i = 0; i < n; ++i) {
    Trajectory tr = detail::read_trajectory(r);
    std::vector<double> priorities(tr.steps());
    for (double& p : priorities) p = r.f64();
    replay.add(std::move(tr));
    if (replay.num_trajectories() != i + 1)
      throw make_error(path,
                       ": stored trajectories exceed the replay capacity (damaged checkpoint)");
    replay.set_priorities(i, priorities);
  }
  replay.set_max_priority(r.f64());
  if (version >= 3) {
    const std::uint64_t cursor = r.u64();
    if (cursor > static_cast<std::uint64_t>(replay.num_steps()))
      throw make_error(path, ": reanalyse cursor ", cursor, " beyond the ", replay.num_steps(),
                       " stored steps (damaged checkpoint)");
    replay.set_reanalyse_cursor(static_cast<std::size_t>(cursor));
  }
  Rng rng;
  rng.set_state(rs);
  replay.set_rng(rng);
}

// The counters and results; the solve threshold and message are not stored
// (the one comes from the configuration, the other only from a failed run).
void write_summary(BinaryWriter& w, const TrainerSummary& s) {
  w.i64(static_cast<std::int64_t>(s.status));
  w.i64(s.env_steps);
  w.i64(s.episodes);
  w.i64(s.training_steps);
  w.i64(s.evaluations);
  w.i64(s.reanalysed_targets);
  w.i64(s.reanalysed_searches);
  w.f64(s.wall_seconds);
  w.f64(s.eval_mean_return);
  w.f64(s.best_eval_mean_return);
  write_optional(w, s.env_steps_to_solve);
  write_optional(w, s.episodes_to_solve);
  write_optional(w, s.wall_seconds_to_solve);
  w.f64(s.final_eval_mean_return);
  w.f64(s.final_eval_std_return);
  write_optional(w, s.kept_at_env_steps);
}

void read_summary(BinaryReader& r, const std::string& path, std::uint32_t version,
                  TrainerSummary& s) {
  const std::int64_t status = r.i64();
  if (status < 0 || status > static_cast<std::int64_t>(TrainerStatus::NonFiniteLoss))
    throw make_error(path, ": bad status ", status, " (damaged checkpoint)");
  s.status = static_cast<TrainerStatus>(status);
  s.env_steps = r.i64();
  s.episodes = r.i64();
  s.training_steps = r.i64();
  s.evaluations = r.i64();
  s.reanalysed_targets = r.i64();
  s.reanalysed_searches = version >= 3 ? r.i64() : 0;
  if (s.reanalysed_searches < 0)
    throw make_error(path, ": reanalysed searches ", s.reanalysed_searches,
                     " < 0 (damaged checkpoint)");
  s.wall_seconds = r.f64();
  s.eval_mean_return = r.f64();
  s.best_eval_mean_return = r.f64();
  s.env_steps_to_solve = read_optional_i64(r);
  s.episodes_to_solve = read_optional_i64(r);
  s.wall_seconds_to_solve = read_optional_f64(r);
  if (version >= 3) {
    s.final_eval_mean_return = r.f64();
    s.final_eval_std_return = r.f64();
    s.kept_at_env_steps = read_optional_i64(r);
  }
}

// 13 fields of 8 bytes: what read_log's count checks against.
void write_log(BinaryWriter& w, const std::vector<LogRow>& log) {
  w.u64(log.size());
  for (const LogRow& row : log) {
    w.i64(row.episode);
    w.i64(row.env_steps);
    w.i64(row.training_steps);
    w.f64(row.wall_seconds);
    w.f64(row.episode_return);
    w.i64(row.episode_length);
    w.f64(row.temperature);
    w.f64(row.loss_total);
    w.f64(row.loss_policy);
    w.f64(row.loss_value);
    w.f64(row.loss_reward);
    w.f64(row.eval_mean_return);
    w.f64(row.eval_std_return);
  }
}

std::vector<LogRow> read_log(BinaryReader& r) {
  std::vector<LogRow> log(r.count(13 * 8));
  for (LogRow& row : log) {
    row.episode = r.i64();
    row.env_steps = r.i64();
    row.training_steps = r.i64();
    row.wall_seconds = r.f64();
    row.episode_return = r.f64();
    row.episode_length = r.i64();
    row.temperature = r.f64();
    row.loss_total = r.f64();
    row.loss_policy = r.f64();
    row.loss_value = r.f64();
    row.loss_reward = r.f64();
    row.eval_mean_return = r.f64();
    row.eval_std_return = r.f64();
  }
  return log;
}

// Fingerprint fields written only since a default changed, with what the
// run that lacks them had and how its configuration loads it again.
struct LaterField {
  std::string_view key;
  std::string_view what_loads_it;
};
constexpr LaterField kLaterFields[] = {
    {"agent.min_max_range",
     "the min-max floor: [agent] min_max_range = 0 in its configuration loads it"},
    {"eval.keep_best",
     "the kept network was the default: [eval] keep_best = false in its configuration loads it"},
};

// The stored configuration must match `mine` field by field, in any order.
void check_fingerprint(BinaryReader& r, const std::string& path,
                       const std::vector<std::pair<std::string, std::string>>& mine) {
  const std::size_t n = r.count(16);  // two string lengths at least
  std::vector<std::pair<std::string, std::string>> theirs;
  for (std::size_t i = 0; i < n; ++i) {
    std::string k = r.str();
    std::string v = r.str();
    theirs.emplace_back(std::move(k), std::move(v));
  }
  for (const auto& [k, v] : mine) {
    const auto it =
        std::find_if(theirs.begin(), theirs.end(), [&](const auto& kv) { return kv.first == k; });
    if (it == theirs.end()) {
      const auto later = std::find_if(std::begin(kLaterFields), std::end(kLaterFields),
                                      [&](const LaterField& l) { return l.key == k; });
      throw make_error(path, ": written by another configuration ('", k, "' is missing there",
                       later != std::end(kLaterFields) ? "; a run from before " : "",
                       later != std::end(kLaterFields) ? later->what_loads_it : "", ")");
    }
    if (it->second != v)
      throw make_error(path, ": written by another configuration: '", k, "' is ", it->second,
                       " there and ", v, " here");
  }
  for (const auto& [k, v] : theirs)
    if (std::none_of(mine.begin(), mine.end(), [&](const auto& kv) { return kv.first == k; }))
      throw make_error(path, ": written by another configuration: '", k, "' is ", v,
                       " there and not set here");
  if (theirs.size() != mine.size())
    throw make_error(path, ": written by another configuration (", theirs.size(),
                     " fields, expected ", mine.size(), ")");
}

// Magic, version, length and checksum, in that order, so that the error names
// the first thing wrong with a file.
std::uint32_t check_frame(std::string_view bytes, const std::string& path) {
  if (bytes.size() < kHeaderBytes + kChecksumBytes)
    throw make_error(path, ": truncated (", bytes.size(), " bytes; damaged checkpoint)");
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw make_error(path, ": wrong magic (not a lookahead MuZero checkpoint)");
  BinaryReader r(bytes, path, kWhat);
  r.skip(sizeof kMagic);
  const std::uint32_t version = r.u32();
  if (version < kOldestReadableVersion || version > kCheckpointVersion)
    throw make_error(path, ": unsupported checkpoint version ", version, " (this build reads ",
                     kOldestReadableVersion, " to ", kCheckpointVersion,
                     "; written by another lookahead version)");
  const std::uint64_t total = r.u64();
  if (total != bytes.size())
    throw make_error(path, ": truncated or extended (", bytes.size(), " bytes, header says ", total,
                     "; damaged checkpoint)");
  if (!nn::ends_with_checksum(bytes))
    throw make_error(path, ": checksum mismatch (damaged checkpoint)");
  return version;
}

}  // namespace

bool Trainer::has_checkpoint(const std::string& dir) {
  // Anything of that name counts, a dangling or looping link too: loading it
  // is what says what is wrong with it, and never an exception of the file
  // system.
  std::error_code ec;
  return std::filesystem::symlink_status(std::filesystem::path(dir) / kCheckpointFile, ec).type() !=
         std::filesystem::file_type::not_found;
}

void Trainer::save_checkpoint(const std::string& dir) const {
  BinaryWriter w;
  w.raw({kMagic, sizeof kMagic});
  w.u32(kCheckpointVersion);
  w.u64(0);  // the total length, known at the end
  const auto fields = fingerprint();
  w.u64(fields.size());
  for (const auto& [k, v] : fields) {
    w.str(k);
    w.str(v);
  }
  w.str(nn::serialize_mlp(networks_.representation()));
  w.str(nn::serialize_mlp(networks_.dynamics_net()));
  w.str(nn::serialize_mlp(networks_.prediction()));
  const LearnerState ls = learner_.state();
  w.i64(ls.steps);
  write_adam(w, ls.representation);
  write_adam(w, ls.dynamics);
  write_adam(w, ls.prediction);
  write_replay(w, replay_);
  write_summary(w, summary_);
  w.i64(next_eval_at_);
  write_log(w, log_);
  w.u32(kept_parameters_.size() > 0 ? 1 : 0);
  w.vec(kept_parameters_);
  // The copy exactly when one was taken (a training step ran); empty otherwise.
  w.vec(target_networks_ && summary_.training_steps > 0 ? target_networks_->all_parameters()
                                                        : Vec());
  // Version 5: a stochastic model's afterstate and encoder networks, each
  // with its optimiser state (none for a deterministic one).
  const std::vector<const nn::Mlp*> parts = std::as_const(networks_).parts();
  w.u32(static_cast<std::uint32_t>(parts.size() - MuZeroNetworks::kCoreParts));
  for (std::size_t i = MuZeroNetworks::kCoreParts; i < parts.size(); ++i) {
    w.str(nn::serialize_mlp(*parts[i]));
    write_adam(w, ls.chance[i - MuZeroNetworks::kCoreParts]);
  }
  w.set_u64_at(kLengthOffset, w.size() + kChecksumBytes);
  w.append_checksum();
  // The checkpoint and its log replace their predecessors together, or
  // neither does (a full disk is an Error naming the reason).
  OutputSet out;
  const auto checkpoint =
      out.add("checkpoint", (std::filesystem::path(dir) / kCheckpointFile).string());
  const auto log = out.add("checkpoint log", (std::filesystem::path(dir) / "log.csv").string());
  out.set(checkpoint, w.bytes());
  out.set(log, to_csv(log_table(log_)));
  if (options_.diagnostics_interval > 0) {
    const auto diagnostics = out.add("checkpoint diagnostics",
                                     (std::filesystem::path(dir) / "diagnostics.csv").string());
    out.set(diagnostics, to_csv(diagnostics_table(diagnostics_)));
  }
  out.commit();
}

void Trainer::load_checkpoint(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / kCheckpointFile).string();
  // Examined before reading: a loop of links or a device is an Error naming
  // the file, never an exception of the file system or a read without end.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) throw make_error("no checkpoint at '", path, "'");
    throw make_error("cannot read the checkpoint '", path, "': ", std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode))
    throw make_error("'", path, "' is not a regular file (not a checkpoint)");
  const std::string bytes = read_text_file(path);
  const std::uint32_t version = check_frame(bytes, path);
  BinaryReader r(std::string_view(bytes).substr(0, bytes.size() - kChecksumBytes), path, kWhat);
  r.skip(kHeaderBytes);
  // The budget is not part of the configuration: a resumed run may go further.
  check_fingerprint(r, path, fingerprint());

  // Read everything into temporaries first: a failure leaves this trainer unchanged.
  const nn::Mlp h = nn::deserialize_mlp(r.str(), path + " (representation)");
  const nn::Mlp g = nn::deserialize_mlp(r.str(), path + " (dynamics)");
  const nn::Mlp f = nn::deserialize_mlp(r.str(), path + " (prediction)");
  if (!(h.spec() == networks_.representation().spec()) ||
      !(g.spec() == networks_.dynamics_net().spec()) ||
      !(f.spec() == networks_.prediction().spec()))
    throw make_error(path, ": network architecture differs from the configuration");
  LearnerState ls;
  ls.steps = r.i64();
  ls.representation = read_adam(r);
  ls.dynamics = read_adam(r);
  ls.prediction = read_adam(r);
  ReplayBuffer replay(networks_.observation_size() / options_.replay.stack_frames,
                      networks_.num_actions(), options_.replay, 0);
  read_replay(r, path, version, replay);
  TrainerSummary s = summary_;
  read_summary(r, path, version, s);
  const std::int64_t next_eval = r.i64();
  std::vector<LogRow> log = read_log(r);
  Vec kept;
  if (version >= 3) {
    const bool has_kept = r.u32() != 0;
    kept = r.vec();
    if (has_kept != (kept.size() > 0) ||
        (has_kept && kept.size() != networks_.all_parameters().size()))
      throw make_error(path, ": kept weights of ", kept.size(), " numbers for a network of ",
                       networks_.all_parameters().size(), " (damaged checkpoint)");
    if (has_kept != s.kept_at_env_steps.has_value())
      throw make_error(path, ": kept weights and their env steps disagree (damaged checkpoint)");
  }
  Vec target;
  if (version >= 4) {
    target = r.vec();
    const bool expected = options_.target_network_interval > 0 && s.training_steps > 0;
    if (expected != (target.size() > 0) ||
        (expected && target.size() != networks_.all_parameters().size()))
      throw make_error(path, ": target network of ", target.size(), " numbers for ",
                       expected
                           ? "a network of " + std::to_string(networks_.all_parameters().size())
                           : std::string("a run without one yet"),
                       " (damaged checkpoint)");
  }
  std::vector<nn::Mlp> chance;
  const std::size_t expected_chance = networks_.parts().size() - MuZeroNetworks::kCoreParts;
  if (version >= 5) {
    const std::uint32_t n = r.u32();
    if (n != expected_chance)
      throw make_error(path, ": ", n, " afterstate and encoder networks for a configuration with ",
                       expected_chance, " (damaged checkpoint)");
    const std::vector<nn::Mlp*> mine = networks_.parts();
    for (std::uint32_t i = 0; i < n; ++i) {
      chance.push_back(nn::deserialize_mlp(
          r.str(), path + " (" + MuZeroNetworks::part_name(MuZeroNetworks::kCoreParts + i) + ")"));
      if (!(chance.back().spec() == mine[MuZeroNetworks::kCoreParts + i]->spec()))
        throw make_error(path, ": network architecture differs from the configuration");
      ls.chance.push_back(read_adam(r));
    }
  } else if (expected_chance > 0) {
    // A stochastic configuration's fingerprint has fields no older file has,
    // so this is a damaged file rather than an old one.
    throw make_error(path, ": checkpoint version ", version,
                     " has no afterstate or encoder networks (damaged checkpoint)");
  }
  if (!r.at_end()) throw make_error(path, ": trailing bytes (damaged checkpoint)");
  if (ls.steps != s.training_steps)
    throw make_error(path, ": optimiser steps ", ls.steps, " != training steps ", s.training_steps,
                     " (damaged checkpoint)");

  learner_.set_state(ls);  // checks the moment sizes first
  networks_.representation().set_parameters(h.parameters());
  networks_.dynamics_net().set_parameters(g.parameters());
  networks_.prediction().set_parameters(f.parameters());
  const std::vector<nn::Mlp*> parts = networks_.parts();
  for (std::size_t i = 0; i < chance.size(); ++i)
    parts[MuZeroNetworks::kCoreParts + i]->set_parameters(chance[i].parameters());
  replay_ = std::move(replay);
  summary_ = s;
  next_eval_at_ = next_eval;
  log_ = std::move(log);
  kept_parameters_ = std::move(kept);
  if (target.size() > 0) target_networks_->set_all_parameters(target);
}

}  // namespace lookahead::muzero
