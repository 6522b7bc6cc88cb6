#pragma once
// Writing an experiment's result: each table as CSV and (with gnuplot) the
// figure its spec defines as PNG, and a short text summary with its
// findings. Shared by `lookahead experiment` and `lookahead report`.

#include <string>
#include <vector>

#include <lookahead/lab/experiment.hpp>

namespace lookahead::cli {

/// "<name>" or "<name>-<suffix>": the stem of a table's files.
std::string table_stem(const std::string& name, const std::string& suffix);

struct WrittenTable {
  std::string csv;  ///< path of the CSV file
  std::string png;  ///< path of the figure, "" when not plotted
};

/// Writes CSV_DIR/<stem>.csv for each table and, unless `png_dir` is empty,
/// PNG_DIR/<stem>.png for each table the spec has a figure of (every file
/// atomically). Returns the paths in table order.
std::vector<WrittenTable> write_experiment_files(const lab::ExperimentSpec& spec,
                                                 const lab::ExperimentResult& e,
                                                 const std::string& csv_dir,
                                                 const std::string& png_dir);

/// The title, each small table (up to 30 rows) and the findings, as text.
std::string describe_experiment(const lab::ExperimentSpec& spec, const lab::ExperimentResult& e,
                                const std::vector<WrittenTable>& files);

}  // namespace lookahead::cli
