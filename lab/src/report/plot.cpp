#include <lookahead/lab/plot.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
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

// `marker`: the series' place among the panel's Points series (heat maps
// draw markers in black, told apart by their shape).
std::string style_of(const lab::Series& s, bool horizontal, bool heat_map, int marker) {
  using S = lab::Series::Style;
  if (horizontal)
    return s.style == S::ErrorBars ? "with xerrorbars lw 2 pt 7 ps 1.5" : "with points pt 7 ps 1.5";
  switch (s.style) {
    case S::LinesPoints:
      return "with linespoints lw 2 pt 7";
    case S::Lines:
      return "with lines lw 2";
    case S::DashedLines:
      return "with lines lw 2 dt 2";
    case S::Points:
      if (heat_map)
        return "with points pt " + std::to_string(marker % 2 == 0 ? 5 + marker : 3 + marker) +
               " ps 3 lc rgb 'black'";
      return "with points pt 7 ps 1.5";
    case S::Steps:
      return "with steps lw 2";
    case S::ErrorBars:
      return "with yerrorlines lw 2 pt 7";
    case S::Image:
      return "with boxxyerror fs solid 1.0 noborder lc palette z";
    case S::Vectors:
      return "with vectors head filled size graph 0.02,25 lw 2 lc rgb 'black'";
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

// The column a series draws for y column `y`: its moving average when smoothed.
std::string drawn_column(const lab::Series& s, const std::string& y) {
  return s.smooth > 1 ? y + "~mean" + std::to_string(s.smooth) : y;
}

std::string number(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

bool category_axis(const lab::Panel& p) {
  return std::any_of(p.series.begin(), p.series.end(),
                     [](const lab::Series& s) { return s.x.empty(); });
}

// The values a series plots of one table column on the rows its filter keeps.
void collect(const lab::Series& s, const CsvTable& t, const std::string& c,
             std::vector<double>& out) {
  if (c.empty() || !t.has_column(c)) return;
  const std::size_t k = t.column(c);
  const std::size_t w = s.where.empty() ? 0 : t.column(s.where);
  for (const auto& row : t.rows) {
    if (!s.where.empty()) {
      const bool keep =
          s.compare == lab::Series::Compare::Equal ? row[w] == s.value : row[w] > s.value;
      if (!keep) continue;
    }
    if (std::isfinite(row[k])) out.push_back(row[k]);
  }
}

// The longest tick label of a category panel, in characters.
std::size_t longest_tick(const lab::Panel& p, const CsvTable& t) {
  std::size_t n = 0;
  for (const lab::Series& s : p.series) {
    if (!s.x.empty() || s.xtics.empty()) continue;
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      std::size_t len = 0;
      for (const auto& c : s.xtics) {
        if (c == "label") {
          len += (r < t.labels.size() ? t.labels[r].size() : 0) + 2;
        } else if (t.has_column(c)) {
          char text[32];
          std::snprintf(text, sizeof text, "%g", t.rows[r][t.column(c)]);
          len += std::strlen(text) + 2;
        }
      }
      n = std::max(n, len);
    }
  }
  return n;
}

}  // namespace

std::vector<double> moving_average(const std::vector<double>& v, int window) {
  std::vector<double> out(v.size(), std::numeric_limits<double>::quiet_NaN());
  const std::size_t w = static_cast<std::size_t>(std::max(window, 1));
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) continue;
    double sum = 0.0;
    int n = 0;
    for (std::size_t j = i + 1 > w ? i + 1 - w : 0; j <= i; ++j)
      if (std::isfinite(v[j])) {
        sum += v[j];
        ++n;
      }
    out[i] = sum / n;
  }
  return out;
}

