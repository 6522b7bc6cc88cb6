#include "experiment_output.hpp"

#include <sstream>

#include <lookahead/dynamics/csv.hpp>

#include <lookahead/lab/questions.hpp>

#include "cli_util.hpp"
#include "plot.hpp"

namespace lookahead::cli {

std::string table_stem(const std::string& name, const std::string& suffix) {
  return suffix.empty() ? name : name + "-" + suffix;
}

std::vector<WrittenTable> write_experiment_files(const lab::ExperimentSpec& spec,
                                                 const lab::ExperimentResult& e,
                                                 const std::string& csv_dir,
                                                 const std::string& png_dir) {
  std::vector<WrittenTable> out;
  for (const auto& t : e.tables) {
    const std::string stem = table_stem(e.name, t.suffix);
    WrittenTable w;
    w.csv = csv_dir + "/" + stem + ".csv";
    write_output(w.csv, to_csv(t.table));
    if (!png_dir.empty()) {
      for (const lab::Figure& fig : spec.figures) {
        if (fig.table != t.suffix) continue;
        w.png = png_dir + "/" + stem + ".png";
        plot_png(fig, t.table, w.csv, w.png);
      }
    }
    out.push_back(w);
  }
  return out;
}

std::string describe_experiment(const lab::ExperimentSpec& spec, const lab::ExperimentResult& e,
                                const std::vector<WrittenTable>& files) {
  std::ostringstream os;
  os << e.name << ": " << spec.title << "\n";
  for (std::size_t i = 0; i < e.tables.size(); ++i) {
    const auto& t = e.tables[i];
    if (t.table.rows.size() <= 30) os << to_csv(t.table);
    if (i < files.size()) {
      os << "  data   " << files[i].csv << "\n";
      if (!files[i].png.empty()) os << "  figure " << files[i].png << "\n";
    }
  }
  for (const auto& f : e.findings) {
    os << "  - " << f.text;
    if (!f.verdict.empty()) os << " [" << f.verdict << ": " << lab::find_claim(f.claim).text << "]";
    os << "\n";
  }
  return os.str();
}

}  // namespace lookahead::cli
