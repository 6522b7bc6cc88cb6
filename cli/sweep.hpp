#pragma once
// `lookahead sweep` (internal to the program): the sweep file read and
// checked into cells (sweep_plan.cpp), run as child processes or on MPI
// ranks and summarised (sweep_command.cpp).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace lookahead::cli::sweep {

/// Grid points x seeds: more is a mistake in the file, not a sweep.
inline constexpr std::size_t kMaxCells = 10000;

/// One grid point at one seed: the command line of the child process.
struct Cell {
  std::size_t point = 0;
  std::uint64_t seed = 0;
  std::string id;                 // "p<point>-s<seed>": the directory under cells/
  std::string label;              // the grid point, "key=value key=value"
  std::vector<std::string> args;  // after the program name
  std::string config;             // muzero train: the generated configuration
  std::string key;                // what the result depends on
};

struct GridKey {
  std::string key;
  std::vector<std::string> values;  // as text
};

struct Sweep {
  std::string file;
  std::string command;  // "muzero train", "dyna", "mpc", "search"
  std::string metric;
  std::vector<std::uint64_t> seeds;
  std::vector<std::pair<std::string, std::string>> base;  // key, value as text
  std::vector<GridKey> grid;
  std::vector<std::string> points;                     // labels, the last grid key fastest
  std::vector<std::vector<std::string>> point_values;  // per point, per grid key
  std::vector<Cell> cells;                             // point-major, then seeds in order
};

/// Reads the sweep file at `path` for the output directory `out`. Error
/// naming the file, the line and the key for anything unknown, repeated,
/// empty, out of range or refused by the command's own parser.
Sweep load_sweep(const std::string& path, const std::filesystem::path& out);

}  // namespace lookahead::cli::sweep
