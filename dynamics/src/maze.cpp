#include <lookahead/dynamics/maze.hpp>

#include <cmath>
#include <queue>
#include <utility>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

// Figure 8.2 of Sutton & Barto (2nd ed.).
constexpr const char* kDynaMaze =
    ".......#G\n"
    "..#....#.\n"
    "S.#....#.\n"
    "..#......\n"
    ".....#...\n"
    ".........\n";

// Example 8.2 (Figure 8.4): the wall across row 3 is open at the right end,
// then at the left end.
constexpr const char* kBlockingBefore =
    "........G\n"
    ".........\n"
    ".........\n"
    "########.\n"
    ".........\n"
    "...S.....\n";
constexpr const char* kBlockingAfter =
    "........G\n"
    ".........\n"
    ".........\n"
    ".########\n"
    ".........\n"
    "...S.....\n";
// Example 8.3 (Figure 8.5): open at the left end, then at both ends.
constexpr const char* kShortcutAfter =
    "........G\n"
    ".........\n"
    ".........\n"
    ".#######.\n"
    ".........\n"
    "...S.....\n";

}  // namespace

// --------------------------------------------------------------------- GridMaze

GridMaze GridMaze::from_text(const std::string& text) {
  GridMaze m;
  std::vector<std::string> rows;
  std::string line;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '\n') {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (i < text.size() || !line.empty()) rows.push_back(line);
      line.clear();
    } else {
      line += text[i];
    }
  }
  if (rows.empty() || rows[0].empty()) throw make_error("GridMaze: the maze text is empty");
  m.rows_ = static_cast<int>(rows.size());
  m.cols_ = static_cast<int>(rows[0].size());
  int starts = 0;
  int goals = 0;
  for (int r = 0; r < m.rows_; ++r) {
    const std::string& row = rows[static_cast<std::size_t>(r)];
    if (static_cast<int>(row.size()) != m.cols_)
      throw make_error("GridMaze: row ", r, " has ", row.size(), " cells, row 0 has ", m.cols_);
    for (int c = 0; c < m.cols_; ++c) {
      const char ch = row[static_cast<std::size_t>(c)];
      if (ch == 'S') {
        ++starts;
        m.start_ = r * m.cols_ + c;
      } else if (ch == 'G') {
        ++goals;
      } else if (ch != '.' && ch != '#') {
        throw make_error("GridMaze: cell (", r, ", ", c, ") is '", ch,
                         "', expected one of . # S G");
      }
    }
    m.cells_ += row;
  }
  if (starts != 1) throw make_error("GridMaze: ", starts, " start cells (S), expected exactly 1");
  if (goals == 0) throw make_error("GridMaze: no goal cell (G)");
  return m;
}

GridMaze GridMaze::dyna_maze() {
  return from_text(kDynaMaze);
}

GridMaze GridMaze::scaled(int k) const {
  if (k < 1) throw make_error("GridMaze::scaled: k = ", k, " must be >= 1");
  GridMaze m;
  m.rows_ = rows_ * k;
  m.cols_ = cols_ * k;
  m.cells_.assign(static_cast<std::size_t>(m.rows_) * static_cast<std::size_t>(m.cols_), '.');
  for (int r = 0; r < m.rows_; ++r) {
    for (int c = 0; c < m.cols_; ++c) {
      char ch = at(r / k, c / k);
      if (ch == 'S') ch = '.';  // one start cell, set below
      m.cells_[static_cast<std::size_t>(r * m.cols_ + c)] = ch;
    }
  }
  m.start_ = (start_ / cols_) * k * m.cols_ + (start_ % cols_) * k;
  m.cells_[static_cast<std::size_t>(m.start_)] = 'S';
  return m;
}

int GridMaze::move(int s, int action) const {
  const int row = s / cols_;
  const int col = s % cols_;
  int r = row;
  int c = col;
  switch (action) {
    case kMazeLeft:
      c = col - 1;
      break;
    case kMazeDown:
      r = row + 1;
      break;
    case kMazeRight:
      c = col + 1;
      break;
    default:  // kMazeUp
      r = row - 1;
      break;
  }
  if (r < 0 || r >= rows_ || c < 0 || c >= cols_) return s;
  const int next = r * cols_ + c;
  return is_wall(next) ? s : next;
}

std::optional<int> GridMaze::shortest_path() const {
  std::vector<int> dist(cells_.size(), -1);
  std::queue<int> frontier;
  dist[static_cast<std::size_t>(start_)] = 0;
  frontier.push(start_);
  while (!frontier.empty()) {
    const int s = frontier.front();
    frontier.pop();
    if (is_goal(s)) return dist[static_cast<std::size_t>(s)];
    for (int a = 0; a < 4; ++a) {
      const int next = move(s, a);
      if (dist[static_cast<std::size_t>(next)] >= 0) continue;
      dist[static_cast<std::size_t>(next)] = dist[static_cast<std::size_t>(s)] + 1;
      frontier.push(next);
    }
  }
  return std::nullopt;
}

