#include <lookahead/dynamics/frozen_lake.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <queue>
#include <sstream>
#include <utility>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

constexpr int kNumActions = 4;

// Gymnasium's inc(): the cell reached by moving one step in `direction`,
// staying put at the border.
std::pair<int, int> neighbour(int row, int col, int direction, int rows, int cols) {
  switch (direction) {
    case kLeft:
      return {row, std::max(col - 1, 0)};
    case kDown:
      return {std::min(row + 1, rows - 1), col};
    case kRight:
      return {row, std::min(col + 1, cols - 1)};
    default:  // kUp
      return {std::max(row - 1, 0), col};
  }
}

bool is_map_char(char c) {
  return c == 'S' || c == 'F' || c == 'H' || c == 'G';
}

// Printable form of a map character for messages (control bytes would be invisible).
std::string describe_char(char c) {
  std::ostringstream os;
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x20 && u < 0x7f) {
    os << "'" << c << "'";
  } else {
    os << "byte 0x" << std::hex << static_cast<int>(u);
  }
  return os.str();
}

}  // namespace

// ---------------------------------------------------------------- FrozenLakeMap

FrozenLakeMap FrozenLakeMap::from_text(const std::string& text) {
  std::vector<std::string> rows;
  std::size_t begin = 0;
  while (begin < text.size()) {
    if (rows.size() == static_cast<std::size_t>(kMaxSide))
      throw make_error("FrozenLakeMap: more than ", kMaxSide, " rows (the limit is ", kMaxSide,
                       " x ", kMaxSide, ")");
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(begin, end - begin);
    // Tolerate files written with Windows line ends.
    if (!line.empty() && line.back() == '\r') line.pop_back();
    rows.push_back(std::move(line));
    begin = end + 1;
  }
  if (rows.empty() || (rows.size() == 1 && rows[0].empty()))
    throw Error("FrozenLakeMap: the map is empty");
  if (rows[0].empty()) throw Error("FrozenLakeMap: row 0 is empty");

  const std::size_t width = rows[0].size();
  for (std::size_t r = 1; r < rows.size(); ++r)
    if (rows[r].size() != width)
      throw make_error("FrozenLakeMap: the map is not rectangular: row ", r, " has ",
                       rows[r].size(), " cells but row 0 has ", width);
  if (width > static_cast<std::size_t>(kMaxSide))
    throw make_error("FrozenLakeMap: rows of ", width, " cells, more than ", kMaxSide,
                     " (the limit is ", kMaxSide, " x ", kMaxSide, ")");

  FrozenLakeMap map;
  map.rows_ = static_cast<int>(rows.size());
  map.cols_ = static_cast<int>(width);
  std::string cells;
  cells.reserve(rows.size() * width);
  int starts = 0;
  int goals = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < width; ++c) {
      const char ch = rows[r][c];
      if (!is_map_char(ch))
        throw make_error("FrozenLakeMap: invalid character ", describe_char(ch), " at row ", r,
                         ", col ", c, " (allowed: S, F, H, G)");
      if (ch == 'S') {
        ++starts;
        map.start_ = static_cast<int>(cells.size());
      }
      if (ch == 'G') ++goals;
      cells.push_back(ch);
    }
  }
  map.cells_ = std::make_shared<const std::string>(std::move(cells));
  if (starts != 1)
    throw make_error("FrozenLakeMap: the map has ", starts, " start cells 'S', expected exactly 1");
  if (goals == 0) throw Error("FrozenLakeMap: the map has no goal cell 'G'");
  return map;
}

FrozenLakeMap FrozenLakeMap::from_file(const std::string& path) {
  try {
    return from_text(read_text_file(path, kMaxFileBytes));
  } catch (const Error& e) {
    throw make_error("map file '", path, "': ", e.what());
  }
}

FrozenLakeMap FrozenLakeMap::named(const std::string& name) {
  if (name == "4x4") return from_text("SFFF\nFHFH\nFFFH\nHFFG\n");
  if (name == "8x8")
    return from_text(
        "SFFFFFFF\nFFFFFFFF\nFFFHFFFF\nFFFFFHFF\nFFFHFFFF\nFHHFFFHF\nFHFFHFHF\nFFFHFFFG\n");
  throw make_error("FrozenLakeMap: unknown map name '", name, "' (valid names: 4x4, 8x8)");
}

