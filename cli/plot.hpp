#pragma once
// PNG figures with gnuplot: one or more stacked panels plotting columns of a
// CSV file. Written to a temporary file and renamed, like every output.

#include <string>
#include <vector>

namespace lookahead::cli {

struct Panel {
  std::string xlabel;
  std::string ylabel;
  /// gnuplot plot clauses over the data file, which the script names DATA:
  /// e.g. `DATA using "lqr_iter":"total_reward" with linespoints title "reward"`.
  std::vector<std::string> plots;
  bool logx = false;
  bool logy = false;
};

struct Figure {
  std::string title;
  std::vector<Panel> panels;
};

/// True when a `gnuplot` program is on the PATH.
bool gnuplot_available();
/// Renders `figure` from `csv_path` into `png_path` (atomically). Throws Error
/// naming gnuplot's complaint when it fails, or saying how to install it.
void plot_png(const Figure& figure, const std::string& csv_path, const std::string& png_path);

}  // namespace lookahead::cli
