// The Dyna experiments on the tiny profile: tables, findings that quote only
// recorded numbers, verdicts on the homework's claims, and the behaviour each
// experiment is about (labelled slow: minutes under the sanitizers).
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/lab/experiment.hpp>

#include "lab_test_support.hpp"

using lookahead::Error;
using lookahead::lab::ExperimentProfile;
using lookahead::lab::ExperimentResult;
using lookahead::lab::ExperimentSettings;
using lookahead::test::run_registered;

namespace {

const std::vector<std::string> names{
    "dyna-planning",     "dyna-maze",          "dyna-ps-maze",          "dyna-slippery",
    "dyna-improvements", "dyna-changing-maze", "dyna-slippery-planning"};

ExperimentSettings tiny() {
  ExperimentSettings s;
  s.profile = ExperimentProfile::Tiny;
  s.threads = 2;
  return s;
}

// Every finding: 1 to 3 sentences, each recorded number printed in the text,
// a valid verdict with a claim when it has one.
void check_findings(const ExperimentResult& e) {
  BOOST_TEST_CONTEXT(e.name) {
    BOOST_TEST(e.findings.size() >= 2u);
    BOOST_TEST(e.findings.size() <= 5u);
    for (const auto& f : e.findings) {
      BOOST_TEST_CONTEXT(f.text) {
        lookahead::test::check_quoted_numbers(f);
        // At most three sentences: a full stop followed by a capital starts a new one.
        int breaks = 0;
        for (std::size_t i = 0; i + 2 < f.text.size(); ++i)
          breaks += f.text[i] == '.' && f.text[i + 1] == ' ' && std::isupper(f.text[i + 2]) ? 1 : 0;
        BOOST_TEST(breaks <= 2);
        BOOST_TEST(f.text.back() == '.');
        BOOST_TEST((f.verdict.empty() || f.verdict == "confirms" || f.verdict == "refutes" ||
                    f.verdict == "partly" || f.verdict == "inconclusive"));
        BOOST_TEST(f.verdict.empty() == f.claim.empty());
      }
    }
    for (const auto& t : e.tables) {
      BOOST_TEST(!t.caption.empty());
      BOOST_TEST(!t.table.rows.empty());
    }
  }
}

const lookahead::CsvTable& table(const ExperimentResult& e, const std::string& suffix) {
  return e.table(suffix).table;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(dyna_experiments)

BOOST_AUTO_TEST_CASE(every_experiment_has_tables_and_recorded_findings) {
  std::vector<std::string> registered;
  for (const auto* spec : lookahead::lab::experiments())
    if (spec->family == "dyna") registered.push_back(spec->name);
  std::vector<std::string> expected = names;
  std::sort(expected.begin(), expected.end());
  BOOST_TEST(registered == expected, boost::test_tools::per_element());
  for (const auto& name : names) {
    const ExperimentResult e = run_registered(name, tiny());
    BOOST_TEST(e.name == name);
    BOOST_TEST(!lookahead::lab::find_experiment(name).title.empty());
    check_findings(e);
  }
}

BOOST_AUTO_TEST_CASE(seeds_override_the_profile) {
  ExperimentSettings s = tiny();
  s.seeds = 4;
  const ExperimentResult e = run_registered("dyna-maze", s);
  BOOST_TEST(e.tables.at(0).caption.find("mean over 4 runs") != std::string::npos);
  // The fraction of runs with a 14-step policy counts quarters.
  for (const double v : table(e, "").column_values("optimal_fraction_n50"))
    BOOST_TEST(4 * v == std::round(4 * v));
  s.seeds = -1;
  BOOST_CHECK_THROW(run_registered("dyna-maze", s), Error);
}

BOOST_AUTO_TEST_CASE(dyna_q_plus_finds_the_shortcut_and_dyna_q_does_not) {
  const ExperimentResult e = run_registered("dyna-changing-maze", tiny());
  const auto& sum = table(e, "summary");
  const auto on_new = sum.column_values("greedy_on_new_path");
  const auto after = sum.column_values("reward_after_change");
  BOOST_TEST_REQUIRE(sum.labels.size() == 4u);
  BOOST_TEST(sum.labels[2] == "shortcut-maze dyna-q");
  BOOST_TEST(on_new[2] == 0.0);  // Dyna-Q never looks again
  BOOST_TEST(on_new[3] > 0.5);   // Dyna-Q+ does
  BOOST_TEST(after[3] > after[2]);
  BOOST_TEST(after[1] > after[0]);  // and recovers faster on the blocking maze
  BOOST_TEST(table(e, "").rows.size() == 150u);
  BOOST_TEST(table(e, "shortcut").rows.size() == 300u);
}

BOOST_AUTO_TEST_CASE(prioritized_sweeping_wins_with_alpha_one) {
  const ExperimentResult e = run_registered("dyna-ps-maze", tiny());
  const auto& t = table(e, "");
  const auto alpha = t.column_values("alpha");
  const auto ratio = t.column_values("ratio");
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (alpha[r] == 1.0) BOOST_TEST(ratio[r] > 5.0);
}

BOOST_AUTO_TEST_CASE(the_discount_sets_the_slippery_ceiling) {
  const ExperimentResult e = run_registered("dyna-slippery", tiny());
  const auto& g = table(e, "gamma");
  const auto gamma = g.column_values("gamma");
  const auto within = g.column_values("exact_greedy_success_200");
  BOOST_TEST_REQUIRE(gamma.size() == within.size());
  // A perfect model's greedy policy within 200 steps: 0.99 plays too fast,
  // 0.999 too safe, 0.995 is the best of the discounts (about 0.894).
  const auto at = [&](double v) {
    return within[std::size_t(std::find(gamma.begin(), gamma.end(), v) - gamma.begin())];
  };
  BOOST_TEST(at(0.995) > 0.893);
  BOOST_TEST(at(0.99) < 0.87);
  BOOST_TEST(at(0.999) < at(0.995));
  // The finding quotes the best discount and the time-dependent optimum,
  // both computed in the run.
  const auto& target = e.findings.at(2);
  BOOST_TEST(target.claim == "slippery-target");
  const auto quoted = [&](const std::string& key) {
    for (const auto& [name, value] : target.numbers)
      if (name == key) return value;
    return std::nan("");
  };
  BOOST_TEST(quoted("best_gamma") == 0.995);
  BOOST_TEST(quoted("best_ceiling") == at(0.995));
  BOOST_TEST(quoted("optimum") > at(0.995));
  // The same run's time-aware agent (DP over the steps left on its counts)
  // passes that ceiling even on the tiny profile (2 seeds x 300 episodes).
  const auto& sum = table(e, "summary");
  const auto labels = sum.labels;
  const auto finals = sum.column_values("final_success_median");
  const auto row =
      std::size_t(std::find(labels.begin(), labels.end(), "time-aware") - labels.begin());
  BOOST_TEST_REQUIRE(row < finals.size());
  BOOST_TEST(finals[row] > at(0.995));
  BOOST_TEST(finals[row] <= quoted("optimum"));
  const auto& time_aware = e.findings.at(3);
  BOOST_TEST(time_aware.claim == "slippery-time-aware");
  // Two seeds are fewer than the verdict rule's three: no verdict either way.
  BOOST_TEST(time_aware.verdict == "inconclusive");
  BOOST_TEST(time_aware.evidence.size() == 2u);
  for (const auto& [name, value] : time_aware.numbers)
    if (name == "time_success") BOOST_TEST(value == finals[row]);
}

BOOST_AUTO_TEST_CASE(a_planning_sweep_without_the_claims_n_adapts_the_findings) {
  // None of n = 0, 5, 10, 50 that the findings and the claim name; unsorted.
  ExperimentSettings s = tiny();
  s.params["planning"] = {20, 2, 7};
  s.params["episodes"] = {300};
  const ExperimentResult e = run_registered("dyna-planning", s);
  check_findings(e);
  BOOST_TEST(table(e, "n").column_values("n") == (std::vector<double>{2, 7, 20}),
             boost::test_tools::per_element());
  BOOST_TEST(table(e, "").rows.size() == 300u);
  BOOST_TEST(e.table("n").caption.find("n = 2, 7, 20") != std::string::npos);
  for (const auto& f : e.findings) {
    BOOST_TEST_CONTEXT(f.text) {
      for (const auto& [name, value] : f.numbers) BOOST_TEST(std::isfinite(value), name);
      BOOST_TEST(f.text.find("nan") == std::string::npos);
      BOOST_TEST(f.text.find("n = 0") == std::string::npos);
      BOOST_TEST(f.text.find("n = 50") == std::string::npos);
      BOOST_TEST(f.text.find("the claim") == std::string::npos);
      // The claim about n = 0, 5, 10, 50 gets no verdict: none of them ran.
      BOOST_TEST(f.claim != "dyna-episodes-to-80");
    }
  }
}

BOOST_AUTO_TEST_CASE(bad_settings_are_errors_naming_the_key) {
  const auto message = [](const std::string& name, const std::string& key,
                          const std::vector<double>& values) {
    ExperimentSettings s = tiny();
    s.params[key] = values;
    return lookahead::test::error_of([&] { run_registered(name, s); });
  };
  const auto names_key = [&](const std::string& name, const std::string& key,
                             const std::vector<double>& values) {
    const std::string m = message(name, key, values);
    BOOST_TEST(m.find(name + "." + key) != std::string::npos, m);
  };
  names_key("dyna-planning", "planing", {5});          // unknown key
  names_key("dyna-planning", "planning", {-1, 5});     // out of range
  names_key("dyna-planning", "planning", {5, 5});      // one value: nothing to compare
  names_key("dyna-planning", "episodes", {100, 200});  // a list where one number is expected
  names_key("dyna-slippery", "planning", {1.5});       // not whole
  names_key("dyna-improvements", "episodes", {0});
  BOOST_TEST(message("dyna-planning", "planing", {5}).find("valid: planning, episodes") !=
             std::string::npos);
  BOOST_CHECK_THROW(lookahead::lab::find_experiment("dyna-nothing"), Error);
  names_key("dyna-maze", "episodes", {5});  // too short for the last-10 mean
  names_key("dyna-ps-maze", "max_k", {9});
  names_key("dyna-changing-maze", "planning", {5});  // unknown: the mazes have their own n
  for (const auto& name : names) BOOST_CHECK_NO_THROW(lookahead::lab::find_experiment(name));
}

// The maze experiments follow their keys: 20 episodes of Figure 8.2, and
// the changing mazes with n = 0 (Q-learning and its exploration bonus) say so.
BOOST_AUTO_TEST_CASE(maze_experiments_follow_their_keys) {
  ExperimentSettings s = tiny();
  s.params["episodes"] = {20};
  const ExperimentResult maze = run_registered("dyna-maze", s);
  BOOST_TEST(maze.tables.at(0).table.rows.size() == 20u);
  ExperimentSettings c = tiny();
  c.params["blocking_planning"] = {0};
  c.params["shortcut_planning"] = {5};
  const ExperimentResult changing = run_registered("dyna-changing-maze", c);
  const std::string& blocking = changing.table("").caption;
  const std::string& shortcut = changing.table("shortcut").caption;
  BOOST_TEST(blocking.find("n = 0, 3000 steps") != std::string::npos, blocking);
  BOOST_TEST(shortcut.find("n = 5, 6000 steps") != std::string::npos, shortcut);
  for (const auto& f : changing.findings)
    for (const auto& [name, value] : f.numbers) BOOST_TEST(std::isfinite(value), name);
}

BOOST_AUTO_TEST_CASE(maze_experiments_write_their_tables) {
  ExperimentSettings s;
  s.profile = ExperimentProfile::Quick;
  const ExperimentResult e = run_registered("dyna-maze", s);
  BOOST_TEST_REQUIRE(e.tables.size() == 2u);
  BOOST_TEST(e.tables[0].table.rows.size() == 50u);
  const lookahead::CsvTable& per_n = e.tables[1].table;
  const auto near = per_n.column_values("near_optimal_episode");
  BOOST_TEST_REQUIRE(near.size() == 3u);
  BOOST_TEST(near[2] <= near[1]);
  BOOST_TEST(near[1] < near[0]);
  BOOST_CHECK_THROW(run_registered("dyna-nothing", s), Error);
}

BOOST_AUTO_TEST_SUITE_END()
