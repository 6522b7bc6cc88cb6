#pragma once
// PNG figures with gnuplot: an experiment's Figure (lab/experiment.hpp: panels
// of series over the columns of one CSV table) rendered from the table's CSV
// file. Written to a temporary file and renamed, like every output.

#include <string>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/lab/experiment.hpp>

namespace lookahead::cli {

/// True when a `gnuplot` program is on the PATH.
bool gnuplot_available();

/// The gnuplot `plot` clauses of one panel over the data file named DATA in
/// the script (one clause per series, a pattern series expanded over
/// `table`'s columns). Error naming `where` for a column `table` lacks.
std::vector<std::string> plot_clauses(const lab::Panel& panel, const CsvTable& table,
                                      const std::string& where);

/// Renders `figure` of `table` (already written to `csv_path`) into
/// `png_path` (atomically). Throws Error naming gnuplot's complaint when it
/// fails, or saying how to install it.
void plot_png(const lab::Figure& figure, const CsvTable& table, const std::string& csv_path,
              const std::string& png_path);

}  // namespace lookahead::cli
