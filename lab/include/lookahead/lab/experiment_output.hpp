#pragma once
// Writing an experiment's result: each table as CSV and (with gnuplot) the
// figure its spec defines as PNG, and a short text summary with its
// findings. Shared by `lookahead experiment`, `lookahead report` and the
// Python package's lookahead.report().

#include <string>
#include <vector>

#include <lookahead/lab/experiment.hpp>

namespace lookahead::lab {

/// "<name>" or "<name>-<suffix>": the stem of a table's files.
std::string table_stem(const std::string& name, const std::string& suffix);

struct WrittenTable {
  std::string csv;  ///< path of the CSV file
  std::string png;  ///< path of the figure, "" when not plotted
};

/// Writes CSV_DIR/<stem>.csv for each table and, unless `png_dir` is empty,
/// PNG_DIR/<stem>.png for each table the spec has a figure of, all through
/// one OutputSet (errors name `flag`): every target is checked and every
/// figure drawn before any file is replaced, then all replace their
/// predecessors together — a failed figure or write replaces none. Returns
/// the paths in table order.
std::vector<WrittenTable> write_experiment_files(const lab::ExperimentSpec& spec,
                                                 const lab::ExperimentResult& e,
                                                 const std::string& csv_dir,
                                                 const std::string& png_dir,
                                                 const std::string& flag = "--out");

/// Before the run: Error naming `flag` unless `csv_dir` (and `png_dir`, when
/// not empty) can be directories of outputs and the files of every table the
/// spec has a figure of can be written there (not a directory, device or
/// FIFO). Tables without a figure are checked when they are written.
void check_experiment_files(const lab::ExperimentSpec& spec, const std::string& csv_dir,
                            const std::string& png_dir, const std::string& flag = "--out");

/// The most values one setting of an experiment takes (`--set KEY=...` or a
/// report config's list): each value is a run of the sweep, so this bounds
/// the work one line can ask for.
inline constexpr std::size_t kMaxSettingValues = 100;
/// The most threads one experiment may use (`experiment --threads`, a report
/// config's [experiment.<name>] threads): beyond any core count this program
/// meets, and each thread holds an environment and a solver.
inline constexpr int kMaxThreads = 64;
/// The most seeds an averaging experiment runs (`report --seeds`, a report
/// config's `seeds`): the profiles use at most 30; each seed is a whole run,
/// so the limit keeps one flag from asking for days of work.
inline constexpr int kMaxSeeds = 100;

/// The title, each small table (up to 30 rows) and the findings, as text.
std::string describe_experiment(const lab::ExperimentSpec& spec, const lab::ExperimentResult& e,
                                const std::vector<WrittenTable>& files);

}  // namespace lookahead::lab
