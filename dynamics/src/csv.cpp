#include <lookahead/dynamics/csv.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <unordered_set>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

// Fields of one line: n commas give n + 1 fields ("a," has an empty second).
std::vector<std::string> split(std::string_view line) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    if (comma == std::string_view::npos) {
      out.emplace_back(line.substr(begin));
      return out;
    }
    out.emplace_back(line.substr(begin, comma - begin));
    begin = comma + 1;
  }
}

// A decimal number, the whole field: no spaces or hex; "nan" and "inf" are
// numbers (the reference files' start rows hold nan). Overflow to +-inf is an
// error; underflow to a subnormal or zero is fine.
bool parse_double(const std::string& s, double& v) {
  const char* first = s.data();
  const char* last = first + s.size();
  const bool plus = first != last && *first == '+';  // from_chars takes no '+'
  if (plus) ++first;
  if (first == last || (plus && (*first == '+' || *first == '-'))) return false;
  const auto [end, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (end != last || ec == std::errc::invalid_argument) return false;
  if (ec == std::errc::result_out_of_range) {
    // from_chars reports underflow too; strtod tells the two apart.
    errno = 0;
    v = std::strtod(s.c_str(), nullptr);
    return !std::isinf(v);
  }
  return true;
}

std::string bytes_text(std::size_t n) {
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  constexpr std::size_t kGiB = std::size_t{1} << 30;
  if (n >= kGiB && n % kGiB == 0) return std::to_string(n / kGiB) + " GiB";
  if (n >= kMiB && n % kMiB == 0) return std::to_string(n / kMiB) + " MiB";
  return std::to_string(n) + " bytes";
}

// A file read in chunks through its descriptor, no further than a limit:
// a directory, a huge file and an endless device are Errors, not unbounded
// reads.
class LimitedReader {
 public:
  LimitedReader(const std::string& path, std::size_t max_bytes)
      : path_(path), max_bytes_(max_bytes) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
      throw make_error("cannot read '", path, "': ", std::strerror(errno));
    if (S_ISDIR(st.st_mode)) throw make_error("cannot read '", path, "': it is a directory");
    if (S_ISREG(st.st_mode) && static_cast<std::uintmax_t>(st.st_size) > max_bytes)
      throw make_error("cannot read '", path, "': ", st.st_size, " bytes, more than the limit of ",
                       bytes_text(max_bytes));
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw make_error("cannot read '", path, "': ", std::strerror(errno));
  }
  ~LimitedReader() { ::close(fd_); }
  LimitedReader(const LimitedReader&) = delete;
  LimitedReader& operator=(const LimitedReader&) = delete;

  // The next chunk (empty at the end of the file).
  std::string_view next() {
    ssize_t n = 0;
    do {
      n = ::read(fd_, buffer_, sizeof buffer_);
    } while (n < 0 && errno == EINTR);
    if (n < 0) throw make_error("error while reading '", path_, "': ", std::strerror(errno));
    total_ += static_cast<std::size_t>(n);
    if (total_ > max_bytes_)
      throw make_error("cannot read '", path_, "': more than the limit of ", bytes_text(max_bytes_),
                       " (not read further)");
    return {buffer_, static_cast<std::size_t>(n)};
  }

 private:
  std::string path_;
  std::size_t max_bytes_;
  std::size_t total_ = 0;
  int fd_ = -1;
  char buffer_[1 << 16];
};

// Builds a table line by line, for parse_csv (all columns) and read_csv
// (a file streamed, maybe some columns only).
class CsvBuilder {
 public:
  CsvBuilder(std::string source, const CsvReadOptions& options)
      : source_(std::move(source)), options_(options) {}

  void line(std::string_view line, std::size_t line_no) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) return;
    if (line.find('\0') != std::string_view::npos)
      throw make_error(source_, " line ", line_no, ": a NUL byte (binary data, not a CSV file)");
    auto fields = split(line);
    if (!have_header_) return header(std::move(fields), line_no);
    if (labelled_) {
      table_.labels.push_back(fields.front());
      fields.erase(fields.begin());
    }
    if (fields.size() != columns_.size())
      throw make_error(source_, " line ", line_no, ": ", fields.size(), " fields, the header has ",
                       columns_.size());
    if (table_.rows.size() >= options_.max_rows)
      throw make_error(source_, " line ", line_no, ": more than ", options_.max_rows,
                       " data rows (the limit)");
    std::vector<double> row;
    row.reserve(keep_.size());
    double v = 0.0;
    std::size_t next_kept = 0;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (!parse_double(fields[i], v))
        throw make_error(source_, " line ", line_no, ", column '", columns_[i], "': '", fields[i],
                         "' is not a number");
      if (next_kept < keep_.size() && keep_[next_kept] == i) {
        row.push_back(v);
        ++next_kept;
      }
    }
    table_.rows.push_back(std::move(row));
  }

  CsvTable finish() {
    if (!have_header_) throw make_error(source_, ": empty file, expected a header line");
    return std::move(table_);
  }

 private:
  void header(std::vector<std::string> fields, std::size_t line_no) {
    std::unordered_set<std::string> seen;
    for (const auto& f : fields) {
      if (f.empty()) throw make_error(source_, " line ", line_no, ": empty column name in header");
      // A repeated name would make "the column 'x'" ambiguous.
      if (!seen.insert(f).second)
        throw make_error(source_, " line ", line_no, ": column '", f,
                         "' appears twice in the header");
    }
    labelled_ = fields.front() == "label";
    if (labelled_) fields.erase(fields.begin());
    columns_ = std::move(fields);
    const auto has = [this](const std::string& name) {
      return std::find(columns_.begin(), columns_.end(), name) != columns_.end();
    };
    for (const auto& name : options_.required)
      if (!has(name))
        throw make_error(source_, ": no column '", name, "' (columns: ", join(columns_), ")");
    const auto wanted = [this](const std::string& name) {
      const auto in = [&name](const std::vector<std::string>& v) {
        return std::find(v.begin(), v.end(), name) != v.end();
      };
      return (options_.required.empty() && options_.optional.empty()) || in(options_.required) ||
             in(options_.optional);
    };
    for (std::size_t i = 0; i < columns_.size(); ++i)
      if (wanted(columns_[i])) {
        keep_.push_back(i);
        table_.header.push_back(columns_[i]);
      }
    have_header_ = true;
  }

  std::string source_;
  const CsvReadOptions& options_;
  CsvTable table_;
  std::vector<std::string> columns_;  // every column of the file
  std::vector<std::size_t> keep_;     // indices into columns_ of the kept ones
  bool have_header_ = false;
  bool labelled_ = false;
};

}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  throw make_error("no column '", name, "' (columns: ", join(header), ")");
}

