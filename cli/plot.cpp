#include "plot.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <unistd.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

namespace lookahead::cli {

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

}  // namespace

bool gnuplot_available() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

void plot_png(const Figure& f, const std::string& csv_path, const std::string& png_path) {
  namespace fs = std::filesystem;
  if (!gnuplot_available())
    throw Error("gnuplot is not installed: run scripts/setup (Debian package gnuplot-nox)");
  const fs::path png(png_path);
  const std::string stem = png.stem().string();
  const fs::path dir = png.has_parent_path() ? png.parent_path() : fs::path(".");
  const std::string tag = ".tmp." + std::to_string(::getpid());
  const fs::path tmp_png = dir / ("." + stem + tag + ".png");
  const fs::path script = dir / ("." + stem + tag + ".gp");
  const fs::path log = dir / ("." + stem + tag + ".log");
  const int n = static_cast<int>(f.panels.size());
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900," << 280 * n + 40 << " font 'Sans,10'\n"
     << "set output " << gp_string(tmp_png.string()) << "\n"
     << "set datafile separator ','\n"
     << "set datafile missing 'nan'\n"
     << "set termoption noenhanced\nset grid\nset key outside right top\n"
     << "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n"
     << "DATA = " << gp_string(csv_path) << "\n"
     << "set multiplot layout " << n << ",1 title " << gp_string(f.title) << "\n";
  for (const Panel& p : f.panels) {
    gp << "set xlabel " << gp_string(p.xlabel) << "\nset ylabel " << gp_string(p.ylabel) << "\n"
       << (p.logx ? "set logscale x\n" : "unset logscale x\n")
       << (p.logy ? "set logscale y\n" : "unset logscale y\n") << "plot ";
    for (std::size_t i = 0; i < p.plots.size(); ++i) gp << (i ? ", \\\n     " : "") << p.plots[i];
    gp << "\n";
  }
  gp << "unset multiplot\n";
  write_file_atomic(script.string(), gp.str());
  const std::string cmd =
      "gnuplot " + quoted(script.string()) + " >" + quoted(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc != 0 || !fs::exists(tmp_png)) {
    std::string why;
    try {
      why = read_text_file(log.string());
    } catch (const Error&) {
    }
    fs::remove(tmp_png, ec);
    fs::remove(script, ec);
    fs::remove(log, ec);
    while (!why.empty() && why.back() == '\n') why.pop_back();
    const auto last = why.rfind('\n');
    throw make_error("gnuplot failed for ", png_path, ": ",
                     last == std::string::npos ? why : why.substr(last + 1));
  }
  fs::rename(tmp_png, png, ec);
  fs::remove(script, ec);
  fs::remove(log, ec);
  if (ec) throw make_error("cannot write ", png_path, ": ", ec.message());
}

}  // namespace lookahead::cli
