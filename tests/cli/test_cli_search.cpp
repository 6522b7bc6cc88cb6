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

BOOST_AUTO_TEST_CASE(bad_input_exits_2) {
  for (const char* args : {"search --algorithm alphabeta", "search --env pendulum",
                           "search --episodes 0", "search --simulations 0"}) {
    const test::CliRun r = test::run_cli(args, "search_bad", "search");
    BOOST_TEST_CONTEXT(args) {
      BOOST_TEST(r.code == 2);
      BOOST_TEST(r.err.rfind("lookahead: error: ", 0) == 0u, r.err);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
