#pragma once
// Writing an experiment's result: each table as CSV and (with gnuplot) as a
// PNG figure, and a short text summary with its findings. Shared by
// `lookahead experiment` and `lookahead report`.

#include <functional>
#include <string>
#include <vector>

#include <lookahead/dynamics/experiment.hpp>

#include "figures.hpp"

namespace lookahead::cli {

/// One family of experiments (a task's module): its names, how to run one
/// and which of its settings a config may override.
struct ExperimentFamily {
  std::string name;  ///< "mpc", "dyna", "search", "muzero"
  std::vector<std::string> experiments;
  std::function<ExperimentResult(const std::string&, const ExperimentSettings&)> run;
  std::function<std::vector<ExperimentParam>(const std::string&)> params;
};

/// Every family this build has (the rl ones need LOOKAHEAD_BUILD_RL).
std::vector<ExperimentFamily> experiment_families();

/// The figure of any family's table (nullopt if none is defined).
std::optional<Figure> experiment_figure(const std::string& name, const std::string& suffix);

/// "<name>" or "<name>-<suffix>": the stem of a table's files.
std::string table_stem(const std::string& name, const std::string& suffix);

struct WrittenTable {
  std::string csv;  ///< path of the CSV file
  std::string png;  ///< path of the figure, "" when not plotted
};

/// Writes CSV_DIR/<stem>.csv for each table and, unless `png_dir` is empty,
/// PNG_DIR/<stem>.png for each table that has a figure (every file
/// atomically). Returns the paths in table order.
std::vector<WrittenTable> write_experiment_files(const ExperimentResult& e,
                                                 const std::string& csv_dir,
                                                 const std::string& png_dir);

/// The question, each small table (up to 30 rows) and the findings, as text.
std::string describe_experiment(const ExperimentResult& e, const std::vector<WrittenTable>& files);

}  // namespace lookahead::cli
