// The MPC experiments: their tables, their settings, and every registered
// one at the tiny profile against its spec.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/lab/experiment.hpp>

#include "lab_test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;
using lookahead::test::run_registered;

BOOST_AUTO_TEST_SUITE(mpc_experiments)

BOOST_AUTO_TEST_CASE(experiments_produce_their_tables) {
  lab::ExperimentSettings quick;
  quick.profile = lab::ExperimentProfile::Quick;
  quick.threads = 2;
  quick.params["lqr_iter"] = {1, 2, 5, 10, 100};
  int calls = 0;
  quick.progress = [&calls](int, int) { ++calls; };
  const lab::ExperimentResult lqr_result = run_registered("mpc-lqr-iter", quick);
  const CsvTable& lqr = lqr_result.tables.at(0).table;
  BOOST_TEST(lqr.rows.size() == 5u);  // the params override the profile's sweep
  BOOST_TEST(calls == 5);
  const std::size_t K = lqr.column("lqr_iter"), it = lqr.column("iterations_max"),
                    held = lqr.column("held_upright");
  for (const auto& row : lqr.rows) {
    BOOST_TEST(row[it] <= row[K]);  // the cap binds
    BOOST_TEST(row[lqr.column("step_us_median")] > 0.0);
  }
  BOOST_TEST(lqr.rows.back()[held] == 1.0);  // 100 iterations swing up and hold
  // Every finding quotes the numbers it records, and one of them is the
  // measured reward at K = 1.
  BOOST_REQUIRE(!lqr_result.findings.empty());
  for (const lab::Finding& f : lqr_result.findings)
    for (const auto& [name, value] : f.numbers)
      BOOST_TEST(contains(f.text, lab::format_quoted(value)), name << " in: " << f.text);
  BOOST_TEST(lqr_result.findings[0].numbers[1].second == lqr.rows[0][lqr.column("total_reward")]);

  // Batches: the same episodes whatever the thread count.
  quick.params.clear();
  quick.profile = lab::ExperimentProfile::Tiny;
  const CsvTable batch = run_registered("mpc-batch", quick).tables.at(0).table;
  BOOST_REQUIRE_EQUAL(batch.rows.size(), 4u);
  const std::size_t mean = batch.column("batch_reward_mean");
  BOOST_TEST(batch.rows[2][mean] == batch.rows[3][mean]);
  const CsvTable ep = run_registered("mpc-episode", quick).tables.at(0).table;
  BOOST_TEST(ep.rows.size() == 200u);
  BOOST_TEST(std::abs(ep.rows.front()[ep.column("angle")]) > 3.0);  // starts hanging
  BOOST_TEST(std::abs(ep.rows.back()[ep.column("angle")]) < 0.1);   // ends upright
  BOOST_CHECK_THROW(run_registered("mpc-magic", quick), Error);
  // Overrides are checked against the experiment's own settings.
  quick.params["lqr_itre"] = {3};
  BOOST_TEST(contains(error_of([&] { run_registered("mpc-lqr-iter", quick); }),
                      "mpc-lqr-iter.lqr_itre: unknown setting (valid: lqr_iter)"));
  quick.params = {{"lqr_iter", {2.5}}};
  BOOST_TEST(contains(error_of([&] { run_registered("mpc-lqr-iter", quick); }), "whole number"));
  quick.params = {{"horizon", {0}}};
  BOOST_TEST(contains(error_of([&] { run_registered("mpc-horizon", quick); }),
                      "mpc-horizon.horizon = 0 is out of range"));
}

BOOST_AUTO_TEST_CASE(no_model_and_learned_take_their_budgets_and_data_sets) {
  lab::ExperimentSettings tiny;
  tiny.profile = lab::ExperimentProfile::Tiny;
  // mpc-no-model (tiny: iLQR and MPPI): MPPI's samples are the key's.
  tiny.params = {{"samples", {20}}, {"horizon", {10}}};
  const CsvTable few = run_registered("mpc-no-model", tiny).tables.at(0).table;
  tiny.params = {{"horizon", {10}}};
  const CsvTable many = run_registered("mpc-no-model", tiny).tables.at(0).table;
  BOOST_REQUIRE_EQUAL(few.rows.size(), 2u);
  BOOST_TEST(few.labels.at(1) == "mppi");
  const std::size_t R = few.column("total_reward");
  BOOST_TEST(few.rows[0][R] == many.rows[0][R]);  // iLQR does not sample
  BOOST_TEST(few.rows[1][R] != many.rows[1][R]);  // 20 samples in place of 500
  // mpc-learned: the data sets are the grid episodes x noise at the steps.
  tiny.params = {{"episodes", {3, 2}}, {"noise", {0.01}}, {"steps_per_episode", {30}}};
  const CsvTable grid = run_registered("mpc-learned", tiny).tables.at(0).table;
  // The true model, then (2, 0.01) and (3, 0.01) for each of the two fits.
  BOOST_TEST(grid.column_values("episodes") == (std::vector<double>{0, 2, 3, 2, 3}),
             boost::test_tools::per_element());
  BOOST_TEST(grid.column_values("steps_per_episode") == (std::vector<double>{0, 30, 30, 30, 30}),
             boost::test_tools::per_element());
  tiny.params = {{"steps_per_episode", {10}}};
  BOOST_TEST(contains(error_of([&] { run_registered("mpc-learned", tiny); }),
                      "mpc-learned.steps_per_episode = 10 is out of range"));
}

BOOST_AUTO_TEST_CASE(every_experiment_runs_tiny_against_its_spec) {
  // run_experiment checks the figures' columns and the findings' claims and
  // questions; here every finding also quotes only numbers it records.
  std::vector<std::string> names;
  for (const lab::ExperimentSpec* spec : lab::experiments())
    if (spec->family == "mpc") names.push_back(spec->name);
  BOOST_TEST(names.size() == 8u);
  for (const std::string& name : names) {
    BOOST_TEST_CONTEXT(name) {
      lab::ExperimentSettings tiny;
      tiny.profile = lab::ExperimentProfile::Tiny;
      tiny.threads = lab::find_experiment(name).default_threads;
      const lab::ExperimentResult r = run_registered(name, tiny);
      BOOST_TEST(r.name == name);
      BOOST_REQUIRE(!r.tables.empty());
      for (const lab::ExperimentTable& t : r.tables) BOOST_TEST(!t.table.rows.empty());
      BOOST_REQUIRE(!r.findings.empty());
      for (const lab::Finding& f : r.findings) {
        BOOST_TEST_CONTEXT(f.text) {
          test::check_quoted_numbers(f);
        }
      }
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
