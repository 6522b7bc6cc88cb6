#include <lookahead/lab/experiment_output.hpp>

#include <sstream>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/output_set.hpp>

#include <lookahead/lab/questions.hpp>

#include <lookahead/lab/plot.hpp>

namespace lookahead::lab {

std::string table_stem(const std::string& name, const std::string& suffix) {
  return suffix.empty() ? name : name + "-" + suffix;
}

std::vector<WrittenTable> write_experiment_files(const lab::ExperimentSpec& spec,
                                                 const lab::ExperimentResult& e,
                                                 const std::string& csv_dir,
                                                 const std::string& png_dir,
                                                 const std::string& flag) {
  OutputSet files;
  std::vector<WrittenTable> out;
  for (const auto& t : e.tables) {
    const std::string stem = table_stem(e.name, t.suffix);
    WrittenTable w;
    w.csv = csv_dir + "/" + stem + ".csv";
    files.set(files.add(flag, w.csv), to_csv(t.table));
    if (!png_dir.empty()) {
      for (const lab::Figure& fig : spec.figures) {
        if (fig.table != t.suffix) continue;
        w.png = png_dir + "/" + stem + ".png";
        files.set(files.add(flag, w.png), render_png(fig, t.table, w.png));
        break;  // one figure per table: its file
      }
    }
    out.push_back(w);
  }
  files.commit();
  return out;
}

void check_experiment_files(const lab::ExperimentSpec& spec, const std::string& csv_dir,
                            const std::string& png_dir, const std::string& flag) {
  check_output_directory(flag, csv_dir);
  if (!png_dir.empty() && png_dir != csv_dir) check_output_directory(flag, png_dir);
  OutputSet files;  // declared only: add() checks each target, nothing is set
  for (const lab::Figure& fig : spec.figures) {
    const std::string stem = table_stem(spec.name, fig.table);
    files.add(flag, csv_dir + "/" + stem + ".csv");
    if (!png_dir.empty()) files.add(flag, png_dir + "/" + stem + ".png");
  }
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

}  // namespace lookahead::lab
