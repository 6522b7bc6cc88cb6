// The MuZero experiments at the Tiny profile: every table is filled, the
// findings quote only recorded numbers, and results do not depend on the
// number of threads (wall-time columns aside).
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/experiments.hpp>

#include "../../test_support.hpp"

using namespace lookahead;

namespace {

bool is_wall_column(const std::string& name) {
  return name.find("wall") != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(muzero_experiments)

BOOST_AUTO_TEST_CASE(tiny_profiles_run_and_are_thread_independent) {
  for (const std::string& name : muzero::muzero_experiment_names()) {
    BOOST_TEST_CONTEXT(name) {
      ExperimentSettings s;
      s.profile = ExperimentProfile::Tiny;
      s.threads = 1;
      const ExperimentResult one = muzero::run_muzero_experiment(name, s);
      s.threads = 2;
      const ExperimentResult two = muzero::run_muzero_experiment(name, s);
      BOOST_TEST(one.name == name);
      BOOST_TEST(!one.question.empty());
      BOOST_REQUIRE(!one.tables.empty());
      BOOST_REQUIRE_EQUAL(one.tables.size(), two.tables.size());
      for (std::size_t t = 0; t < one.tables.size(); ++t) {
        const CsvTable& a = one.tables[t].table;
        const CsvTable& b = two.tables[t].table;
        BOOST_TEST(!a.rows.empty());
        BOOST_REQUIRE_EQUAL(a.rows.size(), b.rows.size());
        for (std::size_t r = 0; r < a.rows.size(); ++r)
          for (std::size_t c = 0; c < a.header.size(); ++c) {
            if (is_wall_column(a.header[c])) continue;
            const double x = a.rows[r][c], y = b.rows[r][c];
            BOOST_TEST(((std::isnan(x) && std::isnan(y)) || x == y), a.header[c] << " row " << r);
          }
      }
      BOOST_REQUIRE(!one.findings.empty());
      for (const Finding& f : one.findings) {
        BOOST_TEST(!f.text.empty());
        for (const auto& [key, value] : f.numbers)
          BOOST_TEST(f.text.find(format_quoted(value)) != std::string::npos, key);
        BOOST_TEST((f.verdict.empty() || f.verdict == "confirms" || f.verdict == "refutes" ||
                    f.verdict == "partly"));
      }
    }
  }
  BOOST_CHECK_THROW(muzero::run_muzero_experiment("muzero-nothing", ExperimentSettings{}), Error);
}

BOOST_AUTO_TEST_CASE(an_ablation_without_the_default_sweeps_adapts_the_findings) {
  // None of the profile's ablated values (sims 2 and 16, K 1 and 10, n 1 and
  // 10, τ 0.25 and 0, c1 0.25 and 5); a K equal to the default's 5 is the
  // default row.
  ExperimentSettings s;
  s.profile = ExperimentProfile::Tiny;
  s.threads = 2;
  s.params["ablation_simulations"] = {4};
  s.params["unroll_steps"] = {3, 5};
  s.params["td_steps"] = {20};
  s.params["temperature"] = {0.5};
  s.params["c1"] = {2, 0.5};
  const ExperimentResult r = muzero::run_muzero_experiment("muzero-ablation", s);
  BOOST_REQUIRE_EQUAL(r.tables.size(), 1u);
  const std::vector<std::string> labels{"default", "sims=4",     "K=3",    "n=20",
                                        "tau=0.5", "tau=1>0.25", "c1=0.5", "c1=2"};
  BOOST_TEST(r.tables[0].table.labels == labels, boost::test_tools::per_element());
  BOOST_REQUIRE_EQUAL(r.findings.size(), 4u);
  for (const Finding& f : r.findings) {
    BOOST_TEST_CONTEXT(f.text) {
      test::check_quoted_numbers(f);
      for (const char* absent : {"K = 1 ", "K = 10", "n = 1 ", "n = 10 ", "0.25 throughout",
                                 "greedy moves", "c1 = 0.25", "with 5 "})
        BOOST_TEST(f.text.find(absent) == std::string::npos, absent);
    }
  }
  BOOST_TEST(r.findings[1].text.find("K = 3 gives") != std::string::npos);
  BOOST_TEST(r.findings[1].text.find("K = 5 (default)") != std::string::npos);
  BOOST_TEST(r.findings[3].text.find("With c1 = 0.5 the area") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(bad_settings_are_errors_naming_the_key) {
  const auto message = [](const std::string& name,
                          const std::map<std::string, std::vector<double>>& params) {
    ExperimentSettings s;
    s.profile = ExperimentProfile::Tiny;
    s.params = params;
    try {
      muzero::run_muzero_experiment(name, s);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  BOOST_TEST(message("muzero-agents", {{"c1", {1}}}).find("muzero-agents.c1") !=
             std::string::npos);  // the ablation's key only
  BOOST_TEST(
      message("muzero-ablation", {{"unroll_steps", {0}}}).find("muzero-ablation.unroll_steps") !=
      std::string::npos);
  BOOST_TEST(
      message("muzero-ablation", {{"env_steps", {100, 200}}}).find("muzero-ablation.env_steps") !=
      std::string::npos);
  // No evaluation inside the run: the interval is named.
  BOOST_TEST(message("muzero-agents", {{"env_steps", {50}}, {"eval_interval", {100}}})
                 .find("muzero-agents.eval_interval") != std::string::npos);
  BOOST_CHECK_THROW(muzero::muzero_experiment_params("muzero-nothing"), Error);
}

BOOST_AUTO_TEST_SUITE_END()
