#pragma once
/// \file
/// Numeric CSV tables (the reference-trajectory format: one header line,
/// comma-separated numbers, `nan` allowed, `%.17g` on output) and atomic file
/// writes shared by every module.

#include <string>
#include <vector>

namespace lookahead {

/// A header and rows of numbers, every row as long as the header; optionally
/// a first text column named "label" (one entry per row in `labels`), for
/// tables whose rows are named things such as solvers.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> labels;  ///< empty, or one per row: written as column "label"

  /// Index of the column named `name`; Error listing the columns if absent.
  std::size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;
  /// All values of one column.
  std::vector<double> column_values(const std::string& name) const;
};

/// Parses CSV text; `source` names it in errors ("actions.csv line 3, column
/// 'action': 'abc' is not a number"). A first column named "label" is read as
/// text into `labels`.
CsvTable parse_csv(const std::string& text, const std::string& source);
/// Reads and parses a file; Error names the path when it cannot be read.
CsvTable read_csv(const std::string& path);
/// `%.17g` (round-trips a double), `nan`, `inf`, `-inf`.
std::string format_number(double v);
/// The table as CSV text with '\n' line ends.
std::string to_csv(const CsvTable& table);

/// Reads a whole file; Error names the path when it cannot be read.
std::string read_text_file(const std::string& path);
/// Writes `content` to a temporary file next to `path`, then renames it over
/// `path`: readers see the old file or the new one, never a partial one.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace lookahead