FrozenLakeMap FrozenLakeMap::random(int size, double p, std::uint64_t seed) {
  if (size < 2 || size > kMaxSide)
    throw make_error("FrozenLakeMap::random: size = ", size, " must be in [2, ", kMaxSide, "]");
  if (!(p >= 0.0 && p <= 1.0))
    throw make_error("FrozenLakeMap::random: p = ", p, " must be in [0, 1]");

  constexpr int kMaxAttempts = 10000;
  // With p = 0 every cell but S and G is a hole and S, G are never adjacent, so
  // no attempt can succeed: fail at once instead of drawing 10000 boards.
  const int attempts = p == 0.0 ? 0 : kMaxAttempts;

  Rng rng(seed);
  FrozenLakeMap map;
  map.rows_ = size;
  map.cols_ = size;
  map.start_ = 0;
  const std::size_t n = static_cast<std::size_t>(size) * static_cast<std::size_t>(size);
  std::string cells(n, 'F');
  for (int attempt = 0; attempt < attempts; ++attempt) {
    for (auto& cell : cells) cell = rng.uniform() < p ? 'F' : 'H';
    cells.front() = 'S';
    cells.back() = 'G';
    map.cells_ = std::make_shared<const std::string>(cells);
    if (map.has_path()) return map;
  }
  throw make_error("FrozenLakeMap::random: no map of size ", size, " with a path from S to G in ",
                   kMaxAttempts, " attempts: p = ", p, " is too low");
}

bool FrozenLakeMap::is_terminal(int s) const {
  const char c = at_state(s);
  return c == 'H' || c == 'G';
}

std::vector<std::string> FrozenLakeMap::lines() const {
  std::vector<std::string> out;
  out.reserve(static_cast<std::size_t>(rows_));
  for (int r = 0; r < rows_; ++r)
    out.push_back(cells_->substr(static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_),
                                 static_cast<std::size_t>(cols_)));
  return out;
}

std::string FrozenLakeMap::text() const {
  std::string out;
  out.reserve(cells_->size() + static_cast<std::size_t>(rows_));
  for (const auto& line : lines()) {
    out += line;
    out += '\n';
  }
  return out;
}

bool FrozenLakeMap::has_path() const {
  // Breadth-first search over non-hole cells, as Gymnasium's is_valid does
  // (it uses a depth-first search; reachability is the same).
  std::vector<bool> seen(cells_->size(), false);
  std::queue<int> frontier;
  frontier.push(start_);
  seen[static_cast<std::size_t>(start_)] = true;
  while (!frontier.empty()) {
    const int s = frontier.front();
    frontier.pop();
    if (at_state(s) == 'G') return true;
    const int row = s / cols_;
    const int col = s % cols_;
    for (int d = 0; d < kNumActions; ++d) {
      const auto [r, c] = neighbour(row, col, d, rows_, cols_);
      const int next = r * cols_ + c;
      if (seen[static_cast<std::size_t>(next)] || at_state(next) == 'H') continue;
      seen[static_cast<std::size_t>(next)] = true;
      frontier.push(next);
    }
  }
  return false;
}

// ------------------------------------------------------------ FrozenLakeOptions

void FrozenLakeOptions::validate() const {
  if (!(std::isfinite(success_rate) && success_rate >= 0.0 && success_rate <= 1.0))
    throw make_error("FrozenLakeOptions: success_rate = ", success_rate, " must be in [0, 1]");
  static constexpr const char* kRewardNames[3] = {"goal", "hole", "frozen"};
  for (std::size_t i = 0; i < reward_schedule.size(); ++i)
    if (!std::isfinite(reward_schedule[i]))
      throw make_error("FrozenLakeOptions: reward_schedule[", i, "] (", kRewardNames[i],
                       ") = ", reward_schedule[i], " is not finite");
}

// ---------------------------------------------------------------- FrozenLakeEnv

FrozenLakeEnv::FrozenLakeEnv(FrozenLakeMap map, FrozenLakeOptions options, std::string id)
    : map_(std::move(map)), options_(options), id_(std::move(id)) {
  options_.validate();
  const int rows = map_.rows();
  const int cols = map_.cols();
  // Computed exactly as Gymnasium does, so that 1/3 gives 0.33333333333333337.
  const double fail_rate = (1.0 - options_.success_rate) / 2.0;

  auto entry = [&](int row, int col, int direction, double prob) {
    const auto [r, c] = neighbour(row, col, direction, rows, cols);
    const char next = map_.at(r, c);
    FrozenLakeTransition t;
    t.prob = prob;
    t.next_state = r * cols + c;
    t.reward = next == 'G'   ? options_.reward_schedule[0]
               : next == 'H' ? options_.reward_schedule[1]
                             : options_.reward_schedule[2];
    t.terminated = next == 'G' || next == 'H';
    return t;
  };

  std::vector<std::vector<FrozenLakeTransition>> table(static_cast<std::size_t>(map_.num_states()) *
                                                       kNumActions);
  for (int s = 0; s < map_.num_states(); ++s) {
    const int row = s / cols;
    const int col = s % cols;
    for (int a = 0; a < kNumActions; ++a) {
      auto& list = table[static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a)];
      if (map_.is_terminal(s)) {
        // Absorbing: reward 0 whatever the schedule says, as in Gymnasium.
        list.push_back({1.0, s, 0.0, true});
      } else if (options_.slippery) {
        for (const int b : {(a + 3) % 4, a, (a + 1) % 4})
          list.push_back(entry(row, col, b, b == a ? options_.success_rate : fail_rate));
      } else {
        list.push_back(entry(row, col, a, 1.0));
      }
    }
  }
  P_ = std::make_shared<const std::vector<std::vector<FrozenLakeTransition>>>(std::move(table));
  state_ = map_.start_state();
}