bool CsvTable::has_column(const std::string& name) const {
  for (const auto& h : header)
    if (h == name) return true;
  return false;
}

std::vector<double> CsvTable::column_values(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[c]);
  return v;
}

CsvTable parse_csv(const std::string& text, const std::string& source) {
  const CsvReadOptions all;
  CsvBuilder builder(source, all);
  std::size_t begin = 0, line_no = 0;
  const std::string_view view(text);
  while (begin < view.size()) {
    std::size_t end = view.find('\n', begin);
    if (end == std::string_view::npos) end = view.size();
    builder.line(view.substr(begin, end - begin), ++line_no);
    begin = end + 1;
  }
  return builder.finish();
}

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  LimitedReader in(path, max_bytes);
  std::string out;
  for (std::string_view chunk = in.next(); !chunk.empty(); chunk = in.next()) out.append(chunk);
  return out;
}

CsvTable read_csv(const std::string& path, const CsvReadOptions& options) {
  LimitedReader in(path, options.max_bytes);
  CsvBuilder builder(path, options);
  std::string pending;  // the line read so far
  std::size_t line_no = 0;
  for (std::string_view chunk = in.next(); !chunk.empty(); chunk = in.next()) {
    while (!chunk.empty()) {
      const std::size_t nl = chunk.find('\n');
      const std::size_t take = nl == std::string_view::npos ? chunk.size() : nl;
      if (pending.size() + take > kMaxCsvLineBytes)
        throw make_error(path, " line ", line_no + 1, ": longer than ",
                         bytes_text(kMaxCsvLineBytes), " (not a CSV file?)");
      // Binary data is refused at once, not after a line's worth of it.
      if (chunk.substr(0, take).find('\0') != std::string_view::npos)
        throw make_error(path, " line ", line_no + 1, ": a NUL byte (binary data, not a CSV file)");
      pending.append(chunk.substr(0, take));
      if (nl == std::string_view::npos) break;
      builder.line(pending, ++line_no);
      pending.clear();
      chunk.remove_prefix(nl + 1);
    }
  }
  if (!pending.empty()) builder.line(pending, ++line_no);
  return builder.finish();
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string to_csv(const CsvTable& table) {
  const bool labelled = !table.labels.empty();
  if (labelled && table.labels.size() != table.rows.size())
    throw make_error("to_csv: ", table.labels.size(), " labels for ", table.rows.size(), " rows");
  // The format has no quoting: a comma or a line break in a name or label
  // would shift every later field, so it is refused rather than written.
  const auto plain = [](const std::string& text, const char* what) {
    if (text.find_first_of(",\n\r") != std::string::npos)
      throw make_error("to_csv: ", what, " '", text, "' holds a comma or a line break");
  };
  for (const auto& h : table.header) plain(h, "column");
  for (const auto& l : table.labels) plain(l, "label");
  std::string out = labelled ? "label," : "";
  for (std::size_t i = 0; i < table.header.size(); ++i) {
    if (i) out += ',';
    out += table.header[i];
  }
  out += '\n';
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    if (labelled) {
      out += table.labels[r];
      out += ',';
    }
    const auto& row = table.rows[r];
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out += ',';
      out += format_number(row[i]);
    }
    out += '\n';
  }
  return out;
}

void write_file_atomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw make_error("cannot write '", path, "': directory '", dir.string(), "' does not exist");
  std::string tmp_name(".");
  tmp_name.append(target.filename().string()).append(".tmp.").append(std::to_string(::getpid()));
  const fs::path tmp = dir / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw make_error("cannot write '", tmp.string(), "': ", std::strerror(errno));
    out << content;
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw make_error("error while writing '", tmp.string(), "'");
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw make_error("cannot rename '", tmp.string(), "' to '", path, "': ", why);
  }
}

}  // namespace lookahead
