#pragma once
/// \file
/// Cells: the pieces an experiment's work splits into (experiment.hpp's Cell
/// and ExperimentSpec::cells/run_cell/combine), run on threads here or on
/// other processes (dist/), their outputs exact in text so that a result
/// combined from cells that ran anywhere equals the one-process result, and
/// kept in a CellStore so that a rerun of a killed command skips the cells
/// it finished.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/lab/experiment.hpp>

namespace lookahead::lab {

/// The cells of `spec` at `settings`: spec.cells(settings), or for a spec
/// that does not split the one cell "all" with the profile's expected
/// seconds. Error for a repeated id, an id with characters outside
/// [A-Za-z0-9=._/-], or no cells.
std::vector<Cell> experiment_cells(const ExperimentSpec& spec, const ExperimentSettings& settings);

/// Validates the settings and runs `cell` (one of experiment_cells): the
/// whole experiment for a spec that does not split, else spec.run_cell with
/// settings.threads = 1 and no progress callback. Error naming the
/// experiment and the cell when the cell fails.
ExperimentResult run_cell(const ExperimentSpec& spec, const ExperimentSettings& settings,
                          const Cell& cell);

/// The experiment's result from every cell's output (in experiment_cells
/// order), checked as run_experiment checks it. Error when the count differs.
ExperimentResult combine_cells(const ExperimentSpec& spec, const ExperimentSettings& settings,
                               const std::vector<ExperimentResult>& parts);

/// Runs every cell on settings.threads threads (the longest expected first),
/// then combines them; what run_experiment does for a spec that splits.
ExperimentResult run_cells(const ExperimentSpec& spec, const ExperimentSettings& settings);

/// The time `workers` processes need for cells of these durations when each
/// takes the longest cell left as soon as it is free (the report's and the
/// sweep's schedule): the simulated makespan. Error for workers < 1 or a
/// negative or non-finite duration; 0 for no cells.
double list_schedule_makespan(std::vector<double> seconds, int workers);

/// What a cell's output depends on, as one line of text: the experiment, the
/// profile, seeds, base seed, every overridden setting and the cell id (not
/// the thread count, which changes no number).
std::string cell_key(const ExperimentSpec& spec, const ExperimentSettings& settings,
                     const Cell& cell);

/// A result as text, every number at 17 significant digits: decode_result
/// gives back the same tables (headers, labels, every double bit for bit)
/// and findings. Strings are length-prefixed, so any byte is allowed.
std::string encode_result(const ExperimentResult& result);
/// Error naming `source` and what is malformed.
ExperimentResult decode_result(const std::string& text, const std::string& source);

/// Finished cells' outputs in a directory, one file per cell, each written
/// atomically and holding the key it was computed for and the program
/// version that computed it: a file whose key or version differs is not
/// used (it is replaced when the cell is run again).
class CellStore {
 public:
  /// Creates `dir` when absent. Error naming it when it cannot be created or
  /// is not a directory.
  CellStore(std::string dir, std::string version);
  const std::string& directory() const { return dir_; }
  /// The stored output for `key`, when there is one from this version.
  std::optional<ExperimentResult> find(const std::string& key) const;
  void put(const std::string& key, const ExperimentResult& result) const;
  /// The file that holds (or would hold) the output for `key`.
  std::string path_for(const std::string& key) const;

 private:
  std::string dir_;
  std::string version_;
};

}  // namespace lookahead::lab
