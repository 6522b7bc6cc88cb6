#pragma once
// Writing an experiment's result: each table as CSV and (with gnuplot) as a
// PNG figure, and a short text summary with its findings. Shared by
// `lookahead experiment` and `lookahead report`.

#include <string>
#include <vector>

#include <lookahead/dynamics/experiment.hpp>

#include "figures.hpp"

namespace lookahead::cli {

/// The figure of any family's table (nullopt if none is defined).
std::optional<Figure> experiment_figure(const std::string& name, const std::string& suffix);

/// "<name>" or "<name>-<suffix>": the stem of a table's files.
std::string table_stem(const std::string& name, const std::string& suffix);

struct WrittenTable {
  std::string csv;  ///< path of the CSV file
  std::string png;  ///< path of the figure, "" when not plotted
};

/// Writes DIR/<stem>.csv for each table and, when `plot`, DIR/<stem>.png
/// (every file atomically). Returns the paths in table order.
std::vector<WrittenTable> write_experiment_files(const ExperimentResult& e, const std::string& dir,
                                                 bool plot);

/// The question, each small table (up to 30 rows) and the findings, as text.
std::string describe_experiment(const ExperimentResult& e, const std::vector<WrittenTable>& files);

}  // namespace lookahead::cli