std::string GridMaze::text() const {
  std::string out;
  for (int r = 0; r < rows_; ++r) {
    out += cells_.substr(static_cast<std::size_t>(r * cols_), static_cast<std::size_t>(cols_));
    out += '\n';
  }
  return out;
}

// ------------------------------------------------------------------ GridMazeEnv

GridMazeEnv::GridMazeEnv(GridMaze maze, std::optional<MazeWallChange> change, std::string id)
    : first_(std::make_shared<const GridMaze>(std::move(maze))),
      change_(std::move(change)),
      id_(std::move(id)) {
  if (change_) {
    const GridMaze& a = *first_;
    const GridMaze& b = change_->layout;
    if (change_->at_step < 0)
      throw make_error(id_, ": wall change at_step = ", change_->at_step, " must be >= 0");
    if (a.rows() != b.rows() || a.cols() != b.cols())
      throw make_error(id_, ": the changed layout is ", b.rows(), "x", b.cols(), ", the maze is ",
                       a.rows(), "x", a.cols());
    if (a.start_state() != b.start_state())
      throw make_error(id_, ": the changed layout starts at ", b.start_state(), ", the maze at ",
                       a.start_state());
    for (int s = 0; s < a.num_states(); ++s)
      if (a.is_goal(s) != b.is_goal(s))
        throw make_error(id_, ": the changed layout differs from the maze in goal cell ", s);
    second_ = std::make_shared<const GridMaze>(change_->layout);
  }
  state_ = first_->start_state();
}

const GridMaze& GridMazeEnv::maze() const {
  return change_ && total_steps_ >= change_->at_step ? *second_ : *first_;
}

Vec GridMazeEnv::reset(std::uint64_t /*seed*/) {
  state_ = first_->start_state();
  elapsed_ = 0;
  was_reset_ = true;
  return observation();
}

Step GridMazeEnv::step(const Vec& action) {
  action_space().validate(action, name());
  if (!was_reset_) throw make_error(name(), ": call reset() before step()");
  const GridMaze& m = maze();
  Step out;
  if (m.is_goal(state_)) {
    // Absorbing, as FrozenLake's terminal cells: stepping on adds nothing.
    out.terminated = true;
  } else {
    state_ = m.move(state_, static_cast<int>(action(0)));
    out.terminated = m.is_goal(state_);
    out.reward = out.terminated ? 1.0 : 0.0;
  }
  ++elapsed_;
  ++total_steps_;
  out.observation = observation();
  return out;
}

Vec GridMazeEnv::observation() const {
  Vec obs(1);
  obs(0) = static_cast<double>(state_);
  return obs;
}

void GridMazeEnv::set_state(const Vec& state) {
  if (state.size() != 1)
    throw make_error(name(), ": set_state got ", state.size(), " entries, expected 1");
  const double s = state(0);
  if (!std::isfinite(s) || s != std::floor(s) || s < 0 || s >= num_states())
    throw make_error(name(), ": state ", s, " is not an integer in [0, ", num_states(), ")");
  state_ = static_cast<int>(s);
}

std::unique_ptr<Environment> GridMazeEnv::clone() const {
  return std::make_unique<GridMazeEnv>(*this);
}

std::vector<std::string> maze_names() {
  return {"dyna-maze", "blocking-maze", "shortcut-maze", "dyna-maze-k<k>"};
}

GridMazeEnv make_maze(const std::string& name) {
  if (name == "dyna-maze") return GridMazeEnv(GridMaze::dyna_maze(), std::nullopt, name);
  if (name == "blocking-maze")
    return GridMazeEnv(GridMaze::from_text(kBlockingBefore),
                       MazeWallChange{1000, GridMaze::from_text(kBlockingAfter)}, name);
  if (name == "shortcut-maze")
    return GridMazeEnv(GridMaze::from_text(kBlockingAfter),
                       MazeWallChange{3000, GridMaze::from_text(kShortcutAfter)}, name);
  const std::string prefix = "dyna-maze-k";
  if (name.rfind(prefix, 0) == 0 && name.size() > prefix.size() &&
      name.size() <= prefix.size() + 3) {
    const std::string digits = name.substr(prefix.size());
    bool ok = digits[0] != '0';
    for (const char c : digits) ok = ok && c >= '0' && c <= '9';
    if (ok) {
      const int k = std::stoi(digits);
      if (k > kMaxMazeScale)
        throw make_error("maze '", name, "': k = ", k, " is more than ", kMaxMazeScale, " (", 6 * k,
                         " x ", 9 * k, " cells; the limit keeps a maze within 256 x 256)");
      return GridMazeEnv(GridMaze::dyna_maze().scaled(k), std::nullopt, name);
    }
  }
  const std::string valid = join(maze_names());
  throw make_error("unknown maze '", name, "' (valid: ", valid, ", k in 1..", kMaxMazeScale, ")");
}

}  // namespace lookahead
