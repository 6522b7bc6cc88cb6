#pragma once
// PNG figures with gnuplot: an experiment's Figure (lab/experiment.hpp: panels
// of series over the columns of one CSV table) rendered into bytes, which the
// caller writes through its OutputSet with the command's other outputs.

#include <map>
#include <string>
#include <vector>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/lab/experiment.hpp>

namespace lookahead::lab {

/// True when a `gnuplot` program is on the PATH.
bool gnuplot_available();

/// The gnuplot `plot` clauses of one panel over the data file named DATA in
/// the script (one clause per series, a pattern series expanded over
/// `table`'s columns). Error naming `where` for a column `table` lacks.
/// With `colours`, each legend entry is drawn in the colour the map gives its
/// title (a new title gets the next linetype and is added).
std::vector<std::string> plot_clauses(const lab::Panel& panel, const CsvTable& table,
                                      const std::string& where,
                                      std::map<std::string, int>* colours = nullptr);

/// The trailing moving average of `values` over `window` entries (fewer at
/// the start): entry i is the mean of the finite values among entries
/// max(0, i - window + 1) .. i, NaN where entry i itself is not finite.
std::vector<double> moving_average(const std::vector<double>& values, int window);

/// A gnuplot range "[a:b]" for an axis showing `values` (non-finite ones,
/// and non-positive ones on a log axis, ignored): the data padded by 5% of
/// its span, the padding never crossing 0 nor leaving [0, 1] when the data
/// does not; with `include_zero`, 0 is in the range; on a log axis the
/// nearest 1, 2 or 5 x 10^k beyond the data (whole decades when fewer than
/// two would be labelled); "[*:*]" without data.
std::string axis_range(const std::vector<double>& values, bool log, bool include_zero);

/// The table a figure's data file holds: `table` with one column per
/// smoothed series ("<y>~mean<window>", its moving_average).
CsvTable figure_data(const lab::Figure& figure, const CsvTable& table, const std::string& where);

/// The gnuplot script drawing `figure` from `data` (figure_data of its
/// table, written to `csv`) into `png`: panel by panel, each axis's range
/// from axis_range (categories from -0.5 to n - 0.5), heat maps square with
/// row 0 at the top and one colour scale; a category panel whose labels
/// would collide along x is drawn horizontal (its axes swapped).
std::string gnuplot_script(const lab::Figure& figure, const CsvTable& data, const std::string& csv,
                           const std::string& png, const std::string& where);

/// The PNG of `figure` drawn from `table`. gnuplot works in a private
/// temporary directory (removed afterwards), so nothing is written next to
/// any output. Throws Error naming `where` (the figure's output path) and
/// gnuplot's complaint when it fails, or saying how to install it.
std::string render_png(const lab::Figure& figure, const CsvTable& table, const std::string& where);

}  // namespace lookahead::lab