std::string axis_range(const std::vector<double>& values, bool log, bool include_zero) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const double v : values)
    if (std::isfinite(v) && (!log || v > 0)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  // No value to show (every seed "never", say): a fixed empty range, since
  // gnuplot refuses to autoscale an axis without data.
  if (!(lo <= hi)) return log ? "[1:10]" : "[0:1]";
  if (log) {
    // The nearest 1, 2 or 5 x 10^k beyond the data padded by 10%, or whole
    // decades when that range would hold fewer than two decades to label.
    const auto nice = [](double v, bool up) {
      const double d = std::pow(10.0, std::floor(std::log10(v)));
      for (const double m :
           up ? std::vector<double>{1, 2, 5, 10} : std::vector<double>{10, 5, 2, 1})
        if (up ? m * d >= v * (1 - 1e-12) : m * d <= v * (1 + 1e-12)) return m * d;
      return up ? 10 * d : d;
    };
    double a = nice(lo / 1.1, false), b = nice(hi * 1.1, true);
    if (std::floor(std::log10(b) + 1e-9) - std::ceil(std::log10(a) - 1e-9) < 1) {
      a = std::pow(10.0, std::floor(std::log10(lo) + 1e-9));
      b = std::pow(10.0, std::ceil(std::log10(hi) - 1e-9));
      if (!(b > a)) b = a * 10;
    }
    return "[" + number(a) + ":" + number(b) + "]";
  }
  if (include_zero) {
    lo = std::min(lo, 0.0);
    hi = std::max(hi, 0.0);
  }
  const double span = hi - lo;
  const double pad = span > 0 ? 0.05 * span : (hi != 0 ? 0.1 * std::fabs(hi) : 0.5);
  double a = lo - pad, b = hi + pad;
  // The padding never crosses zero (a count from -50) nor leaves [0, 1] (a
  // probability up to 1.05) when the data does not.
  if (lo >= 0 && a < 0) a = 0;
  if (hi <= 0 && b > 0) b = 0;
  if (lo >= 0 && hi <= 1 && b > 1) b = 1;
  if (!(a < b)) b = a + 1;  // all zero: [0:1]
  return "[" + number(a) + ":" + number(b) + "]";
}

std::vector<std::string> plot_clauses(const lab::Panel& panel, const CsvTable& table,
                                      const std::string& where,
                                      std::map<std::string, int>* colours) {
  std::vector<std::string> out;
  const bool heat = panel.kind == lab::Panel::Kind::HeatMap;
  int markers = 0;
  for (const lab::Series& s : panel.series) {
    const int marker = s.style == lab::Series::Style::Points ? markers++ : 0;
    const std::vector<std::string> ys = lab::series_columns(s, table, where);
    const bool pattern = !s.y.empty() && s.y.back() == '*';
    for (const std::string& y : ys) {
      std::string title = s.title;
      if (pattern) {
        const std::string rest = y.substr(s.y.size() - 1);
        const auto at = title.find("{}");
        title = at == std::string::npos ? title + " " + rest : title.replace(at, 2, rest);
      }
      const std::string x = s.x.empty() ? std::string("0") : "(" + col(s.x) + ")";
      const std::string v = filtered(s, drawn_column(s, y));
      std::string u;
      using S = lab::Series::Style;
      if (s.style == S::Image) {
        u = "DATA using " + x + ":" + v + ":(0.5):(0.5):(" + col(s.z) + ")";
      } else if (s.style == S::Vectors) {
        const std::string dx = col(s.dx), dy = col(s.dy);
        u = "DATA using (" + col(s.x) + " - 0.3 * " + dx + "):(" + v + " - 0.3 * " + dy +
            "):(0.6 * " + dx + "):(0.6 * " + dy + ")";
      } else if (panel.horizontal && s.x.empty()) {
        u = "DATA using " + v + ":0";
        if (s.style == S::ErrorBars) u += ":(" + col(s.y_low) + "):(" + col(s.y_high) + ")";
        if (!s.xtics.empty()) u += ":ytic(" + tick_label(s.xtics) + ")";
      } else {
        u = "DATA using " + x + ":" + v;
        if (s.style == S::ErrorBars) u += ":(" + col(s.y_low) + "):(" + col(s.y_high) + ")";
        if (s.x.empty() && !s.xtics.empty()) u += ":xtic(" + tick_label(s.xtics) + ")";
      }
      std::string colour;
      if (colours && s.style != S::Image && s.style != S::Vectors &&
          !(heat && s.style == S::Points)) {
        const auto it = colours->emplace(title, static_cast<int>(colours->size()) + 1).first;
        colour = " lc " + std::to_string(it->second);
      }
      out.push_back(u + " " + style_of(s, panel.horizontal && s.x.empty(), heat, marker) + colour +
                    " title " + gp_string(title));
    }
  }
  return out;
}

