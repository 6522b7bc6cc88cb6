#pragma once
/// \file
/// Numeric CSV tables (the reference-trajectory format: one header line,
/// comma-separated numbers, `nan` allowed, `%.17g` on output) and atomic file
/// writes shared by every module.

#include <cstddef>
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

/// The most bytes read_text_file and read_csv read from one file unless told
/// otherwise (1 GiB): an endless source (`/dev/zero`, a pipe that never
/// closes) or a huge file is an Error, never unbounded memory.
inline constexpr std::size_t kMaxFileBytes = std::size_t{1} << 30;
/// The longest line read_csv accepts (1 MiB).
inline constexpr std::size_t kMaxCsvLineBytes = std::size_t{1} << 20;

/// Parses CSV text; `source` names it in errors ("actions.csv line 3, column
/// 'action': 'abc' is not a number"). A first column named "label" is read as
/// text into `labels`. A header naming one column twice, or a NUL byte
/// (binary data), is an Error.
CsvTable parse_csv(const std::string& text, const std::string& source);

/// What read_csv keeps and how much it reads.
struct CsvReadOptions {
  /// Columns that must be in the header: a missing one is an Error at the
  /// header line, before any row is read.
  std::vector<std::string> required;
  /// Columns kept when present. With both lists empty every column is kept;
  /// otherwise only the required and optional ones (in the file's order),
  /// although every field of every row is still checked to be a number.
  std::vector<std::string> optional;
  /// Data rows at most; one more is an Error naming the limit.
  std::size_t max_rows = static_cast<std::size_t>(-1);
  /// Bytes read at most; one more is an Error naming the limit.
  std::size_t max_bytes = kMaxFileBytes;
};

/// Reads and parses a file line by line, keeping only the columns asked for
/// (memory: those values, not the file). Error names the path: it cannot be
/// read, is a directory, is longer than options.max_bytes, has a line longer
/// than kMaxCsvLineBytes, more rows than options.max_rows, or is malformed
/// as parse_csv describes.
CsvTable read_csv(const std::string& path, const CsvReadOptions& options = {});
/// `%.17g` (round-trips a double), `nan`, `inf`, `-inf`.
std::string format_number(double v);
/// The table as CSV text with '\n' line ends.
std::string to_csv(const CsvTable& table);

/// Reads a whole file of at most `max_bytes` bytes; Error names the path when
/// it cannot be read, is a directory, or is longer (a regular file's size is
/// checked before reading; a FIFO or device is read no further than the
/// limit).
std::string read_text_file(const std::string& path, std::size_t max_bytes = kMaxFileBytes);
/// Writes `content` to a temporary file next to `path`, then renames it over
/// `path`: readers see the old file or the new one, never a partial one.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace lookahead
