// `lookahead dyna`: the JSON summary and the per-episode CSV agree with each
// other and with the medians, runs do not depend on threads, and bad input is
// one line with exit code 2 and no output file.
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>

#include "cli_test_support.hpp"

namespace fs = std::filesystem;
using namespace lookahead;

namespace {

using Run = test::CliRun;
using test::quote;
fs::path tmp_dir() {
  return test::cli_tmp_dir("dyna");
}
Run run_cli(const std::string& args, const std::string& tag) {
  return test::run_cli(args, tag, "dyna");
}

std::string path(const std::string& name) {
  return (tmp_dir() / name).string();
}

}  // namespace

BOOST_AUTO_TEST_SUITE(cli_dyna)

BOOST_AUTO_TEST_CASE(summary_and_episodes_agree) {
  const std::string csv = path("optimistic.csv");
  const std::string json = path("optimistic.json");
  const Run r = run_cli(
      "dyna --map 8x8 --agent dyna --planning 10 --episodes 120 --seeds 5 "
      "--explore optimistic --csv " +
          quote(csv) + " --json " + quote(json),
      "optimistic");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(r.out.find("N1 (first goal)") != std::string::npos);
  const auto j = nlohmann::json::parse(read_text_file(json));
  for (const char* key : {"agent", "map", "slippery", "episodes", "seeds", "n1_median", "n2_median",
                          "first_optimal_episode_median", "updates_to_optimal_median",
                          "final_success_probability_median", "updates_per_second", "wall_seconds"})
    BOOST_TEST(j.contains(key), "missing " << key);
  BOOST_TEST(j["agent"] == "dyna");
  BOOST_TEST(j["slippery"] == false);
  BOOST_TEST(j["shortest_path"] == 14);
  BOOST_TEST(j["final_success_probability_median"].get<double>() == 1.0);
  BOOST_TEST(j["updates_per_second"].get<double>() > 0.0);

  const CsvTable t = read_csv(csv);
  BOOST_TEST_REQUIRE(t.rows.size() == 600u);
  BOOST_TEST((t.header == std::vector<std::string>{"seed", "episode", "steps", "return", "success",
                                                   "updates", "greedy_success", "greedy_optimal",
                                                   "changing_updates"}));
  // N1 per seed from the CSV; the median of 5 is the third smallest.
  std::vector<double> n1;
  for (int seed = 0; seed < 5; ++seed)
    for (const auto& row : t.rows)
      if (row[0] == seed && row[4] == 1.0) {
        n1.push_back(row[1]);
        break;
      }
  BOOST_TEST_REQUIRE(n1.size() == 5u);
  std::sort(n1.begin(), n1.end());
  BOOST_TEST(j["n1_median"].get<double>() == n1[2]);
}

BOOST_AUTO_TEST_CASE(threads_do_not_change_the_results) {
  const std::string args =
      "dyna --map 4x4 --slippery --agent dyna-stoch-expected --planning 5 --episodes 80 --seeds 4 "
      "--explore epsilon-exp --shaping potential --quiet --csv ";
  const Run one = run_cli(args + quote(path("t1.csv")) + " --threads 1", "t1");
  const Run two = run_cli(args + quote(path("t2.csv")) + " --threads 2", "t2");
  BOOST_TEST_REQUIRE(one.code == 0, one.err);
  BOOST_TEST_REQUIRE(two.code == 0, two.err);
  BOOST_TEST(read_text_file(path("t1.csv")) == read_text_file(path("t2.csv")));
}

BOOST_AUTO_TEST_CASE(never_is_null_and_no_limit_is_accepted) {
  // Greedy with first-index ties would be stuck; Q-learning with epsilon 0.1 and
  // 3 episodes practically never reaches the 8x8 goal.
  const std::string json = path("never.json");
  const Run r = run_cli(
      "dyna --agent q --episodes 3 --seeds 1 --time-limit none --quiet --json " + quote(json),
      "never");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const auto j = nlohmann::json::parse(read_text_file(json));
  BOOST_TEST(j["time_limit"].is_null());
  BOOST_TEST(j["first_optimal_episode_median"].is_null());
  BOOST_TEST(j["updates_to_optimal_median"].is_null());
}

BOOST_AUTO_TEST_CASE(time_aware_agent_reports_the_optimum_within_the_limit) {
  const std::string json = path("time_aware.json");
  const Run r = run_cli(
      "dyna --map 4x4 --slippery --agent time-aware --episodes 200 --seeds 3 "
      "--json " +
          quote(json),
      "time_aware");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(r.out.find("optimal = the best success probability within the limit") !=
             std::string::npos);
  const auto j = nlohmann::json::parse(read_text_file(json));
  BOOST_TEST(j["agent"] == "time-aware");
  BOOST_TEST(j["time_limit"] == 100);
  const double best = j["optimal_success_probability"].get<double>();
  BOOST_TEST(best == 0.744190, boost::test_tools::tolerance(1e-6 / 0.744190));
  const double got = j["final_success_probability_median"].get<double>();
  BOOST_TEST(got > 0.7);
  BOOST_TEST(got <= best + 1e-12);
}

