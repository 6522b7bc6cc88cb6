// The search experiments at the tiny profile: every one produces its tables
// and findings, every number a finding quotes is a number of its tables, the
// thread count does not change the numbers; search-pendulum's comparison is
// the MPC and the optimum computed for its starts; and the Pendulum swing-up
// by pUCT with a fitted value.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/rl/search/pendulum_search.hpp>

#include "lab_test_support.hpp"

using namespace lookahead;
using namespace lookahead::lab;
using lookahead::test::run_registered;

namespace {

bool in_tables(const ExperimentResult& r, double v) {
  for (const ExperimentTable& t : r.tables)
    for (const auto& row : t.table.rows)
      for (const double x : row)
        if (x == v || format_quoted(x) == format_quoted(v)) return true;
  return false;
}

ExperimentSettings tiny(int threads) {
  ExperimentSettings s;
  s.profile = ExperimentProfile::Tiny;
  s.threads = threads;
  return s;
}

std::vector<const ExperimentSpec*> search_specs() {
  std::vector<const ExperimentSpec*> out;
  for (const ExperimentSpec* s : experiments())
    if (s->family == "search") out.push_back(s);
  return out;
}

// Every number a finding quotes is finite and printed in its text.
void check_numbers(const ExperimentResult& r) {
  for (const Finding& f : r.findings) {
    BOOST_TEST_CONTEXT(f.text) {
      test::check_quoted_numbers(f);
      BOOST_TEST(f.text.find("nan") == std::string::npos);
    }
  }
}

// The finding of `r` whose text starts with `start`.
const Finding& finding_starting(const ExperimentResult& r, const std::string& start) {
  for (const Finding& f : r.findings)
    if (f.text.rfind(start, 0) == 0) return f;
  throw make_error(r.name, ": no finding starts with '", start, "'");
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lab_search_experiments)

BOOST_AUTO_TEST_CASE(every_experiment_gives_tables_and_findings_from_them) {
  const auto specs = search_specs();
  BOOST_TEST(specs.size() == 8u);
  for (const ExperimentSpec* spec : specs) {
    const std::string& name = spec->name;
    const ExperimentResult r = run_registered(name, tiny(2));
    BOOST_TEST_CONTEXT(name) {
      BOOST_TEST(r.name == name);
      BOOST_TEST(!spec->title.empty());
      BOOST_TEST(!spec->figures.empty());
      BOOST_TEST_REQUIRE(!r.tables.empty());
      for (const ExperimentTable& t : r.tables) {
        BOOST_TEST(!t.table.rows.empty());
        for (const auto& row : t.table.rows) BOOST_TEST(row.size() == t.table.header.size());
        BOOST_TEST((t.table.labels.empty() || t.table.labels.size() == t.table.rows.size()));
        for (const std::string& l : t.table.labels) BOOST_TEST(l.find(',') == std::string::npos);
      }
      BOOST_TEST_REQUIRE(!r.findings.empty());
      for (const Finding& f : r.findings) {
        BOOST_TEST(!f.numbers.empty());
        for (const auto& [key, value] : f.numbers) {
          BOOST_TEST_CONTEXT(key) {
            BOOST_TEST(f.text.find(format_quoted(value)) != std::string::npos);
            // A verdict's evidence (effect, spread, n) is derived from the tables.
            const bool evidence = std::any_of(f.evidence.begin(), f.evidence.end(), [&](auto& e) {
              return key.rfind(e.name + "_", 0) == 0;
            });
            BOOST_TEST((evidence || in_tables(r, value)));
          }
        }
        BOOST_TEST((f.verdict.empty() || !f.claim.empty()));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(untested_findings_answer_their_own_questions) {
  // pUCT's c1 is about tuning (1.7), the value at the leaves about how a
  // value function enters the search (1.5).
  const ExperimentResult ucb = run_registered("search-ucb-c", tiny(2));
  const Finding& c1 = finding_starting(ucb, "pUCT's c1");
  BOOST_TEST(c1.claim.empty());
  BOOST_TEST(finding_question(find_experiment("search-ucb-c"), c1) == "1.7");
  const ExperimentResult rollouts = run_registered("search-rollouts", tiny(2));
  const Finding& leaves = finding_starting(rollouts, "In the search");
  BOOST_TEST(finding_question(find_experiment("search-rollouts"), leaves) == "1.5");
  const Finding& unbiased = finding_starting(rollouts, "Over ");
  BOOST_TEST(unbiased.claim == "rollouts-unbiased");
}

BOOST_AUTO_TEST_CASE(numbers_do_not_depend_on_the_thread_count) {
  for (const char* name : {"search-ucb-c", "search-priors"}) {
    const ExperimentResult one = run_registered(name, tiny(1));
    const ExperimentResult two = run_registered(name, tiny(2));
    BOOST_TEST_REQUIRE(one.tables.size() == two.tables.size());
    for (std::size_t i = 0; i < one.tables.size(); ++i)
      BOOST_TEST(one.tables[i].table.rows == two.tables[i].table.rows);
  }
}

BOOST_AUTO_TEST_CASE(unknown_names_and_bad_settings_are_errors) {
  try {
    find_experiment("search-nothing");
    BOOST_FAIL("an unknown experiment must throw");
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()).find("search-trace") != std::string::npos);
  }
  ExperimentSettings bad = tiny(0);
  BOOST_CHECK_THROW(run_registered("search-trace", bad), Error);
}

BOOST_AUTO_TEST_CASE(sweeps_without_the_special_values_adapt_the_findings) {
  {  // No c = √2 (the claim's) and no c = 0; no c1 = 1.25 (the default).
    ExperimentSettings s = tiny(2);
    s.params["c"] = {30, 0.3, 3};
    s.params["c1"] = {2, 0.5};
    const ExperimentResult r = run_registered("search-ucb-c", s);
    BOOST_TEST(r.tables.at(0).table.column_values("c") == (std::vector<double>{0.3, 3, 30}),
               boost::test_tools::per_element());
    BOOST_TEST(r.tables.at(1).table.column_values("c1") == (std::vector<double>{0.5, 2}),
               boost::test_tools::per_element());
    check_numbers(r);
    for (const Finding& f : r.findings) {
      BOOST_TEST(f.claim.rfind("ucb-sqrt2", 0) != 0u, f.text);
      BOOST_TEST(f.text.find("c = 0 ") == std::string::npos, f.text);
      BOOST_TEST(f.text.find("1.25") == std::string::npos, f.text);
      BOOST_TEST(f.text.find("c = √2 and") == std::string::npos, f.text);
    }
    BOOST_TEST(r.findings.at(0).text.find("c = √2 was not in this sweep") != std::string::npos);
  }
  {  // No τ = 0 and no τ = 1.
    ExperimentSettings s = tiny(2);
    s.params["temperature"] = {3, 0.1};
    const ExperimentResult r = run_registered("search-temperature", s);
    BOOST_TEST(r.tables.at(0).table.column_values("temperature") == (std::vector<double>{0.1, 3}),
               boost::test_tools::per_element());
    check_numbers(r);
    for (const Finding& f : r.findings) {
      BOOST_TEST(f.text.find("τ = 1 ") == std::string::npos, f.text);
      BOOST_TEST(f.text.find("τ = 0,") == std::string::npos, f.text);
    }
  }
  {  // A torque/simulation grid without the 5 torques and 100 simulations.
    ExperimentSettings s = tiny(2);
    s.params["torques"] = {3};
    s.params["simulations"] = {20, 10};
    const ExperimentResult r = run_registered("search-pendulum", s);
    const CsvTable& t = r.tables.at(0).table;
    // (3, 10), (3, 20) with the value, then (3, 10) without; two starts each.
    BOOST_TEST(t.column_values("simulations") == (std::vector<double>{10, 10, 20, 20, 10, 10}),
               boost::test_tools::per_element());
    BOOST_TEST(t.column_values("fitted_value") == (std::vector<double>{1, 1, 1, 1, 0, 0}),
               boost::test_tools::per_element());
    check_numbers(r);
    const std::string& text = r.findings.at(0).text;
    BOOST_TEST(text.find("With 3 torques and 10 simulations") != std::string::npos, text);
    BOOST_TEST(r.tables.at(1).caption.find("3 torques, 10 simulations") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(bad_settings_are_errors_naming_the_key) {
  const auto message = [](const std::string& name, const std::string& key,
                          const std::vector<double>& values) {
    ExperimentSettings s = tiny(1);
    s.params[key] = values;
    try {
      run_registered(name, s);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const auto& [name, key, values] :
       std::vector<std::tuple<std::string, std::string, std::vector<double>>>{
           {"search-trace", "nothing", {1}},
           {"search-ucb-c", "c", {-1, 2}},
           {"search-ucb-c", "c1", {0, 2}},
           {"search-ucb-c", "simulations", {10, 20}},
           {"search-temperature", "temperature", {0.5}},
           {"search-vs-exhaustive", "depth", {20}},
           {"search-pendulum", "dp_angles", {12.5}}}) {
    const std::string m = message(name, key, values);
    BOOST_TEST(m.find(name + "." + key) != std::string::npos, m);
  }
  for (const ExperimentSpec* spec : search_specs()) BOOST_TEST(!spec->params.empty(), spec->name);
}

BOOST_AUTO_TEST_CASE(the_pendulum_comparison_is_computed_for_its_starts) {
  // Each row's MPC reward and optimum are those of its own start and steps:
  // iLQR MPC with T = 10 as `lookahead mpc` runs it, and the reference optimum.
  const ExperimentResult r = run_registered("search-pendulum", tiny(2));
  const CsvTable& t = r.tables.at(0).table;
  const std::vector<double> w0 = t.column_values("theta_dot0");
  const std::vector<double> steps = t.column_values("steps");
  const std::vector<double> mpc = t.column_values("mpc_ilqr_reward");
  const std::vector<double> optimum = t.column_values("optimal_cost");
  for (std::size_t i = 0; i < 2; ++i) {
    const Vec init{{std::numbers::pi, w0[i]}};
    const int n = static_cast<int>(steps[i]);
    PendulumMpcConfig c;
    c.horizon = 10;
    c.steps = n;
    c.init = init;
    BOOST_TEST(mpc[i] == run_pendulum_mpc(c).metrics.total_reward);
    BOOST_TEST(optimum[i] == reference_swingup_cost(init, n));
    // The optimum costs less than MPC's closed loop pays.
    BOOST_TEST(optimum[i] < -mpc[i]);
  }
  for (std::size_t i = 2; i < t.rows.size(); ++i) {
    BOOST_TEST(mpc[i] == mpc[i % 2]);
    BOOST_TEST(optimum[i] == optimum[i % 2]);
  }
}

BOOST_AUTO_TEST_CASE(pendulum_mcts_with_a_fitted_value_swings_up_and_holds) {
  search::PendulumValueFitOptions fo;
  fo.angles = 12;
  fo.speeds = 7;
  fo.horizon = 80;
  fo.threads = 2;
  ValueFitReport report;
  const PeriodicValueFunction v = search::fit_pendulum_value(fo, &report);
  BOOST_TEST(v.dynamics_tag() == pendulum_dynamics_tag());
  search::PendulumSearchOptions po;
  po.simulations = 100;
  po.torques = 5;
  const Vec init{{std::numbers::pi, 0.0}};
  const search::PendulumSearchEpisode e = search::run_pendulum_search(v, init, 200, po);
  BOOST_TEST_MESSAGE("pUCT Pendulum-v1 from (pi, 0), 200 steps: total reward "
                     << e.total_reward << ", max |theta| over the last 50 steps "
                     << e.final_max_abs_angle << " (fit: " << report.samples << " samples, RMSE "
                     << report.train_rmse << ")");
  BOOST_TEST(e.steps == 200);
  BOOST_TEST(e.final_max_abs_angle < 0.3);
  // Better than iLQR MPC with T = 10, not better than the optimum.
  PendulumMpcConfig c;
  c.horizon = 10;
  c.steps = 200;
  c.init = init;
  BOOST_TEST(e.total_reward > run_pendulum_mpc(c).metrics.total_reward);
  BOOST_TEST(e.total_reward < -reference_swingup_cost(init, 200));
}

BOOST_AUTO_TEST_SUITE_END()
