// `lookahead sweep`: every grid point x seed runs as the command itself would
// run it (the cell's numbers equal a direct run's), the summary's quantiles
// follow from the cells, a rerun reuses the finished cells (also after the
// sweep is killed by PID mid-way), and a malformed sweep file is refused
// naming the file, the line and the key before any cell runs.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>

#include "../test_support.hpp"
#include "cli_test_support.hpp"

using namespace lookahead;
using lookahead::test::cli_tmp_dir;
using lookahead::test::contains;
using lookahead::test::run_cli;
namespace fs = std::filesystem;

namespace {

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path p = cli_tmp_dir("sweep") / name;
  std::ofstream(p) << text;
  return p;
}

test::CliRun sweep(const fs::path& file, const fs::path& out, const std::string& tag,
                   const std::string& extra = " --no-plot --quiet") {
  return run_cli("sweep --config '" + file.string() + "' --out '" + out.string() + "'" + extra, tag,
                 "sweep");
}

nlohmann::json read_json(const fs::path& p) {
  return nlohmann::json::parse(read_text_file(p.string()));
}

// The columns of summary.csv that do not measure time.
std::vector<std::vector<double>> numbers_of(const fs::path& csv) {
  const CsvTable t = read_csv(csv.string());
  std::vector<std::vector<double>> rows;
  for (const auto& r : t.rows) {
    std::vector<double> kept;
    for (std::size_t c = 0; c < t.header.size(); ++c)
      if (t.header[c].find("seconds") == std::string::npos) kept.push_back(r[c]);
    rows.push_back(kept);
  }
  return rows;
}

const char* const kDynaSweep = R"(command = "dyna"
seeds = [0, 1, 2]
[base]
map = "4x4"
agent = "dyna"
episodes = 100
explore = "optimistic"
[grid]
planning = [0, 10]
)";

}  // namespace

BOOST_AUTO_TEST_SUITE(cli_sweep)

BOOST_AUTO_TEST_CASE(a_grid_of_two_keys_draws_its_figure) {
  // The figure's ticks join a point's values; a comma there once made the
  // figure's table refuse the label, and the whole summary with it.
  const fs::path file = write_file("two_keys.toml", R"(command = "dyna"
seeds = [0]
[base]
map = "4x4"
agent = "dyna"
episodes = 30
[grid]
planning = [0, 5]
alpha = [0.5]
)");
  const fs::path out = cli_tmp_dir("sweep") / "two_keys";
  fs::remove_all(out);
  const auto r = sweep(file, out, "two_keys", " --quiet");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  BOOST_TEST(fs::is_regular_file(out / "summary.png"));
  BOOST_TEST(read_json(out / "summary.json")["points"].size() == 2u);
}

BOOST_AUTO_TEST_CASE(every_cell_is_the_command_run_directly_and_the_summary_follows) {
  const fs::path file = write_file("dyna.toml", kDynaSweep);
  const fs::path out = cli_tmp_dir("sweep") / "dyna";
  fs::remove_all(out);
  const auto r = sweep(file, out, "dyna", " --quiet");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  for (const char* f :
       {"summary.csv", "cells.csv", "summary.json", "summary.png", ".lookahead-sweep"})
    BOOST_TEST(fs::is_regular_file(out / f), f);
  const nlohmann::json s = read_json(out / "summary.json");
  BOOST_TEST(s["metric"] == "first_optimal_episode_median");
  BOOST_REQUIRE_EQUAL(s["points"].size(), 2u);
  // Point 1 (planning 10), seed 2, run as a user would type it.
  const fs::path direct = cli_tmp_dir("sweep") / "direct.json";
  const auto d = run_cli(
      "dyna --map 4x4 --agent dyna --episodes 100 --explore optimistic "
      "--planning 10 --seeds 1 --seed 2 --quiet --json '" +
          direct.string() + "'",
      "direct", "sweep");
  BOOST_REQUIRE_MESSAGE(d.code == 0, d.err);
  const nlohmann::json one = read_json(direct);
  const auto& seeds = s["points"][1]["seeds"];
  BOOST_TEST(seeds[2]["seed"] == 2);
  BOOST_TEST(seeds[2]["value"].get<double>() == one["first_optimal_episode_median"].get<double>());
  // The median of three is the middle value; the quartiles interpolate.
  for (const auto& p : s["points"]) {
    std::vector<double> v;
    for (const auto& c : p["seeds"]) v.push_back(c["value"].get<double>());
    std::sort(v.begin(), v.end());
    BOOST_TEST(p["median"].get<double>() == v[1]);
    BOOST_TEST(p["q1"].get<double>() == (v[0] + v[1]) / 2);
    BOOST_TEST(p["q3"].get<double>() == (v[1] + v[2]) / 2);
    BOOST_TEST(p["reached"] == 3);
  }
  // Planning helps on the lake: fewer episodes to the optimal policy.
  BOOST_TEST(s["points"][1]["median"].get<double>() < s["points"][0]["median"].get<double>());
}