BOOST_AUTO_TEST_CASE(bad_input_is_one_line_and_exit_2) {
  const std::string json = path("bad.json");
  fs::remove(json);
  const std::pair<const char*, const char*> cases[] = {
      {"--agent sarsa", "unknown agent 'sarsa' (valid: q, dyna"},
      {"--explore softmax", "unknown exploration 'softmax' (valid: greedy"},
      {"--shaping distance", "unknown shaping 'distance' (valid: none, potential"},
      {"--planning -1", "--planning: -1 is out of range [0, 100000]"},
      {"--alpha 2", "--alpha: 2 is out of range"},
      {"--time-limit 0", "--time-limit: 0 is out of range [1, 100000] (N, none or registered)"},
      {"--map /nonexistent/lake.txt", "/nonexistent/lake.txt"},
      {"--planning-schedule cubic", "unknown schedule 'cubic'"},
      {"--maze labyrinth",
       "unknown maze 'labyrinth' (valid: dyna-maze, blocking-maze, "
       "shortcut-maze, dyna-maze-k<k>"},
      {"--maze dyna-maze --slippery", "maze = dyna-maze: mazes are deterministic"},
      {"--planning-confidence -2", "--planning-confidence: -2"},
      {"--agent ps --planning-confidence 3", "needs a dyna agent, not ps"},
      {"--run-to-empty", "run_to_empty needs a prioritized-sweeping agent, not dyna"},
      {"--agent ps --run-to-empty --theta 0", "theta = 0 must be > 0 with run_to_empty"},
      {"--agent time-aware --time-limit none", "agent time-aware plans over the steps left"},
      {"--agent time --map 4x4", "ps-stoch, time-aware)"},
  };
  int i = 0;
  for (const auto& [flags, text] : cases) {
    const Run r =
        run_cli(std::string("dyna --episodes 2 --seeds 1 ") + flags + " --json " + quote(json),
                "bad" + std::to_string(i++));
    BOOST_TEST(r.code == 2, flags);
    BOOST_TEST(r.err.find(text) != std::string::npos, flags << ": " << r.err);
    BOOST_TEST(std::count(r.err.begin(), r.err.end(), '\n') == 1, flags << ": " << r.err);
    BOOST_TEST(!fs::exists(json), flags);
  }
}

BOOST_AUTO_TEST_CASE(mazes_by_name) {
  // Figure 8.2's maze: Dyna-Q n = 50 has the 14-step path within 20 episodes.
  const std::string json = path("maze.json");
  const Run r = run_cli(
      "dyna --maze dyna-maze --agent dyna --planning 50 --episodes 20 --seeds 3 "
      "--quiet --json " +
          quote(json),
      "maze");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const auto j = nlohmann::json::parse(read_text_file(json));
  BOOST_TEST(j["map"] == "dyna-maze");
  BOOST_TEST(j["maze"] == "dyna-maze");
  BOOST_TEST(j["shortest_path"] == 14);
  BOOST_TEST(j["time_limit"].is_null());
  BOOST_TEST(j["optimal_seeds"].get<int>() == 3);
  // The scaled mazes of Example 8.4 and the changing ones are names too.
  const std::pair<const char*, int> mazes[] = {
      {"dyna-maze-k2", 27}, {"blocking-maze", 10}, {"shortcut-maze", 16}};
  for (const auto& [maze, shortest] : mazes) {
    const std::string jm = path(std::string(maze) + ".json");
    const Run m =
        run_cli(std::string("dyna --maze ") + maze +
                    " --agent dyna-plus --episodes 3 --seeds 1 --quiet --json " + quote(jm),
                maze);
    BOOST_TEST_REQUIRE(m.code == 0, m.err);
    const auto jj = nlohmann::json::parse(read_text_file(jm));
    BOOST_TEST(jj["map"] == maze);
    BOOST_TEST(jj["shortest_path"].get<int>() == shortest, maze);  // of the first layout
  }
}

BOOST_AUTO_TEST_CASE(planning_by_model_confidence) {
  const std::string json = path("confidence.json");
  const Run r = run_cli(
      "dyna --agent dyna --planning 10 --planning-confidence 3 --explore "
      "optimistic --episodes 60 --seeds 2 --quiet --json " +
          quote(json),
      "confidence");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const auto j = nlohmann::json::parse(read_text_file(json));
  BOOST_TEST(j["planning_confidence"]["confirmations"] == 3);
  BOOST_TEST(j["planning_confidence"]["max_steps"] == 10);
  BOOST_TEST(j["optimal_seeds"].get<int>() == 2);
}

BOOST_AUTO_TEST_CASE(the_planning_experiment_writes_its_tables) {
  const std::string dir = path("experiment");
  const Run r = run_cli(
      "experiment dyna-planning --profile tiny --no-plot --quiet --out " + quote(dir), "exp");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const CsvTable per_n = read_csv(dir + "/dyna-planning-n.csv");
  BOOST_TEST_REQUIRE(per_n.rows.size() == 4u);
  const auto n1 = per_n.column_values("n1_median");
  const auto n2 = per_n.column_values("n2_median");
  // Before the first goal Q stays 0 whatever n is, and acting draws from its own
  // stream, so N1 is the same for every n; planning shortens N2.
  for (const double v : n1) BOOST_TEST(v == n1[0]);
  BOOST_TEST(n2[3] < n2[0]);
  const CsvTable curves = read_csv(dir + "/dyna-planning.csv");
  BOOST_TEST(curves.rows.size() == 1000u);  // the tiny profile's episodes
  BOOST_TEST(curves.has_column("greedy_success_n50"));
}

BOOST_AUTO_TEST_SUITE_END()