CsvTable figure_data(const lab::Figure& f, const CsvTable& table, const std::string& where) {
  CsvTable t = table;
  for (const lab::Panel& p : f.panels)
    for (const lab::Series& s : p.series) {
      if (s.smooth <= 1) continue;
      for (const std::string& y : lab::series_columns(s, table, where)) {
        const std::string name = drawn_column(s, y);
        if (t.has_column(name)) continue;
        const std::vector<double> m = moving_average(table.column_values(y), s.smooth);
        t.header.push_back(name);
        for (std::size_t r = 0; r < t.rows.size(); ++r) t.rows[r].push_back(m[r]);
      }
    }
  return t;
}

std::string gnuplot_script(const lab::Figure& f, const CsvTable& data, const std::string& csv,
                           const std::string& png, const std::string& where) {
  using Kind = lab::Panel::Kind;
  // Per panel: its clauses, its pixel height; one right margin (for the
  // longest legend entry) so that stacked panels line up.
  std::size_t key_chars = 0;
  for (const lab::Panel& p : f.panels)
    if (p.kind == Kind::Plot)
      for (const lab::Series& s : p.series)
        for (const std::string& y : lab::series_columns(s, data, where))
          key_chars = std::max(key_chars, s.title.size() + (s.y.back() == '*' ? y.size() : 0));
  const int columns = std::max(1, f.columns);
  const int width = 900;
  // A category panel whose labels would collide along x (about 80
  // characters fit) is drawn horizontal: the labels down the y axis, the
  // axes' labels and log scales swapped with them.
  std::vector<lab::Panel> panels = f.panels;
  for (lab::Panel& p : panels)
    if (p.kind == Kind::Plot && !p.horizontal && category_axis(p) &&
        longest_tick(p, data) * data.rows.size() > 80 * static_cast<std::size_t>(columns)) {
      p.horizontal = true;
      std::swap(p.xlabel, p.ylabel);
      std::swap(p.logx, p.logy);
    }
  const int n = static_cast<int>(panels.size());
  const int rows_of_panels = (n + columns - 1) / columns;
  std::vector<int> height(panels.size());
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const lab::Panel& p = panels[k];
    height[k] = p.kind == Kind::HeatMap ? width / columns * 4 / 5 + 40
                : p.horizontal          ? 90 + 18 * static_cast<int>(data.rows.size())
                                        : 280;
  }
  std::vector<int> row_height(static_cast<std::size_t>(rows_of_panels), 0);
  for (int k = 0; k < n; ++k)
    row_height[std::size_t(k / columns)] =
        std::max(row_height[std::size_t(k / columns)], height[std::size_t(k)]);
  const int title_px = 40;
  int total = title_px;
  for (const int h : row_height) total += h;
  // One colour scale for the heat maps: every cell value of the figure.
  std::vector<double> cells;
  for (const lab::Panel& p : panels)
    for (const lab::Series& s : p.series)
      if (s.style == lab::Series::Style::Image) collect(s, data, s.z, cells);

  std::ostringstream gp;
  gp << "set terminal pngcairo size " << width << "," << total << " font 'Sans,10'\n"
     << "set output " << gp_string(png) << "\n"
     << "set datafile separator ','\n"
     << "set datafile missing 'nan'\n"
     << "set termoption noenhanced\n"
     << "set border back\n"  // lines on an axis (a rate of 0) drawn over it
     << "DATA = " << gp_string(csv) << "\n"
     << "set multiplot title " << gp_string(f.title) << "\n";
  // A legend entry keeps its colour from panel to panel.
  std::map<std::string, int> colours;
  int top = total - title_px;
  for (int k = 0; k < n; ++k) {
    const lab::Panel& p = panels[std::size_t(k)];
    const int r = k / columns, c = k % columns;
    if (c == 0 && r > 0) top -= row_height[std::size_t(r - 1)];
    const int h = row_height[std::size_t(r)];
    gp << "set origin " << number(double(c) / columns) << "," << number(double(top - h) / total)
       << "\nset size " << number(1.0 / columns) << "," << number(double(h) / total) << "\n"
       << "set xlabel " << gp_string(p.xlabel) << "\nset ylabel " << gp_string(p.ylabel) << "\n"
       << (p.logx ? "set logscale x\n" : "unset logscale x\n")
       << (p.logy ? "set logscale y\n" : "unset logscale y\n");
    std::vector<double> xs, ys;
    for (const lab::Series& s : p.series)
      for (const std::string& y : lab::series_columns(s, data, where)) {
        collect(s, data, s.x, xs);
        collect(s, data, drawn_column(s, y), ys);
        if (s.style == lab::Series::Style::ErrorBars) {
          collect(s, data, s.y_low, ys);
          collect(s, data, s.y_high, ys);
        }
      }
    const double categories = static_cast<double>(data.rows.size());
    if (p.kind == Kind::HeatMap) {
      double cols = 0, rows = 0;
      for (const double x : xs) cols = std::max(cols, x + 1);
      for (const double y : ys) rows = std::max(rows, y + 1);
      gp << "unset grid\nset size ratio -1\nset key below\nset xtics 1\nset ytics 1\n"
         << "set lmargin 6\nset rmargin 8\nset palette rgbformulae 33,13,10\n"
         << "set xrange [-0.5:" << number(cols - 0.5) << "]\nset yrange [" << number(rows - 0.5)
         << ":-0.5]\nset cbrange " << axis_range(cells, false, false) << "\n";
    } else {
      gp << "set grid\nset size noratio\nset key outside right top\n"
         << "set xtics autofreq\nset ytics autofreq\nset xtics norotate\n"
         << "set rmargin " << key_chars + 12 << "\n";
      const bool cat = category_axis(p);
      if (p.horizontal && cat) {
        gp << "set lmargin " << std::max<std::size_t>(12, longest_tick(p, data) + 2) << "\n"
           << "set yrange [" << number(categories - 0.5) << ":-0.5]\n"
           << "set xrange " << axis_range(ys, p.logx, p.include_zero) << "\n";
      } else {
        gp << "set lmargin 12\n";
        if (cat) {
          gp << "set xrange [-0.5:" << number(categories - 0.5) << "]\n";
        } else {
          gp << "set xrange " << axis_range(xs, p.logx, false) << "\n";
        }
        gp << "set yrange " << axis_range(ys, p.logy, p.include_zero) << "\n";
      }
    }
    const std::vector<std::string> plots = plot_clauses(p, data, where, &colours);
    gp << "plot ";
    for (std::size_t i = 0; i < plots.size(); ++i) gp << (i ? ", \\\n     " : "") << plots[i];
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return gp.str();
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
  const CsvTable data = figure_data(f, table, where);
  const ScratchDirectory scratch(where);
  const fs::path csv = scratch / "data.csv", png = scratch / "figure.png",
                 script = scratch / "figure.gp", log = scratch / "gnuplot.log";
  const std::string gp = gnuplot_script(f, data, csv.string(), png.string(), where);
  try {
    write_file_atomic(csv.string(), to_csv(data));
    write_file_atomic(script.string(), gp);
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
