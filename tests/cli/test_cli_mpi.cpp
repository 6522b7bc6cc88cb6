// `mpirun -n 2 lookahead report ...` (dist/): the cells run on the worker
// rank and the report equals the single-process one, timings aside; a
// refused output ends every rank at once. ctest sets LOOKAHEAD_MPIEXEC.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <boost/test/unit_test.hpp>

#include <lookahead/dynamics/csv.hpp>

#include "../test_support.hpp"
#include "cli_test_support.hpp"

using namespace lookahead;
using lookahead::test::cli_tmp_dir;
using lookahead::test::contains;
using lookahead::test::run_cli;
namespace fs = std::filesystem;

namespace {

// `mpirun -n <ranks> --oversubscribe lookahead <args>`.
test::CliRun run_mpi(int ranks, const std::string& args, const std::string& tag) {
  const char* mpiexec = std::getenv("LOOKAHEAD_MPIEXEC");
  BOOST_REQUIRE_MESSAGE(mpiexec, "LOOKAHEAD_MPIEXEC is not set (ctest sets it)");
  return run_cli(args, tag, "mpi",
                 test::quote(mpiexec) + " -n " + std::to_string(ranks) + " --oversubscribe");
}

bool is_timing(const std::string& column) {
  for (const char* w : {"wall", "_us", "seconds", "_s", "per_s", "time", "speedup", "ms_"})
    if (column.find(w) != std::string::npos) return true;
  return false;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(cli_mpi)

BOOST_AUTO_TEST_CASE(a_report_on_two_ranks_equals_the_single_process_report) {
  const fs::path one = cli_tmp_dir("mpi") / "one", two = cli_tmp_dir("mpi") / "two";
  fs::remove_all(one);
  fs::remove_all(two);
  const std::string only = " --profile tiny --quiet --only mpc-init,mpc-episode,muzero-agents";
  const auto a = run_cli("report --out '" + one.string() + "'" + only, "one", "mpi");
  BOOST_REQUIRE_MESSAGE(a.code == 0, a.err);
  const auto b = run_mpi(2, "report --out '" + two.string() + "'" + only, "two");
  BOOST_REQUIRE_MESSAGE(b.code == 0, b.err);
  BOOST_TEST(!fs::exists(cli_tmp_dir("mpi") / ".two.cells"));
  int tables = 0;
  for (const auto& e : fs::directory_iterator(one / "data")) {
    if (e.path().extension() != ".csv") continue;
    ++tables;
    BOOST_TEST_CONTEXT(e.path().filename().string()) {
      const CsvTable x = read_csv(e.path().string());
      const CsvTable y = read_csv((two / "data" / e.path().filename()).string());
      BOOST_TEST(x.header == y.header, boost::test_tools::per_element());
      BOOST_TEST(x.labels == y.labels, boost::test_tools::per_element());
      BOOST_REQUIRE_EQUAL(x.rows.size(), y.rows.size());
      for (std::size_t r = 0; r < x.rows.size(); ++r)
        for (std::size_t c = 0; c < x.header.size(); ++c) {
          if (is_timing(x.header[c])) continue;
          const double u = x.rows[r][c], v = y.rows[r][c];
          BOOST_TEST(((std::isnan(u) && std::isnan(v)) || u == v), x.header[c] << " row " << r);
        }
    }
  }
  BOOST_TEST(tables >= 5);
}

BOOST_AUTO_TEST_CASE(an_experiment_on_three_ranks_equals_the_single_process_run) {
  const fs::path one = cli_tmp_dir("mpi") / "ex-one", three = cli_tmp_dir("mpi") / "ex-three";
  fs::remove_all(one);
  fs::remove_all(three);
  const std::string args = "experiment muzero-ablation --profile tiny --quiet --no-plot --out ";
  const auto a = run_cli(args + "'" + one.string() + "'", "ex-one", "mpi");
  BOOST_REQUIRE_MESSAGE(a.code == 0, a.err);
  const auto b = run_mpi(3, args + "'" + three.string() + "'", "ex-three");
  BOOST_REQUIRE_MESSAGE(b.code == 0, b.err);
  const CsvTable x = read_csv((one / "muzero-ablation.csv").string());
  const CsvTable y = read_csv((three / "muzero-ablation.csv").string());
  BOOST_TEST(x.labels == y.labels, boost::test_tools::per_element());
  for (const char* column : {"final_median", "auc_median", "solved_fraction"})
    BOOST_TEST(x.column_values(column) == y.column_values(column), column);
}

BOOST_AUTO_TEST_CASE(a_sweep_on_two_ranks_equals_the_single_process_sweep) {
  const fs::path file = cli_tmp_dir("mpi") / "sweep.toml";
  std::ofstream(file) << "command = \"dyna\"\nseeds = [0, 1]\n[base]\nmap = \"4x4\"\n"
                         "agent = \"dyna\"\nepisodes = 100\nexplore = \"optimistic\"\n"
                         "[grid]\nplanning = [0, 10]\n";
  const fs::path one = cli_tmp_dir("mpi") / "sweep-one", two = cli_tmp_dir("mpi") / "sweep-two";
  fs::remove_all(one);
  fs::remove_all(two);
  const std::string args = "sweep --quiet --no-plot --config '" + file.string() + "' --out ";
  const auto a = run_cli(args + "'" + one.string() + "'", "sweep-one", "mpi");
  BOOST_REQUIRE_MESSAGE(a.code == 0, a.err);
  const auto b = run_mpi(2, args + "'" + two.string() + "'", "sweep-two");
  BOOST_REQUIRE_MESSAGE(b.code == 0, b.err);
  for (const char* name : {"summary.csv", "cells.csv"}) {
    const CsvTable x = read_csv((one / name).string());
    const CsvTable y = read_csv((two / name).string());
    BOOST_TEST(x.labels == y.labels, boost::test_tools::per_element());
    BOOST_REQUIRE_EQUAL(x.rows.size(), y.rows.size());
    for (std::size_t r = 0; r < x.rows.size(); ++r)
      for (std::size_t c = 0; c < x.header.size(); ++c)
        if (!is_timing(x.header[c]))
          BOOST_TEST(x.rows[r][c] == y.rows[r][c], name << " " << x.header[c] << " row " << r);
  }
  BOOST_TEST(read_text_file((two / "summary.json").string()).find("\"ranks\": 2") !=
             std::string::npos);
}

// The log without its wall-time column.
std::vector<std::vector<double>> log_numbers(const fs::path& run) {
  const CsvTable t = read_csv((run / "log.csv").string());
  std::vector<std::vector<double>> rows;
  for (const auto& r : t.rows) {
    std::vector<double> kept;
    for (std::size_t c = 0; c < t.header.size(); ++c)
      if (!is_timing(t.header[c])) kept.push_back(std::isnan(r[c]) ? -12345.0 : r[c]);
    rows.push_back(kept);
  }
  return rows;
}

BOOST_AUTO_TEST_CASE(muzero_self_play_on_actor_ranks_equals_the_single_process_run) {
  const fs::path dir = cli_tmp_dir("mpi");
  const fs::path config = dir / "tiny.toml", rounds = dir / "tiny-rounds.toml";
  std::ofstream(config) << test::kTinyMuzeroConfig;
  std::ofstream(rounds) << test::kTinyMuzeroConfig << "[selfplay]\nepisodes_per_round = 2\n";
  const auto train = [&](const fs::path& cfg, const std::string& name, int ranks) {
    const fs::path out = dir / name;
    fs::remove_all(out);
    const std::string args = "muzero train --quiet --config '" + cfg.string() + "' --out '" +
                             out.string() + "' --json '" + (dir / (name + ".json")).string() + "'";
    const auto r = ranks == 1 ? run_cli(args, name, "mpi") : run_mpi(ranks, args, name);
    BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
    return out;
  };
  // One actor plays every episode: the serial loop, bit for bit.
  const fs::path one = train(config, "mz-one", 1), two = train(config, "mz-two", 2);
  BOOST_TEST(log_numbers(one) == log_numbers(two));
  // Two actors: rounds of two episodes, as the same rounds in one process.
  const fs::path local = train(rounds, "mz-rounds", 1), three = train(config, "mz-three", 3);
  BOOST_TEST(log_numbers(local) == log_numbers(three));
  BOOST_TEST(log_numbers(local) != log_numbers(one));
  const std::string json = read_text_file((dir / "mz-three.json").string());
  BOOST_TEST(contains(json, "\"actors\": 2"), json);
  BOOST_TEST(contains(json, "\"episodes_per_round\": 2"), json);
  BOOST_TEST(contains(read_text_file((three / "run.toml").string()), "episodes_per_round = 2"));
  // eval rebuilds the run with its round size (the checkpoint would not match otherwise).
  const auto e =
      run_cli("muzero eval --episodes 2 --checkpoint '" + three.string() + "'", "mz-eval", "mpi");
  BOOST_TEST(e.code == 0, e.err);
  // Resumed on another number of actors, the round size differs: refused by name.
  const auto resumed = run_mpi(2,
                               "muzero train --quiet --resume --config '" + config.string() +
                                   "' --out '" + three.string() + "'",
                               "mz-resume");
  BOOST_TEST(resumed.code == 2);
  BOOST_TEST(contains(resumed.err, "selfplay.episodes_per_round"), resumed.err);
}

BOOST_AUTO_TEST_CASE(a_refused_output_ends_every_rank_with_the_message) {
  const fs::path file = cli_tmp_dir("mpi") / "a-file";
  {
    std::ofstream f(file);
    f << "not a directory\n";
  }
  const auto r = run_mpi(3, "report --profile tiny --quiet --out '" + file.string() + "'", "bad");
  BOOST_TEST(r.code != 0);
  BOOST_TEST(contains(r.err, "--out"), r.err);
  BOOST_TEST(read_text_file(file.string()) == "not a directory\n");
}

BOOST_AUTO_TEST_SUITE_END()
