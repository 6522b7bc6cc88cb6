#pragma once
/// \file
/// The grid mazes of Sutton & Barto, chapter 8: the 6x9 Dyna maze (Figure
/// 8.2), the blocking and shortcut mazes whose walls change during training
/// (Examples 8.2 and 8.3), and resolution-scaled Dyna mazes (Example 8.4).
/// Deterministic: four moves, a move into a wall or off the grid stays put,
/// reward 1 on entering a goal (which terminates), 0 otherwise.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>

namespace lookahead {

/// Moves, numbered as FrozenLake's actions so tabular agents see one convention.
enum MazeAction : int { kMazeLeft = 0, kMazeDown = 1, kMazeRight = 2, kMazeUp = 3 };

/// A rectangular layout of free cells ('.'), walls ('#'), one start ('S') and
/// one or more goals ('G'); state = row * cols + col, top row first.
class GridMaze {
 public:
  /// Rows separated by '\n' (a final '\n' and "\r\n" are allowed). Validated:
  /// non-empty, rectangular, exactly one S, at least one G, only . # S G.
  /// Throws Error naming the problem (rows and columns count from 0).
  static GridMaze from_text(const std::string& text);
  /// The 6x9 Dyna maze of Figure 8.2 (shortest path 14 steps).
  static GridMaze dyna_maze();
  /// Example 8.4: every cell replaced by a k x k block of the same kind. The
  /// start is the top-left cell of the start block; every cell of a goal block
  /// is a goal (so the k = 1 maze is this one). Throws Error for k < 1.
  GridMaze scaled(int k) const;

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int num_states() const { return rows_ * cols_; }
  int start_state() const { return start_; }
  char at(int row, int col) const { return cells_[static_cast<std::size_t>(row * cols_ + col)]; }
  bool is_wall(int s) const { return cells_[static_cast<std::size_t>(s)] == '#'; }
  bool is_goal(int s) const { return cells_[static_cast<std::size_t>(s)] == 'G'; }
  /// The cell a move from s leads to: s itself when the move hits a wall or
  /// the border. Valid from any cell, walls included. Not range-checked.
  int move(int s, int action) const;
  /// Fewest moves from the start to a goal (breadth-first search), or nullopt
  /// when no goal is reachable.
  std::optional<int> shortest_path() const;
  /// The layout as text, '\n' after every row.
  std::string text() const;

 private:
  GridMaze() = default;
  int rows_ = 0;
  int cols_ = 0;
  int start_ = 0;
  std::string cells_;
};

/// From real step `at_step` on (counted over all episodes since the
/// environment was made), the maze has this layout instead.
struct MazeWallChange {
  int at_step = 1000;  ///< >= 0
  GridMaze layout;     ///< same size, start and goals as the first layout
};

/// A GridMaze as an Environment. Observation: a one-element vector holding
/// the state index. No time limit of its own (wrap it in TimeLimit).
class GridMazeEnv final : public Environment {
 public:
  /// Throws Error when `change` has a different size, start or goals, or a
  /// negative step.
  explicit GridMazeEnv(GridMaze maze, std::optional<MazeWallChange> change = std::nullopt,
                       std::string id = "GridMaze");

  /// The deterministic maze ignores the seed (kept for the interface).
  Vec reset(std::uint64_t seed) override;
  Step step(const Vec& action) override;
  ActionSpace action_space() const override { return ActionSpace::discrete(4); }
  int observation_dim() const override { return 1; }
  Vec observation() const override;
  Vec state() const override { return observation(); }
  /// Vec{s}, s an integer in [0, num_states). Wall cells are accepted: a wall
  /// change can close over the agent, and enumerating every cell
  /// (TabularMdp::from_environment) needs them; from a wall the moves work as
  /// from a free cell. Leaves elapsed_steps() and total_steps() alone.
  void set_state(const Vec& state) override;
  std::unique_ptr<Environment> clone() const override;
  std::string name() const override { return id_; }
  int elapsed_steps() const override { return elapsed_; }

  int num_states() const { return first_->num_states(); }
  int num_actions() const { return 4; }
  int current_state() const { return state_; }
  /// Steps since construction over all episodes: the clock of the wall change.
  std::int64_t total_steps() const { return total_steps_; }
  /// The layout the next step uses.
  const GridMaze& maze() const;
  const std::optional<MazeWallChange>& change() const { return change_; }

 private:
  // Layouts shared between clones: clone() copies no cells.
  std::shared_ptr<const GridMaze> first_;
  std::shared_ptr<const GridMaze> second_;
  std::optional<MazeWallChange> change_;
  std::string id_;
  int state_ = 0;
  int elapsed_ = 0;
  std::int64_t total_steps_ = 0;
  bool was_reset_ = false;
};

/// The largest k of "dyna-maze-k<k>": 168 x 252 cells, within the 256 x 256
/// a FrozenLake map may have.
inline constexpr int kMaxMazeScale = 28;

/// "dyna-maze", "blocking-maze", "shortcut-maze", and "dyna-maze-k<k>"
/// (k in 1..kMaxMazeScale, the Example 8.4 scaling; dyna-maze-k1 is dyna-maze).
std::vector<std::string> maze_names();
/// dyna-maze: Figure 8.2. blocking-maze: Example 8.2 (6x9, start at the
/// bottom, a wall across row 3 open at the right end; after 1000 steps it is
/// open at the left end instead). shortcut-maze: Example 8.3 (open at the left
/// end; after 3000 steps also at the right end). Unknown names, and k beyond
/// kMaxMazeScale, throw Error listing the valid ones.
GridMazeEnv make_maze(const std::string& name);

}  // namespace lookahead
