#pragma once
// PNG figures with gnuplot: an experiment's Figure (lab/experiment.hpp: panels
// of series over the columns of one CSV table) rendered into bytes, which the
// caller writes through its OutputSet with the command's other outputs.

#include <string>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/lab/experiment.hpp>

namespace lookahead::lab {

/// True when a `gnuplot` program is on the PATH.
bool gnuplot_available();

/// The gnuplot `plot` clauses of one panel over the data file named DATA in
/// the script (one clause per series, a pattern series expanded over
/// `table`'s columns). Error naming `where` for a column `table` lacks.
std::vector<std::string> plot_clauses(const lab::Panel& panel, const CsvTable& table,
                                      const std::string& where);

/// The PNG of `figure` drawn from `table`. gnuplot works in a private
/// temporary directory (removed afterwards), so nothing is written next to
/// any output. Throws Error naming `where` (the figure's output path) and
/// gnuplot's complaint when it fails, or saying how to install it.
std::string render_png(const lab::Figure& figure, const CsvTable& table, const std::string& where);

}  // namespace lookahead::lab
