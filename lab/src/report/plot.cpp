#include <lookahead/lab/plot.hpp>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <unistd.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

namespace lookahead::lab {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

// A gnuplot single-quoted string: a quote inside is written twice.
std::string gp_string(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

// A column of the data file by name, as a gnuplot expression.
std::string col(const std::string& name) {
  return "column(\"" + name + "\")";
}

std::string style_of(lab::Series::Style style) {
  using S = lab::Series::Style;
  switch (style) {
    case S::LinesPoints:
      return "with linespoints lw 2 pt 7";
    case S::Lines:
      return "with lines lw 2";
    case S::DashedLines:
      return "with lines lw 2 dt 2";
    case S::Points:
      return "with points pt 7 ps 1.5";
    case S::Steps:
      return "with steps lw 2";
    case S::ErrorBars:
      return "with yerrorlines lw 2 pt 7";
  }
  return "with linespoints lw 2 pt 7";
}

// The series' values of column `name`, or 1/0 (not plotted) on the rows its
// filter leaves out.
std::string filtered(const lab::Series& s, const std::string& name) {
  if (s.where.empty()) return "(" + col(name) + ")";
  std::ostringstream v;
  v.precision(17);
  v << s.value;
  const char* op = s.compare == lab::Series::Compare::Equal ? " == " : " > ";
  return "(" + col(s.where) + op + v.str() + " ? " + col(name) + " : 1/0)";
}

std::string tick_label(const std::vector<std::string>& columns) {
  std::string e;
  for (const auto& c : columns) {
    if (!e.empty()) e += ".', '.";
    e += c == "label" ? "strcol(\"label\")" : "sprintf('%g', " + col(c) + ")";
  }
  return e;
}

}  // namespace

std::vector<std::string> plot_clauses(const lab::Panel& panel, const CsvTable& table,
                                      const std::string& where) {
  std::vector<std::string> out;
  for (const lab::Series& s : panel.series) {
    const std::vector<std::string> ys = lab::series_columns(s, table, where);
    const bool pattern = !s.y.empty() && s.y.back() == '*';
    for (const std::string& y : ys) {
      std::string title = s.title;
      if (pattern) {
        const std::string rest = y.substr(s.y.size() - 1);
        const auto at = title.find("{}");
        title = at == std::string::npos ? title + " " + rest : title.replace(at, 2, rest);
      }
      std::string u = "DATA using " + (s.x.empty() ? std::string("0") : "(" + col(s.x) + ")") +
                      ":" + filtered(s, y);
      if (s.style == lab::Series::Style::ErrorBars)
        u += ":(" + col(s.y_low) + "):(" + col(s.y_high) + ")";
      if (s.x.empty() && !s.xtics.empty()) u += ":xtic(" + tick_label(s.xtics) + ")";
      out.push_back(u + " " + style_of(s.style) + " title " + gp_string(title));
    }
  }
  return out;
}

bool gnuplot_available() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

namespace {

// A private directory for gnuplot's files, removed with everything in it
// when the figure is done (or failed).
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& where) {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::temp_directory_path(ec);
    std::string pattern =
        (ec ? std::filesystem::path("/tmp") : base).string() + "/lookahead-plot-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr)
      throw make_error("cannot draw ", where, ": no temporary directory for gnuplot ('", pattern,
                       "': ", std::strerror(errno), ")");
    path_ = pattern;
  }
  ~ScratchDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace

std::string render_png(const lab::Figure& f, const CsvTable& table, const std::string& where) {
  namespace fs = std::filesystem;
  if (!gnuplot_available())
    throw Error("gnuplot is not installed: run scripts/setup (Debian package gnuplot-nox)");
  const int n = static_cast<int>(f.panels.size());
  std::vector<std::vector<std::string>> clauses;
  for (const lab::Panel& p : f.panels) clauses.push_back(plot_clauses(p, table, where));
  const ScratchDirectory scratch(where);
  const fs::path csv = scratch / "data.csv", png = scratch / "figure.png",
                 script = scratch / "figure.gp", log = scratch / "gnuplot.log";
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900," << 280 * n + 40 << " font 'Sans,10'\n"
     << "set output " << gp_string(png.string()) << "\n"
     << "set datafile separator ','\n"
     << "set datafile missing 'nan'\n"
     << "set termoption noenhanced\nset grid\nset key outside right top\n"
     << "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n"
     << "DATA = " << gp_string(csv.string()) << "\n"
     << "set multiplot layout " << n << ",1 title " << gp_string(f.title) << "\n";
  for (std::size_t k = 0; k < f.panels.size(); ++k) {
    const lab::Panel& p = f.panels[k];
    const std::vector<std::string>& plots = clauses[k];
    gp << "set xlabel " << gp_string(p.xlabel) << "\nset ylabel " << gp_string(p.ylabel) << "\n"
       << (p.logx ? "set logscale x\n" : "unset logscale x\n")
       << (p.logy ? "set logscale y\n" : "unset logscale y\n") << "plot ";
    for (std::size_t i = 0; i < plots.size(); ++i) gp << (i ? ", \\\n     " : "") << plots[i];
    gp << "\n";
  }
  gp << "unset multiplot\n";
  try {
    write_file_atomic(csv.string(), to_csv(table));
    write_file_atomic(script.string(), gp.str());
  } catch (const Error& e) {
    throw make_error("cannot draw ", where, ": ", e.what());
  }
  const std::string cmd =
      "gnuplot " + quoted(script.string()) + " >" + quoted(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc != 0 || !fs::is_regular_file(png, ec)) {
    std::string why;
    try {
      why = read_text_file(log.string());
    } catch (const Error&) {
    }
    while (!why.empty() && why.back() == '\n') why.pop_back();
    const auto last = why.rfind('\n');
    throw make_error("gnuplot failed for ", where, ": ",
                     last == std::string::npos ? why : why.substr(last + 1));
  }
  return read_text_file(png.string());
}

}  // namespace lookahead::lab
