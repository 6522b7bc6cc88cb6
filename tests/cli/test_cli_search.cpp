// `lookahead search`: tree search over the simulator from the command line.
#include <boost/test/unit_test.hpp>

#include <string>

#include <lookahead/dynamics/csv.hpp>

#include "cli_test_support.hpp"

using namespace lookahead;

BOOST_AUTO_TEST_SUITE(cli_search)

BOOST_AUTO_TEST_CASE(puct_balances_cartpole_and_writes_a_summary) {
  const std::string json = (test::cli_tmp_dir("search") / "summary.json").string();
  const test::CliRun r = test::run_cli(
      "search --algorithm puct --simulations 50 --episodes 1 --max-steps 100 --json " +
          test::quote(json),
      "search_ok", "search");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const std::string summary = read_text_file(json);
  // 50 simulations with 50-step rollouts hold the pole for all 100 steps.
  BOOST_TEST(summary.find("\"mean_return\": 100.0") != std::string::npos, summary);
  BOOST_TEST(summary.find("\"move_time_us_mean\"") != std::string::npos);
  BOOST_TEST(r.out.find("mean return 100") != std::string::npos, r.out);
}

BOOST_AUTO_TEST_CASE(summary_has_the_issue_fields_and_tree_reuse) {
  const std::string json = (test::cli_tmp_dir("search") / "reuse.json").string();
  const test::CliRun r = test::run_cli(
      "search --algorithm puct --simulations 50 --episodes 2 --max-steps 60 --reuse-tree "
      "--rollouts-per-leaf 2 --quiet --json " +
          test::quote(json),
      "search_reuse", "search");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const std::string summary = read_text_file(json);
  for (const char* key :
       {"\"algo\": \"puct\"", "\"env\": \"CartPole-v1\"", "\"simulations\": 50", "\"episodes\"",
        "\"mean_return\": 60.0", "\"simulations_per_second\"", "\"move_time_us_median\"",
        "\"reuse_tree\": true", "\"rollouts_per_leaf\": 2"})
    BOOST_TEST(summary.find(key) != std::string::npos, key << " in " << summary);
}

BOOST_AUTO_TEST_CASE(pendulum_with_a_value_file) {
  // A small (poor) value fit is enough to check the wiring; the swing-up
  // itself is tested in rl/search with a proper fit.
  const auto dir = test::cli_tmp_dir("search");
  const std::string value = (dir / "small.value").string();
  const test::CliRun fit = test::run_cli(
      "value-fit --grid 4x3 --horizon 20 --tail-stride 0 --fourier 1 --degree 1 --folds 0 --quiet "
      "--out " +
          test::quote(value),
      "search_value_fit", "search");
  BOOST_TEST_REQUIRE(fit.code == 0, fit.err);
  const std::string json = (dir / "pendulum.json").string();
  const test::CliRun r = test::run_cli(
      "search --env pendulum --value " + test::quote(value) +
          " --torques 3 --init 3.141592653589793,0 --simulations 20 --max-steps 30 --episodes 1 "
          "--reuse-tree --quiet --json " +
          test::quote(json),
      "search_pendulum", "search");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const std::string summary = read_text_file(json);
  BOOST_TEST(summary.find("\"env\": \"Pendulum-v1\"") != std::string::npos, summary);
  BOOST_TEST(summary.find("\"torques\": 3") != std::string::npos, summary);
  BOOST_TEST(summary.find("\"steps\": 30") != std::string::npos, summary);

  // A value file for the wrong world, a missing one, and one for cartpole.
  for (const std::string& args :
       {"search --env pendulum --value " + test::quote((dir / "missing.value").string()),
        "search --env cartpole --value " + test::quote(value),
        "search --env pendulum --value " + test::quote(json),
        "search --env pendulum --value " + test::quote(value) + " --torques 1"}) {
    const test::CliRun bad = test::run_cli(args, "search_value_bad", "search");
    BOOST_TEST_CONTEXT(args) {
      BOOST_TEST(bad.code == 2);
      BOOST_TEST(bad.err.rfind("lookahead: error: ", 0) == 0u, bad.err);
    }
  }
}

BOOST_AUTO_TEST_CASE(bad_input_exits_2) {
  for (const char* args :
       {"search --algorithm alphabeta", "search --env pendulum", "search --episodes 0",
        "search --simulations 0", "search --simulations -5", "search --rollouts-per-leaf 0",
        "search --algorithm puct --simulations 10 --max-steps 0"}) {
    const test::CliRun r = test::run_cli(args, "search_bad", "search");
    BOOST_TEST_CONTEXT(args) {
      BOOST_TEST(r.code == 2);
      BOOST_TEST(r.err.rfind("lookahead: error: ", 0) == 0u, r.err);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
