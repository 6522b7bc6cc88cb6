#include "experiment_output.hpp"

#include <sstream>

#include <lookahead/dynamics/csv.hpp>

#include <lookahead/mpc/experiments.hpp>
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
#include <lookahead/rl/tabular/dyna_runner.hpp>
#endif
#ifdef LOOKAHEAD_HAVE_RL_SEARCH
#include <lookahead/rl/search/experiments.hpp>
#endif
#ifdef LOOKAHEAD_HAVE_RL_MUZERO
#include <lookahead/rl/muzero/experiments.hpp>
#endif

#include "cli_util.hpp"

namespace lookahead::cli {

std::vector<ExperimentFamily> experiment_families() {
  std::vector<ExperimentFamily> f;
  f.push_back({"mpc", mpc_experiment_names(), run_mpc_experiment, mpc_experiment_params});
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
  f.push_back(
      {"dyna", rl::dyna_experiment_names(), rl::run_dyna_experiment, rl::dyna_experiment_params});
#endif
#ifdef LOOKAHEAD_HAVE_RL_SEARCH
  f.push_back({"search", search::search_experiment_names(), search::run_search_experiment,
               search::search_experiment_params});
#endif
#ifdef LOOKAHEAD_HAVE_RL_MUZERO
  f.push_back({"muzero", muzero::muzero_experiment_names(), muzero::run_muzero_experiment,
               muzero::muzero_experiment_params});
#endif
  return f;
}

std::optional<Figure> experiment_figure(const std::string& name, const std::string& suffix) {
  if (auto f = mpc_figure(name, suffix)) return f;
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
  if (auto f = dyna_figure(name, suffix)) return f;
#endif
#ifdef LOOKAHEAD_HAVE_RL_SEARCH
  if (auto f = search_figure(name, suffix)) return f;
#endif
#ifdef LOOKAHEAD_HAVE_RL_MUZERO
  if (auto f = muzero_figure(name, suffix)) return f;
#endif
  return std::nullopt;
}

std::string table_stem(const std::string& name, const std::string& suffix) {
  return suffix.empty() ? name : name + "-" + suffix;
}

std::vector<WrittenTable> write_experiment_files(const ExperimentResult& e,
                                                 const std::string& csv_dir,
                                                 const std::string& png_dir) {
  std::vector<WrittenTable> out;
  for (const auto& t : e.tables) {
    const std::string stem = table_stem(e.name, t.suffix);
    WrittenTable w;
    w.csv = csv_dir + "/" + stem + ".csv";
    write_output(w.csv, to_csv(t.table));
    if (!png_dir.empty()) {
      if (const auto fig = experiment_figure(e.name, t.suffix)) {
        w.png = png_dir + "/" + stem + ".png";
        plot_png(*fig, w.csv, w.png);
      }
    }
    out.push_back(w);
  }
  return out;
}

std::string describe_experiment(const ExperimentResult& e, const std::vector<WrittenTable>& files) {
  std::ostringstream os;
  os << e.name << ": " << e.question << "\n";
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
    if (!f.verdict.empty()) os << " [" << f.verdict << ": " << f.claim << "]";
    os << "\n";
  }
  return os.str();
}

}  // namespace lookahead::cli