BOOST_AUTO_TEST_CASE(a_rerun_reuses_finished_cells_and_a_changed_point_runs_again) {
  const fs::path file = write_file("rerun.toml", kDynaSweep);
  const fs::path out = cli_tmp_dir("sweep") / "rerun";
  fs::remove_all(out);
  BOOST_REQUIRE(sweep(file, out, "rerun1").code == 0);
  const auto first = numbers_of(out / "summary.csv");
  const auto again = sweep(file, out, "rerun2", " --no-plot");
  BOOST_REQUIRE_MESSAGE(again.code == 0, again.err);
  BOOST_TEST(contains(again.err, "6 finished by an earlier run"), again.err);
  BOOST_TEST(numbers_of(out / "summary.csv") == first);
  std::string changed = kDynaSweep;
  changed.replace(changed.find("[0, 10]"), 7, "[0, 20]");
  write_file("rerun.toml", changed);
  const auto third = sweep(file, out, "rerun3", " --no-plot");
  BOOST_REQUIRE_MESSAGE(third.code == 0, third.err);
  BOOST_TEST(contains(third.err, "3 finished by an earlier run"), third.err);
  BOOST_TEST(read_json(out / "summary.json")["cells_run"] == 3);
}

BOOST_AUTO_TEST_CASE(a_muzero_sweep_merges_the_grid_into_the_configuration) {
  const fs::path config = write_file("tiny.toml", test::kTinyMuzeroConfig);
  const fs::path file = write_file("muzero.toml",
                                   "command = \"muzero train\"\nseeds = [1, 2]\n"
                                   "metric = \"best_eval_mean_return\"\n[base]\n"
                                   "config = \"" +
                                       config.string() +
                                       "\"\n[grid.replay]\n"
                                       "priority_alpha = [0.0, 0.5]\n");
  const fs::path out = cli_tmp_dir("sweep") / "muzero";
  fs::remove_all(out);
  const auto r = sweep(file, out, "muzero");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  const std::string cfg = read_text_file((out / "cells" / "p1-s2" / "config.toml").string());
  BOOST_TEST(contains(cfg, "priority_alpha = 0.5"), cfg);
  BOOST_TEST(contains(cfg, "latent_size = 8"), cfg);
  BOOST_TEST(fs::is_regular_file(out / "cells" / "p1-s2" / "run" / "checkpoint.bin"));
  const fs::path direct = cli_tmp_dir("sweep") / "muzero-direct";
  fs::remove_all(direct);
  const auto d = run_cli("muzero train --seed 2 --quiet --config '" +
                             (out / "cells" / "p1-s2" / "config.toml").string() + "' --out '" +
                             direct.string() + "' --json '" + (direct / "s.json").string() + "'",
                         "muzero-direct", "sweep");
  BOOST_REQUIRE_MESSAGE(d.code == 0, d.err);
  const nlohmann::json s = read_json(out / "summary.json");
  BOOST_TEST(s["points"][1]["seeds"][1]["value"].get<double>() ==
             read_json(direct / "s.json")["best_eval_mean_return"].get<double>());
}

BOOST_AUTO_TEST_CASE(a_malformed_sweep_file_is_refused_before_any_cell_runs) {
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"command = \"train\"\nseeds = [1]\n", "line 1: command: unknown command 'train'"},
      {"command = \"dyna\"\nseeds = [1, 2, 1]\n", "line 2: seeds: 1 is listed twice"},
      {"command = \"dyna\"\nseeds = [1]\ncolour = 1\n", "line 3: unknown key 'colour'"},
      {"command = \"dyna\"\nseeds = [1]\n[grid]\n", "[grid] is empty"},
      {"command = \"dyna\"\nseeds = [1]\n[grid]\nplanning = []\n",
       "line 4: grid.planning: the list of values is empty"},
      {"command = \"dyna\"\nseeds = [1]\n[base]\nplaning = 3\n",
       "line 4: base.planing: 'dyna' has no flag --planing"},
      {"command = \"dyna\"\nseeds = [1]\n[grid]\nplanning = [1, -3]\n",
       "line 4: grid point 'planning=-3': --planning: -3 is out of range"},
      {"command = \"dyna\"\nseeds = [1]\n[base]\nseed = 3\n", "line 4: base.seed: the sweep sets"},
      {"command = \"muzero train\"\nseeds = [1]\n[grid.replay]\nbogus = [3]\n",
       "line 4: grid point 'replay.bogus=3': its configuration: unknown key 'replay.bogus'"},
      {"command = \"dyna\"\nseeds = { from = 3, to = 1 }\n", "line 2: seeds: 'to' is below"},
      {"command = \"dyna\"\n", "'seeds' is missing"},
  };
  const fs::path out = cli_tmp_dir("sweep") / "never";
  fs::remove_all(out);
  int i = 0;
  for (const auto& c : cases) {
    const fs::path file = write_file("bad" + std::to_string(i) + ".toml", c.text);
    const auto r = sweep(file, out, "bad" + std::to_string(i++));
    BOOST_TEST_CONTEXT(c.text) {
      BOOST_TEST(r.code == 2);
      BOOST_TEST(contains(r.err, "error: " + file.string()), r.err);
      BOOST_TEST(contains(r.err, c.expect), r.err);
      BOOST_TEST(!fs::exists(out));
    }
  }
}

