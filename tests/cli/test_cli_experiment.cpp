// `lookahead experiment <name>` with its own settings: --list-params names
// the keys, --set overrides one (the same keys as [experiment.<name>] in a
// report config), a bad key or value is an error naming "<experiment>.<key>";
// and every key the shipped report config shows (commented) is valid.
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <boost/test/unit_test.hpp>

#include <lookahead/dynamics/csv.hpp>

#include "../test_support.hpp"
#include "cli_test_support.hpp"

using namespace lookahead;
using lookahead::test::cli_tmp_dir;
using lookahead::test::contains;
using lookahead::test::run_cli;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_SUITE(cli_experiment)

BOOST_AUTO_TEST_CASE(list_params_names_every_key_with_its_range) {
  auto r = run_cli("experiment mpc-lqr-iter --list-params", "list_mpc", "experiment");
  BOOST_TEST(r.code == 0, r.err);
  BOOST_TEST(contains(r.out, "lqr_iter"), r.out);
  BOOST_TEST(contains(r.out, "whole numbers in [1, 1000]"), r.out);
  r = run_cli("experiment --list-params search-ucb-c", "list_search", "experiment");
  BOOST_TEST(r.code == 0, r.err);
  for (const char* key : {"  c ", "  c1 ", "  simulations "}) BOOST_TEST(contains(r.out, key), key);
  r = run_cli("experiment dyna-planning --list-params", "list_dyna", "experiment");
  BOOST_TEST(contains(r.out, "planning"), r.out);
  r = run_cli("experiment muzero-ablation --list-params", "list_muzero", "experiment");
  for (const char* key : {"env_steps", "unroll_steps", "td_steps", "temperature", "c1"})
    BOOST_TEST(contains(r.out, key), key);
  // Every experiment has settings to list.
  for (const char* name : {"mpc-init", "mpc-learned", "dyna-maze", "search-trace"}) {
    r = run_cli(std::string("experiment ") + name + " --list-params", name, "experiment");
    BOOST_TEST(r.code == 0, r.err);
    BOOST_TEST(!contains(r.out, "no settings"), r.out);
  }
}

BOOST_AUTO_TEST_CASE(set_overrides_a_sweep) {
  const fs::path dir = cli_tmp_dir("experiment") / "set";
  fs::remove_all(dir);
  auto r = run_cli(
      "experiment mpc-lqr-iter --profile tiny --quiet --no-plot --set lqr_iter=4,2 "
      "--out '" +
          dir.string() + "'",
      "set_mpc", "experiment");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  const CsvTable t = read_csv((dir / "mpc-lqr-iter.csv").string());
  BOOST_TEST(t.column_values("lqr_iter") == (std::vector<double>{4, 2}),
             boost::test_tools::per_element());
  r = run_cli(
      "experiment search-temperature --profile tiny --quiet --no-plot --set "
      "temperature=3,0.1 --set simulations=10 --out '" +
          dir.string() + "'",
      "set_search", "experiment");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  const CsvTable s = read_csv((dir / "search-temperature.csv").string());
  BOOST_TEST(s.column_values("temperature") == (std::vector<double>{0.1, 3}),
             boost::test_tools::per_element());
  // A single setting: the no-model planners at T = 15 instead of 20.
  r = run_cli("experiment mpc-no-model --profile tiny --quiet --no-plot --set horizon=15 --out '" +
                  dir.string() + "'",
              "set_no_model", "experiment");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  const CsvTable m = read_csv((dir / "mpc-no-model.csv").string());
  for (const double h : m.column_values("horizon")) BOOST_TEST(h == 15.0);
}

BOOST_AUTO_TEST_CASE(bad_settings_name_the_key) {
  const auto fails = [](const std::string& args, const std::string& tag,
                        const std::string& message) {
    const auto r = run_cli("experiment " + args + " --profile tiny --quiet --no-plot --out '" +
                               (cli_tmp_dir("experiment") / "bad").string() + "'",
                           tag, "experiment");
    BOOST_TEST(r.code == 2, tag);
    BOOST_TEST(contains(r.err, message), r.err);
  };
  fails("mpc-lqr-iter --set lqr_itr=1", "unknown", "mpc-lqr-iter.lqr_itr: unknown setting");
  fails("mpc-lqr-iter --set lqr_iter=0,5", "range", "mpc-lqr-iter.lqr_iter = 0 is out of range");
  fails("mpc-lqr-iter --set lqr_iter=two", "number",
        "mpc-lqr-iter.lqr_iter: 'two' is not a number");
  fails("mpc-lqr-iter --set lqr_iter", "form", "is not KEY=V1,V2,...");
  fails("mpc-lqr-iter --set lqr_iter=1 --set lqr_iter=2", "twice", "given twice");
  fails("search-ucb-c --set simulations=10,20", "one",
        "search-ucb-c.simulations: takes one number");
  fails("search-temperature --set temperature=0.5", "sweep",
        "search-temperature.temperature: needs at least 2");
  fails("dyna-maze --set planning=5", "none", "dyna-maze.planning: unknown setting");
  fails("muzero-agents --set eval_interval=0", "muzero", "muzero-agents.eval_interval = 0");
  fails("muzero-seeds --set eval_interval=20000", "seeds", "muzero-seeds.eval_interval = 20000");
  fails("muzero-seeds --set keep_best=2", "keep", "muzero-seeds.keep_best");
}

BOOST_AUTO_TEST_CASE(every_key_of_the_shipped_config_is_valid) {
  // Uncomment every "# key = value" line of the shipped config and load it.
  const char* src = std::getenv("LOOKAHEAD_SOURCE_DIR");
  BOOST_REQUIRE(src);
  std::istringstream in(read_text_file(std::string(src) + "/examples/configs/report.toml"));
  std::string text, line;
  int uncommented = 0;
  bool in_section = false;
  while (std::getline(in, line)) {
    in_section = in_section || line.rfind("[experiment.", 0) == 0;
    const bool key_line = line.size() > 2 && line.rfind("# ", 0) == 0 &&
                          std::islower(static_cast<unsigned char>(line[2])) &&
                          line.find(" = ") != std::string::npos;
    if (in_section && key_line) {
      line = line.substr(2);
      ++uncommented;
    }
    text += line + "\n";
  }
  BOOST_TEST(uncommented > 30);
  const fs::path dir = cli_tmp_dir("experiment");
  const fs::path cfg = dir / "every_key.toml";
  fs::remove_all(dir / "every_key");
  write_file_atomic(cfg.string(), text);
  const auto r = run_cli("report --config '" + cfg.string() +
                             "' --profile tiny --quiet --only mpc-init --out '" +
                             (dir / "every_key").string() + "'",
                         "every_key", "experiment");
  BOOST_TEST(r.code == 0, r.err);
}

BOOST_AUTO_TEST_SUITE_END()
