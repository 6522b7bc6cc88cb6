#include <lookahead/lab/cells.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <queue>
#include <set>
#include <thread>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/hash.hpp>
#include <lookahead/dynamics/parallel.hpp>

namespace lookahead::lab {

namespace fs = std::filesystem;

namespace {

constexpr const char* kResultFormat = "lookahead-result/1";
constexpr const char* kCellFormat = "lookahead-cell/1";
/// A cell file or encoded result larger than this is refused (256 MiB).
constexpr std::size_t kMaxCellBytes = std::size_t{256} << 20;

bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > 200) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '=' ||
           c == '.' || c == '_' || c == '/' || c == '-';
  });
}

// ------------------------------------------------------------ text encoding

void put_string(std::string& out, const std::string& s) {
  out += std::to_string(s.size());
  out += ':';
  out += s;
  out += '\n';
}

void put_count(std::string& out, const char* tag, std::size_t n) {
  out += tag;
  out += ' ';
  out += std::to_string(n);
  out += '\n';
}

void put_number(std::string& out, double v) {
  out += format_number(v);
  out += '\n';
}

class Reader {
 public:
  Reader(const std::string& text, const std::string& source) : t_(text), source_(source) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw make_error(source_, ": malformed result at byte ", pos_, ": ", what);
  }
  std::string line() {
    const std::size_t end = t_.find('\n', pos_);
    if (end == std::string::npos) fail("unexpected end");
    std::string l = t_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return l;
  }
  void expect(const std::string& text) {
    if (line() != text) fail("expected '" + text + "'");
  }
  std::size_t count(const std::string& tag, std::size_t limit) {
    const std::string l = line();
    if (l.rfind(tag + " ", 0) != 0) fail("expected '" + tag + " <count>'");
    const std::string digits = l.substr(tag.size() + 1);
    if (digits.empty() || digits.size() > 12 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      fail("bad count '" + digits + "'");
    const std::size_t n = std::stoull(digits);
    if (n > limit) fail(tag + " " + digits + " is more than " + std::to_string(limit));
    return n;
  }
  std::string string() {
    const std::size_t colon = t_.find(':', pos_);
    if (colon == std::string::npos || colon == pos_ || colon - pos_ > 12)
      fail("expected <length>:");
    std::size_t n = 0;
    for (std::size_t i = pos_; i < colon; ++i) {
      if (t_[i] < '0' || t_[i] > '9') fail("bad string length");
      n = n * 10 + static_cast<std::size_t>(t_[i] - '0');
    }
    if (n > t_.size() - colon - 1 || colon + 1 + n >= t_.size() || t_[colon + 1 + n] != '\n')
      fail("string runs past the end");
    std::string s = t_.substr(colon + 1, n);
    pos_ = colon + 2 + n;
    return s;
  }
  double number() {
    const std::string l = line();
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(l.c_str(), &end);
    if (l.empty() || end != l.c_str() + l.size()) fail("bad number '" + l + "'");
    return v;
  }
  bool at_end() const { return pos_ == t_.size(); }

 private:
  const std::string& t_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

// -------------------------------------------------------------------- cells

std::vector<Cell> experiment_cells(const ExperimentSpec& spec, const ExperimentSettings& settings) {
  if (!spec.splits()) return {Cell{"all", spec.expected_seconds.at(settings.profile)}};
  settings.validate();
  validate_params(spec.name, settings.params, spec.params);
  std::vector<Cell> cells = spec.cells(settings);
  if (cells.empty()) throw make_error("experiment '", spec.name, "' has no cells");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < cells.size(); ++i) cells[i].index = i;
  for (const Cell& c : cells) {
    if (!valid_id(c.id))
      throw make_error("experiment '", spec.name, "': cell id '", c.id,
                       "' must be 1-200 characters of [A-Za-z0-9=._/-]");
    if (!seen.insert(c.id).second)
      throw make_error("experiment '", spec.name, "': cell '", c.id, "' appears twice");
  }
  return cells;
}

