#pragma once
/// \file
/// FrozenLake-v1 with Gymnasium's exact semantics: maps, slipperiness with a
/// success rate, reward schedule, absorbing holes and goal, the transition
/// table P, and replay from recorded uniform draws.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/random.hpp>

namespace lookahead {

/// Actions as Gymnasium numbers them.
enum FrozenLakeAction : int { kLeft = 0, kDown = 1, kRight = 2, kUp = 3 };

/// One entry of P[s][a]: (prob, next_state, reward, terminated).
struct FrozenLakeTransition {
  double prob = 0.0;
  int next_state = 0;
  double reward = 0.0;
  bool terminated = false;
};

/// A rectangular grid of S (start), F (frozen), H (hole), G (goal) cells;
/// state = row * cols + col, top row first.
class FrozenLakeMap {
 public:
  /// The most rows, and the most columns, of a map (so at most 65536 states):
  /// far beyond the lakes anyone trains on, and small enough that a P table,
  /// a tabular agent or an exact evaluation always fits in memory.
  static constexpr int kMaxSide = 256;
  /// The largest map file from_file reads (a kMaxSide map is about 66 KB).
  static constexpr std::size_t kMaxFileBytes = std::size_t{4} << 20;

  /// Rows separated by '\n' (a final '\n' is allowed, and so is "\r\n"). Validated:
  /// non-empty, rectangular, at most kMaxSide rows and columns, exactly one S,
  /// at least one G, only S/F/H/G. Throws Error naming the problem; rows and
  /// columns in messages count from 0.
  static FrozenLakeMap from_text(const std::string& text);
  /// Reads a map file (at most kMaxFileBytes; not a directory) and parses it
  /// with from_text; every Error names the path.
  static FrozenLakeMap from_file(const std::string& path);
  /// Gymnasium's MAPS["4x4"] or MAPS["8x8"].
  static FrozenLakeMap named(const std::string& name);
  /// S at the top left, G at the bottom right, each other cell frozen with
  /// probability p, redrawn until a path from S to G exists (our own seeded
  /// generator, so maps differ from Gymnasium's for the same seed). Throws Error
  /// for size outside [2, kMaxSide], p outside [0, 1], or when 10000 draws give
  /// no path (p too low).
  static FrozenLakeMap random(int size, double p, std::uint64_t seed);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int num_states() const { return rows_ * cols_; }
  char at(int row, int col) const { return (*cells_)[static_cast<std::size_t>(row * cols_ + col)]; }
  char at_state(int s) const { return (*cells_)[static_cast<std::size_t>(s)]; }
  int start_state() const { return start_; }
  bool is_terminal(int s) const;  ///< H or G
  std::vector<std::string> lines() const;
  /// The map as text, one row per line, '\n' after every row.
  std::string text() const;
  /// True when G can be reached from S through non-hole cells.
  bool has_path() const;

 private:
  FrozenLakeMap() = default;
  int rows_ = 0;
  int cols_ = 0;
  int start_ = 0;
  // Immutable once built and shared by copies: an environment clone (one per
  // node of a tree search) does not copy the grid.
  std::shared_ptr<const std::string> cells_ = std::make_shared<const std::string>();
};

struct FrozenLakeOptions {
  bool slippery = true;             ///< Gymnasium's default is_slippery=True
  double success_rate = 1.0 / 3.0;  ///< probability of the intended direction when slippery
  /// Rewards for entering (goal, hole, frozen); Gymnasium's default (1, 0, 0).
  std::array<double, 3> reward_schedule{1.0, 0.0, 0.0};
  /// Throws Error naming the bad field (success_rate outside [0, 1], non-finite rewards).
  void validate() const;
};

/// FrozenLake-v1 without a time limit (wrap it in TimeLimit: 100 steps for
/// FrozenLake-v1, 200 for FrozenLake8x8-v1). Observation: a one-element vector
/// holding the state index.
class FrozenLakeEnv final : public Environment {
 public:
  /// `id` is what name() reports: "FrozenLake-v1" or "FrozenLake8x8-v1".
  explicit FrozenLakeEnv(FrozenLakeMap map, FrozenLakeOptions options = {},
                         std::string id = "FrozenLake-v1");

  Vec reset(std::uint64_t seed) override;
  Step step(const Vec& action) override;
  ActionSpace action_space() const override { return ActionSpace::discrete(4); }
  int observation_dim() const override { return 1; }
  Vec observation() const override;
  Vec state() const override;
  /// Vec{s} with s an integer in [0, num_states). Moves the agent only: it does
  /// not stand in for reset() and leaves elapsed_steps() alone.
  void set_state(const Vec& state) override;
  std::unique_ptr<Environment> clone() const override;
  std::string name() const override { return id_; }
  int elapsed_steps() const override { return elapsed_; }

  /// One step that uses `uniform` in [0, 1) instead of the generator's draw:
  /// transition i = first index with cumsum(probs)[i] > uniform (strict), as
  /// Gymnasium's categorical_sample picks it. For replaying recorded draws.
  /// Like step(), requires reset() first; throws Error for an action outside
  /// 0..3 or a uniform outside [0, 1).
  Step step_with_uniform(int action, double uniform);
  /// Makes the next steps use these draws, in order, instead of the
  /// generator's (a recorded slippery trajectory replays through plain
  /// step(), so wrappers such as TimeLimit still apply). reset() clears them.
  void queue_uniforms(std::vector<double> uniforms);
  /// info["prob"] of the last reset (1) or step.
  double last_prob() const { return last_prob_; }
  /// The uniform draw the last reset or step consumed.
  double last_uniform() const { return last_uniform_; }

  int num_states() const { return map_.num_states(); }
  int num_actions() const { return 4; }
  int current_state() const { return state_; }
  /// P[s][a] in Gymnasium's list order (slippery: directions (a-1)%4, a, (a+1)%4;
  /// duplicates not merged; holes and goal: one self-loop (1, s, 0, true)).
  /// Throws Error for s or a out of range.
  const std::vector<FrozenLakeTransition>& transitions(int s, int a) const;
  const FrozenLakeMap& map() const { return map_; }
  const FrozenLakeOptions& options() const { return options_; }

 private:
  FrozenLakeMap map_;
  FrozenLakeOptions options_;
  std::string id_;
  // Index s * 4 + a. Immutable after construction and shared between clones,
  // so clone() (called at every node of a tree search) does not copy the table.
  std::shared_ptr<const std::vector<std::vector<FrozenLakeTransition>>> P_;
  Rng rng_;
  int state_ = 0;
  int elapsed_ = 0;
  bool was_reset_ = false;
  double last_prob_ = 1.0;
  double last_uniform_ = 0.0;
  std::vector<double> queued_uniforms_;  // consumed front to back
  std::size_t next_queued_ = 0;
};

}  // namespace lookahead
