#pragma once
// What the Dyna experiments share: "never" as NaN in the tables and as a word
// in the findings, FrozenLake runs of several agent variants, and the Sutton &
// Barto mazes with their exact MDPs and the chapter's Dyna-Q settings.
// In every Dyna experiment settings.seeds > 0 replaces the profile's seed
// (run) count and run i uses seed settings.seed + i. A spec's title gives
// the profiles' default sizes; the table captions give the run's own.
// Kept in namespace dyna so that no other family's helper of the same name
// can meet them at link time.

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/maze.hpp>
#include <lookahead/lab/experiment.hpp>
#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>
#include <lookahead/rl/tabular/training.hpp>

namespace lookahead::lab::dyna_common {

/// NaN stands for "never" in the numeric tables.
inline double nan_if_never(const std::optional<double>& v) {
  return v.value_or(std::numeric_limits<double>::quiet_NaN());
}

/// A table's NaN back as "never".
std::optional<double> optional_of(double v);

template <typename T>
std::optional<double> as_double(const std::optional<T>& v) {
  if (!v) return std::nullopt;
  return static_cast<double>(*v);
}

/// The number as a finding prints it (recorded in `f` as `name`), or "never".
std::string num_or_never(FindingBuilder& f, const std::string& name,
                         const std::optional<double>& v);

/// A setting as labels and findings print it ("0.25", "50").
std::string label_of(double v);

/// One agent of a comparison: how it differs from the experiment's base run.
struct Variant {
  std::string label;  ///< row label and column suffix: no commas (a CSV cell)
  std::function<void(tabular::DynaRunConfig&)> change;
};

/// The non-slippery 8x8 lake with epsilon-greedy exploration, `episodes` x
/// `seeds` runs from the settings' seed on its threads; the rest of
/// DynaRunConfig's defaults (alpha 0.1, gamma 0.95, Q0 = 0).
tabular::DynaRunConfig lake_runs(const ExperimentSettings& s, int episodes, int seeds);

/// run_dyna of `base` changed by each variant, in order, reporting progress.
std::vector<tabular::DynaRun> run_variants(const ExperimentSettings& s,
                                           const tabular::DynaRunConfig& base,
                                           const std::vector<Variant>& variants);

/// Per episode (rows), per variant (columns greedy_success_<label>): the
/// median over seeds of the exact greedy success after that episode.
CsvTable median_greedy_success_curves(const std::vector<Variant>& variants,
                                      const std::vector<tabular::DynaRun>& runs, int episodes);

/// A maze, its exact MDP (for the optimality check) and its shortest path.
struct Maze {
  GridMazeEnv env;
  tabular::TabularMdp mdp;
  int shortest;
};

/// make_maze(name) with its MDP and shortest path.
Maze load_maze(const std::string& name);

/// Trains `agent` for `episodes` on a fresh copy of the maze; "optimal"
/// means the greedy policy reaches the goal within `slack` x the shortest
/// path's length.
tabular::TrainingResult train_on_maze(const Maze& maze, tabular::TabularAgent& agent, int episodes,
                                      std::uint64_t seed, bool stop_when_optimal,
                                      double slack = 1.0);

/// The chapter's Dyna-Q: gamma 0.95, epsilon 0.1, Q0 = 0, `n` planning steps.
tabular::DynaQOptions textbook_dyna(int n, double alpha);

/// Table "q_map" (q_map.cpp): for each (n, run) — k-th in `runs` — the first
/// seed's max_a Q and greedy action per cell of `map`, 10 episodes after its
/// first goal (map 2k; a rerun of that seed, absent if it never reached the
/// goal) and after the last episode (map 2k + 1). Arrows only where the
/// actions' values differ; holes and the goal as their rows (NaN elsewhere).
CsvTable q_map_table(const std::string& map,
                     const std::vector<std::pair<int, const tabular::DynaRun*>>& runs);
/// One map of that table: max_a Q as colour, greedy arrows, holes, goal.
Panel q_map_panel(int map, const std::string& title);

/// Figures: column `y` against column `x`.
Series series(std::string x, std::string y, std::string title,
              Series::Style style = Series::Style::LinesPoints);
/// A panel of `column` as points against the table's row labels, the labels
/// down the y axis (horizontal), the values along x (`label`, log with `log`).
Panel labelled_panel(const std::string& column, const std::string& label, bool log = false);
/// The same with several columns, each (column, legend entry).
Panel labelled_panel(const std::vector<std::pair<std::string, std::string>>& columns,
                     const std::string& label, bool log = false);

}  // namespace lookahead::lab::dyna_common
