#include <lookahead/dynamics/csv.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream is(line);
  while (std::getline(is, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  // Overflow to +-inf is an error; underflow to a subnormal or zero is fine.
  if (errno == ERANGE && std::isinf(v)) return false;
  return end == s.c_str() + s.size();
}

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
  CsvTable t;
  std::istringstream is(text);
  std::string line;
  std::size_t line_no = 0;
  bool labelled = false;
  while (std::getline(is, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto fields = split(line);
    if (t.header.empty()) {
      for (auto& f : fields)
        if (f.empty()) throw make_error(source, " line ", line_no, ": empty column name in header");
      labelled = fields.front() == "label";
      if (labelled) fields.erase(fields.begin());
      t.header = std::move(fields);
      continue;
    }
    if (labelled) {
      if (fields.empty()) throw make_error(source, " line ", line_no, ": no label field");
      t.labels.push_back(fields.front());
      fields.erase(fields.begin());
    }
    if (fields.size() != t.header.size())
      throw make_error(source, " line ", line_no, ": ", fields.size(), " fields, the header has ",
                       t.header.size());
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i)
      if (!parse_double(fields[i], row[i]))
        throw make_error(source, " line ", line_no, ", column '", t.header[i], "': '", fields[i],
                         "' is not a number");
    t.rows.push_back(std::move(row));
  }
  if (t.header.empty()) throw make_error(source, ": empty file, expected a header line");
  return t;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw make_error("cannot read '", path, "': ", std::strerror(errno));
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw make_error("error while reading '", path, "'");
  return os.str();
}

CsvTable read_csv(const std::string& path) {
  return parse_csv(read_text_file(path), path);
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