ExperimentResult run_cell(const ExperimentSpec& spec, const ExperimentSettings& settings,
                          const Cell& cell) {
  if (!spec.splits()) return run_experiment(spec, settings);
  settings.validate();
  validate_params(spec.name, settings.params, spec.params);
  ExperimentSettings one = settings;
  one.threads = 1;
  one.progress = nullptr;
  try {
    ExperimentResult r = spec.run_cell(one, cell);
    r.name = spec.name;
    if (!r.findings.empty())
      throw make_error("a cell's output holds findings (only combine makes them)");
    return r;
  } catch (const std::exception& e) {
    throw make_error("experiment '", spec.name, "', cell '", cell.id, "': ", e.what());
  }
}

ExperimentResult combine_cells(const ExperimentSpec& spec, const ExperimentSettings& settings,
                               const std::vector<ExperimentResult>& parts) {
  const std::vector<Cell> cells = experiment_cells(spec, settings);
  if (parts.size() != cells.size())
    throw make_error("experiment '", spec.name, "': ", parts.size(), " cell outputs for ",
                     cells.size(), " cells");
  if (!spec.splits()) return parts.front();
  ExperimentResult e = spec.combine(settings, parts);
  e.name = spec.name;
  check_result(spec, e);
  return e;
}

double list_schedule_makespan(std::vector<double> seconds, int workers) {
  if (workers < 1) throw make_error("list_schedule_makespan: workers = ", workers, " must be >= 1");
  for (const double s : seconds)
    if (!std::isfinite(s) || s < 0.0)
      throw make_error("list_schedule_makespan: a cell of ", s, " seconds");
  std::sort(seconds.begin(), seconds.end(), std::greater<>());
  // The free times of the workers, the earliest on top.
  std::priority_queue<double, std::vector<double>, std::greater<>> free_at;
  for (int w = 0; w < workers; ++w) free_at.push(0.0);
  double end = 0.0;
  for (const double s : seconds) {
    const double start = free_at.top();
    free_at.pop();
    free_at.push(start + s);
    end = std::max(end, start + s);
  }
  return end;
}

ExperimentResult run_cells(const ExperimentSpec& spec, const ExperimentSettings& settings) {
  const std::vector<Cell> cells = experiment_cells(spec, settings);
  if (!spec.splits()) return run_experiment(spec, settings);
  std::vector<std::size_t> order(cells.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cells[a].expected_seconds > cells[b].expected_seconds;
  });
  std::vector<ExperimentResult> parts(cells.size());
  int done = 0;
  std::mutex m;
  // parallel_for: after a failure no further cell starts and the first
  // exception is rethrown; an interrupt check of the caller (Ctrl-C in the
  // Python package) is polled before each cell and while the cells run.
  parallel_for(static_cast<int>(order.size()), settings.threads, [&](int k) {
    const std::size_t c = order[static_cast<std::size_t>(k)];
    parts[c] = run_cell(spec, settings, cells[c]);
    const std::lock_guard<std::mutex> lock(m);
    settings.report_progress(++done, static_cast<int>(cells.size()));
  });
  return combine_cells(spec, settings, parts);
}

std::string cell_key(const ExperimentSpec& spec, const ExperimentSettings& settings,
                     const Cell& cell) {
  std::string k = "experiment=" + spec.name + " profile=" + to_string(settings.profile) +
                  " seeds=" + std::to_string(settings.seeds) +
                  " seed=" + std::to_string(settings.seed) + " params={";
  bool first = true;
  for (const auto& [key, values] : settings.params) {
    k += (first ? "" : ";") + key + "=";
    first = false;
    for (std::size_t i = 0; i < values.size(); ++i) k += (i ? "," : "") + format_number(values[i]);
  }
  return k + "} cell=" + cell.id;
}

// ----------------------------------------------------------------- encoding