Vec FrozenLakeEnv::reset(std::uint64_t seed) {
  rng_.reseed(seed);
  // Gymnasium samples the start from a categorical over S cells, which
  // consumes one draw even though there is only one S.
  last_uniform_ = rng_.uniform();
  state_ = map_.start_state();
  last_prob_ = 1.0;
  elapsed_ = 0;
  was_reset_ = true;
  queued_uniforms_.clear();
  next_queued_ = 0;
  return observation();
}

void FrozenLakeEnv::queue_uniforms(std::vector<double> uniforms) {
  for (std::size_t i = 0; i < uniforms.size(); ++i)
    if (!(std::isfinite(uniforms[i]) && uniforms[i] >= 0.0 && uniforms[i] < 1.0))
      throw make_error(name(), ": queued uniform ", i + 1, " = ", uniforms[i], " is not in [0, 1)");
  queued_uniforms_ = std::move(uniforms);
  next_queued_ = 0;
}

Step FrozenLakeEnv::step(const Vec& action) {
  action_space().validate(action, name());
  if (!was_reset_) throw make_error(name(), ": call reset() before step()");
  const double u =
      next_queued_ < queued_uniforms_.size() ? queued_uniforms_[next_queued_++] : rng_.uniform();
  return step_with_uniform(static_cast<int>(action(0)), u);
}

Step FrozenLakeEnv::step_with_uniform(int action, double uniform) {
  if (action < 0 || action >= kNumActions)
    throw make_error(name(), ": action ", action, " is not an integer in [0, 4)");
  if (!(std::isfinite(uniform) && uniform >= 0.0 && uniform < 1.0))
    throw make_error(name(), ": uniform = ", uniform, " is not in [0, 1)");
  if (!was_reset_) throw make_error(name(), ": call reset() before step_with_uniform()");

  const auto& list = transitions(state_, action);
  // categorical_sample: argmax(cumsum(probs) > u), the sum accumulated left to
  // right as NumPy's cumsum does, so replayed draws pick the same entry.
  std::size_t pick = list.size() - 1;
  double cumulative = 0.0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    cumulative += list[i].prob;
    if (cumulative > uniform) {
      pick = i;
      break;
    }
  }
  const FrozenLakeTransition& t = list[pick];
  state_ = t.next_state;
  last_prob_ = t.prob;
  last_uniform_ = uniform;
  ++elapsed_;

  Step out;
  out.observation = observation();
  out.reward = t.reward;
  out.terminated = t.terminated;
  out.truncated = false;
  return out;
}

Vec FrozenLakeEnv::observation() const {
  Vec obs(1);
  obs(0) = static_cast<double>(state_);
  return obs;
}

Vec FrozenLakeEnv::state() const {
  return observation();
}

void FrozenLakeEnv::set_state(const Vec& state) {
  if (state.size() != 1)
    throw make_error(name(), ": set_state got ", state.size(), " entries, expected 1");
  const double s = state(0);
  if (!std::isfinite(s) || s != std::floor(s) || s < 0 || s >= map_.num_states())
    throw make_error(name(), ": state ", s, " is not an integer in [0, ", map_.num_states(), ")");
  state_ = static_cast<int>(s);
}

std::unique_ptr<Environment> FrozenLakeEnv::clone() const {
  return std::make_unique<FrozenLakeEnv>(*this);
}

const std::vector<FrozenLakeTransition>& FrozenLakeEnv::transitions(int s, int a) const {
  if (s < 0 || s >= map_.num_states())
    throw make_error(name(), ": transitions: state ", s, " is not in [0, ", map_.num_states(), ")");
  if (a < 0 || a >= kNumActions)
    throw make_error(name(), ": transitions: action ", a, " is not in [0, 4)");
  return (*P_)[static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a)];
}

}  // namespace lookahead