BOOST_AUTO_TEST_CASE(a_directory_of_other_files_is_refused_and_a_failed_cell_is_named) {
  const fs::path mine = cli_tmp_dir("sweep") / "mine";
  fs::remove_all(mine);
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "keep me\n";
  const fs::path file = write_file("ok.toml", kDynaSweep);
  const auto r = sweep(file, mine, "mine");
  BOOST_TEST(r.code == 2);
  BOOST_TEST(contains(r.err, "holds 'notes.txt'"), r.err);
  BOOST_TEST(read_text_file((mine / "notes.txt").string()) == "keep me\n");

  // An agent name only the command itself checks: the cell fails, the run
  // names it and writes no summary.
  const fs::path bad =
      write_file("failing.toml", "command = \"dyna\"\nseeds = [4]\n[base]\nagent = \"nope\"\n");
  const fs::path out = cli_tmp_dir("sweep") / "failing";
  fs::remove_all(out);
  const auto f = sweep(bad, out, "failing");
  BOOST_TEST(f.code == 2);
  BOOST_TEST(contains(f.err, "cell p0-s4 (all, seed 4, rank 0)"), f.err);
  BOOST_TEST(contains(f.err, "unknown agent 'nope'"), f.err);
  BOOST_TEST(!fs::exists(out / "summary.csv"));
}

BOOST_AUTO_TEST_CASE(a_sweep_killed_mid_way_resumes_to_the_same_summary) {
  // Six cells of about half a second each, one at a time.
  const char* const text = R"(command = "search"
seeds = [1, 2, 3]
[base]
algorithm = "uct"
episodes = 1
max-steps = 150
exploration = 30
[grid]
simulations = [1500, 2000]
)";
  const fs::path file = write_file("kill.toml", text);
  const fs::path whole = cli_tmp_dir("sweep") / "whole", killed = cli_tmp_dir("sweep") / "killed";
  fs::remove_all(whole);
  fs::remove_all(killed);
  BOOST_REQUIRE(sweep(file, whole, "whole", " --no-plot --quiet --jobs 1").code == 0);

  const char* cli = std::getenv("LOOKAHEAD_CLI");
  const fs::path pid_file = cli_tmp_dir("sweep") / "kill.pid";
  const std::string cmd = test::quote(cli) + " sweep --config " + test::quote(file.string()) +
                          " --out " + test::quote(killed.string()) +
                          " --no-plot --quiet --jobs 1 >/dev/null 2>&1 & echo $! > " +
                          test::quote(pid_file.string());
  BOOST_REQUIRE(std::system(cmd.c_str()) == 0);
  const pid_t pid = std::stoi(read_text_file(pid_file.string()));
  const auto done = [&] {
    int n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(killed / "cells", ec))
      n += e.path().extension() == ".done";
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (done() < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  BOOST_REQUIRE(::kill(pid, SIGKILL) == 0);
  const int finished = done();
  BOOST_TEST_MESSAGE("killed after " << finished << " cells");
  BOOST_TEST(finished >= 2);
  BOOST_TEST(finished < 6);
  BOOST_TEST(!fs::exists(killed / "summary.csv"));

  const auto r = sweep(file, killed, "resumed", " --no-plot --jobs 1");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  BOOST_TEST(contains(r.err, "finished by an earlier run"), r.err);
  BOOST_TEST(numbers_of(killed / "summary.csv") == numbers_of(whole / "summary.csv"));
  BOOST_TEST(numbers_of(killed / "cells.csv") == numbers_of(whole / "cells.csv"));
}

BOOST_AUTO_TEST_SUITE_END()