std::string encode_result(const ExperimentResult& r) {
  std::string out = std::string(kResultFormat) + "\n";
  put_string(out, r.name);
  put_count(out, "tables", r.tables.size());
  for (const ExperimentTable& t : r.tables) {
    put_string(out, t.suffix);
    put_string(out, t.caption);
    put_count(out, "columns", t.table.header.size());
    for (const std::string& h : t.table.header) put_string(out, h);
    put_count(out, "labels", t.table.labels.size());
    for (const std::string& l : t.table.labels) put_string(out, l);
    put_count(out, "rows", t.table.rows.size());
    for (const auto& row : t.table.rows) {
      if (row.size() != t.table.header.size())
        throw make_error("encode_result: table '", t.suffix, "' has a row of ", row.size(),
                         " values for ", t.table.header.size(), " columns");
      for (const double v : row) put_number(out, v);
    }
  }
  put_count(out, "findings", r.findings.size());
  for (const Finding& f : r.findings) {
    put_string(out, f.text);
    put_string(out, f.verdict);
    put_string(out, f.claim);
    put_string(out, f.question);
    put_count(out, "numbers", f.numbers.size());
    for (const auto& [name, value] : f.numbers) {
      put_string(out, name);
      put_number(out, value);
    }
  }
  out += "end\n";
  return out;
}

ExperimentResult decode_result(const std::string& text, const std::string& source) {
  if (text.size() > kMaxCellBytes)
    throw make_error(source, ": ", text.size(), " bytes is more than the limit of ", kMaxCellBytes);
  Reader in(text, source);
  in.expect(kResultFormat);
  ExperimentResult r;
  r.name = in.string();
  const std::size_t limit = text.size();  // every entry takes at least one byte
  r.tables.resize(in.count("tables", limit));
  for (ExperimentTable& t : r.tables) {
    t.suffix = in.string();
    t.caption = in.string();
    t.table.header.resize(in.count("columns", limit));
    for (std::string& h : t.table.header) h = in.string();
    t.table.labels.resize(in.count("labels", limit));
    for (std::string& l : t.table.labels) l = in.string();
    const std::size_t rows = in.count("rows", limit);
    if (!t.table.labels.empty() && t.table.labels.size() != rows)
      in.fail(std::to_string(t.table.labels.size()) + " labels for " + std::to_string(rows) +
              " rows");
    if (rows > 0 && t.table.header.empty()) in.fail("rows without columns");
    t.table.rows.resize(rows);
    for (auto& row : t.table.rows) {
      row.resize(t.table.header.size());
      for (double& v : row) v = in.number();
    }
  }
  r.findings.resize(in.count("findings", limit));
  for (Finding& f : r.findings) {
    f.text = in.string();
    f.verdict = in.string();
    f.claim = in.string();
    f.question = in.string();
    f.numbers.resize(in.count("numbers", limit));
    for (auto& [name, value] : f.numbers) {
      name = in.string();
      value = in.number();
    }
  }
  in.expect("end");
  if (!in.at_end()) in.fail("text after 'end'");
  return r;
}

// -------------------------------------------------------------------- store

CellStore::CellStore(std::string dir, std::string version)
    : dir_(std::move(dir)), version_(std::move(version)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw make_error("cell store '", dir_, "': cannot create the directory",
                     ec ? ": " + ec.message() : std::string());
}

std::string CellStore::path_for(const std::string& key) const {
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.cell", static_cast<unsigned long long>(fnv1a64(key)));
  return (fs::path(dir_) / name).string();
}

std::optional<ExperimentResult> CellStore::find(const std::string& key) const {
  const std::string path = path_for(key);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  const std::string text = read_text_file(path, kMaxCellBytes);
  std::string header;
  put_string(header, kCellFormat);
  put_string(header, version_);
  put_string(header, key);
  // Another version's or another key's file (a hash collision) is not ours.
  if (text.compare(0, header.size(), header) != 0) return std::nullopt;
  return decode_result(text.substr(header.size()), path);
}

void CellStore::put(const std::string& key, const ExperimentResult& result) const {
  std::string text;
  put_string(text, kCellFormat);
  put_string(text, version_);
  put_string(text, key);
  text += encode_result(result);
  write_file_atomic(path_for(key), text);
}

}  // namespace lookahead::lab
