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
#include <lookahead/dynamics/experiment.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>

using lookahead::Error;
using lookahead::ExperimentProfile;
using lookahead::ExperimentResult;
using lookahead::ExperimentSettings;
using namespace lookahead::rl;

namespace {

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
        BOOST_TEST(!f.numbers.empty());
        for (const auto& [name, value] : f.numbers) {
          BOOST_TEST(f.text.find(lookahead::format_quoted(value)) != std::string::npos,
                     name << " = " << value << " is not quoted");
          BOOST_TEST(!std::isnan(value), name);
        }
        // At most three sentences: a full stop followed by a capital starts a new one.
        int breaks = 0;
        for (std::size_t i = 0; i + 2 < f.text.size(); ++i)
          breaks += f.text[i] == '.' && f.text[i + 1] == ' ' && std::isupper(f.text[i + 2]) ? 1 : 0;
        BOOST_TEST(breaks <= 2);
        BOOST_TEST(f.text.back() == '.');
        BOOST_TEST((f.verdict.empty() || f.verdict == "confirms" || f.verdict == "refutes" ||
                    f.verdict == "partly"));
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
  for (const auto& t : e.tables)
    if (t.suffix == suffix) return t.table;
  throw Error("no table " + suffix);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(dyna_experiments)

BOOST_AUTO_TEST_CASE(every_experiment_has_tables_and_recorded_findings) {
  for (const auto& name : dyna_experiment_names()) {
    const ExperimentResult e = run_dyna_experiment(name, tiny());
    BOOST_TEST(e.name == name);
    BOOST_TEST(!e.question.empty());
    check_findings(e);
  }
}

BOOST_AUTO_TEST_CASE(seeds_override_the_profile) {
  ExperimentSettings s = tiny();
  s.seeds = 4;
  const ExperimentResult e = run_dyna_experiment("dyna-maze", s);
  BOOST_TEST(e.question.find("mean over 4 runs") != std::string::npos);
  s.seeds = -1;
  BOOST_CHECK_THROW(run_dyna_experiment("dyna-maze", s), Error);
}

BOOST_AUTO_TEST_CASE(dyna_q_plus_finds_the_shortcut_and_dyna_q_does_not) {
  const ExperimentResult e = run_dyna_experiment("dyna-changing-maze", tiny());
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
  const ExperimentResult e = run_dyna_experiment("dyna-ps-maze", tiny());
  const auto& t = table(e, "");
  const auto alpha = t.column_values("alpha");
  const auto ratio = t.column_values("ratio");
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (alpha[r] == 1.0) BOOST_TEST(ratio[r] > 5.0);
}

BOOST_AUTO_TEST_CASE(the_discount_sets_the_slippery_ceiling) {
  const ExperimentResult e = run_dyna_experiment("dyna-slippery", tiny());
  const auto& g = table(e, "gamma");
  const auto gamma = g.column_values("gamma");
  const auto within = g.column_values("exact_greedy_success_200");
  BOOST_TEST_REQUIRE(gamma.size() == within.size());
  // A perfect model's greedy policy within 200 steps: 0.99 plays too fast,
  // 0.999 too safe, 0.995 is near the best stationary policy (about 0.894).
  const auto at = [&](double v) {
    return within[std::size_t(std::find(gamma.begin(), gamma.end(), v) - gamma.begin())];
  };
  BOOST_TEST(at(0.995) > 0.893);
  BOOST_TEST(at(0.99) < 0.87);
  BOOST_TEST(at(0.999) < at(0.995));
}

BOOST_AUTO_TEST_CASE(a_planning_sweep_without_the_claims_n_adapts_the_findings) {
  // None of n = 0, 5, 10, 50 that the findings and the claim name; unsorted.
  ExperimentSettings s = tiny();
  s.params["planning"] = {20, 2, 7};
  s.params["episodes"] = {300};
  const ExperimentResult e = run_dyna_experiment("dyna-planning", s);
  check_findings(e);
  BOOST_TEST(table(e, "n").column_values("n") == (std::vector<double>{2, 7, 20}),
             boost::test_tools::per_element());
  BOOST_TEST(table(e, "").rows.size() == 300u);
  BOOST_TEST(e.question.find("(2, 7, 20)") != std::string::npos);
  for (const auto& f : e.findings) {
    BOOST_TEST_CONTEXT(f.text) {
      for (const auto& [name, value] : f.numbers) BOOST_TEST(std::isfinite(value), name);
      BOOST_TEST(f.text.find("nan") == std::string::npos);
      BOOST_TEST(f.text.find("n = 0") == std::string::npos);
      BOOST_TEST(f.text.find("n = 50") == std::string::npos);
      BOOST_TEST(f.text.find("the claim") == std::string::npos);
      // The claim about n = 0, 5, 10, 50 gets no verdict: none of them ran.
      BOOST_TEST(f.claim.find("n=0") == std::string::npos);
    }
  }
}

BOOST_AUTO_TEST_CASE(bad_settings_are_errors_naming_the_key) {
  const auto message = [](const std::string& name, const std::string& key,
                          const std::vector<double>& values) {
    ExperimentSettings s = tiny();
    s.params[key] = values;
    try {
      run_dyna_experiment(name, s);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const auto names = [&](const std::string& name, const std::string& key,
                         const std::vector<double>& values) {
    const std::string m = message(name, key, values);
    BOOST_TEST(m.find(name + "." + key) != std::string::npos, m);
  };
  names("dyna-planning", "planing", {5});          // unknown key
  names("dyna-planning", "planning", {-1, 5});     // out of range
  names("dyna-planning", "planning", {5, 5});      // one value: nothing to compare
  names("dyna-planning", "episodes", {100, 200});  // a list where one number is expected
  names("dyna-slippery", "planning", {1.5});       // not whole
  names("dyna-improvements", "episodes", {0});
  BOOST_TEST(message("dyna-planning", "planing", {5}).find("valid: planning, episodes") !=
             std::string::npos);
  BOOST_CHECK_THROW(dyna_experiment_params("dyna-nothing"), Error);
  names("dyna-maze", "episodes", {5});  // too short for the last-10 mean
  names("dyna-ps-maze", "max_k", {9});
  names("dyna-changing-maze", "planning", {5});  // unknown: the mazes have their own n
  for (const auto& name : dyna_experiment_names())
    BOOST_CHECK_NO_THROW(dyna_experiment_params(name));
}

// The maze experiments follow their keys: 20 episodes of Figure 8.2, and
// the changing mazes with n = 0 (Q-learning and its exploration bonus) say so.
BOOST_AUTO_TEST_CASE(maze_experiments_follow_their_keys) {
  ExperimentSettings s = tiny();
  s.params["episodes"] = {20};
  const ExperimentResult maze = run_dyna_experiment("dyna-maze", s);
  BOOST_TEST(maze.tables.at(0).table.rows.size() == 20u);
  ExperimentSettings c = tiny();
  c.params["blocking_planning"] = {0};
  c.params["shortcut_planning"] = {5};
  const ExperimentResult changing = run_dyna_experiment("dyna-changing-maze", c);
  BOOST_TEST(changing.question.find("n = 0, 3000 steps") != std::string::npos, changing.question);
  BOOST_TEST(changing.question.find("n = 5, 6000 steps") != std::string::npos, changing.question);
  for (const auto& f : changing.findings)
    for (const auto& [name, value] : f.numbers) BOOST_TEST(std::isfinite(value), name);
}

BOOST_AUTO_TEST_SUITE_END()
