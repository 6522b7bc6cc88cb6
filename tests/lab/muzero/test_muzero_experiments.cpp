// The MuZero experiments at the Tiny profile: every table is filled, the
// findings quote only recorded numbers, and results do not depend on the
// number of threads (wall-time columns aside).
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/lab/cells.hpp>
#include <lookahead/lab/experiment.hpp>

#include "lab_test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;
using lookahead::test::run_registered;

namespace {

bool is_wall_column(const std::string& name) {
  return name.find("wall") != std::string::npos;
}

std::vector<std::string> registered_muzero_experiments() {
  std::vector<std::string> out;
  for (const lab::ExperimentSpec* s : lab::experiments())
    if (s->family == "muzero") out.push_back(s->name);
  return out;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(muzero_experiments)

BOOST_AUTO_TEST_CASE(all_three_are_registered) {
  BOOST_TEST(registered_muzero_experiments() ==
                 (std::vector<std::string>{"muzero-ablation", "muzero-agents", "muzero-frozenlake",
                                           "muzero-seeds"}),
             boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(tiny_profiles_run_and_are_thread_independent) {
  for (const std::string& name : registered_muzero_experiments()) {
    BOOST_TEST_CONTEXT(name) {
      lab::ExperimentSettings s;
      s.profile = lab::ExperimentProfile::Tiny;
      s.threads = 1;
      const lab::ExperimentResult one = run_registered(name, s);
      s.threads = 2;
      const lab::ExperimentResult two = run_registered(name, s);
      BOOST_TEST(one.name == name);
      BOOST_TEST(!lab::find_experiment(name).title.empty());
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
      for (const lab::Finding& f : one.findings) {
        BOOST_TEST_CONTEXT(f.text) {
          test::check_quoted_numbers(f);
        }
      }
    }
  }
  BOOST_CHECK_THROW(run_registered("muzero-nothing", lab::ExperimentSettings{}), Error);
}

BOOST_AUTO_TEST_CASE(seeds_summary_counts_its_own_rows) {
  // Two tiny runs with keep_best and full reanalyse: the summary's counts are
  // those of the per-seed rows, and each run has a held-out kept score.
  lab::ExperimentSettings s;
  s.profile = lab::ExperimentProfile::Tiny;
  s.threads = 2;
  s.seeds = 2;
  s.params["keep_best"] = {1};
  s.params["reanalyse_search_rate"] = {1};
  s.params["env_steps"] = {300};
  const lab::ExperimentResult r = run_registered("muzero-seeds", s);
  const CsvTable& per_seed = r.table("").table;
  const CsvTable& summary = r.table("summary").table;
  BOOST_REQUIRE_EQUAL(per_seed.rows.size(), 2u);
  BOOST_REQUIRE_EQUAL(summary.rows.size(), 1u);
  double solved = 0, last_ok = 0, kept_ok = 0;
  for (const auto& row : per_seed.rows) {
    solved += !std::isnan(row[per_seed.column("steps_to_solve")]);
    last_ok += row[per_seed.column("last_eval")] >= 475;
    const double kept = row[per_seed.column("kept_final_eval")];
    BOOST_TEST(std::isfinite(kept));
    kept_ok += kept >= 475;
    BOOST_TEST(row[per_seed.column("best_eval")] >= row[per_seed.column("last_eval")]);
  }
  const auto& x = summary.rows.front();
  BOOST_TEST(x[summary.column("seeds")] == 2.0);
  BOOST_TEST(x[summary.column("solved")] == solved);
  BOOST_TEST(x[summary.column("last_at_least")] == last_ok);
  BOOST_TEST(x[summary.column("kept_at_least")] == kept_ok);
  for (const lab::Finding& f : r.findings) test::check_quoted_numbers(f);
}

BOOST_AUTO_TEST_CASE(an_ablation_without_the_default_sweeps_adapts_the_findings) {
  // None of the profile's ablated values (sims 2 and 16, K 1 and 10, n 1 and
  // 10, τ 0.25 and 0, c1 0.25 and 5); a K equal to the default's 5 is the
  // default row.
  lab::ExperimentSettings s;
  s.profile = lab::ExperimentProfile::Tiny;
  s.threads = 2;
  s.params["ablation_simulations"] = {4};
  s.params["unroll_steps"] = {3, 5};
  s.params["td_steps"] = {20};
  s.params["temperature"] = {0.5};
  s.params["c1"] = {2, 0.5};
  const lab::ExperimentResult r = run_registered("muzero-ablation", s);
  BOOST_REQUIRE_EQUAL(r.tables.size(), 1u);
  const std::vector<std::string> labels{"default", "sims=4",     "K=3",    "n=20",
                                        "tau=0.5", "tau=1>0.25", "c1=0.5", "c1=2"};
  BOOST_TEST(r.tables[0].table.labels == labels, boost::test_tools::per_element());
  BOOST_REQUIRE_EQUAL(r.findings.size(), 4u);
  for (const lab::Finding& f : r.findings) {
    BOOST_TEST_CONTEXT(f.text) {
      test::check_quoted_numbers(f);
      for (const char* absent : {"K = 1 ", "K = 10", "n = 1 ", "n = 10 ", "0.25 throughout",
                                 "greedy moves", "c1 = 0.25", "with 5 "})
        BOOST_TEST(!contains(f.text, absent), absent);
    }
  }
  BOOST_TEST(contains(r.findings[1].text, "K = 3 gives"));
  BOOST_TEST(contains(r.findings[1].text, "K = 5 (default)"));
  BOOST_TEST(contains(r.findings[3].text, "With c1 = 0.5 the area"));
  // The claims tested, by id; the K and n finding tests none.
  BOOST_TEST(r.findings[0].claim == "muzero-simulations");
  BOOST_TEST(r.findings[1].claim.empty());
  BOOST_TEST(r.findings[2].claim == "muzero-temperature");
  BOOST_TEST(r.findings[3].claim == "muzero-c-puct");
}

BOOST_AUTO_TEST_CASE(both_split_into_one_cell_per_setting_and_seed_combined_exactly) {
  // Each cell run on its own, last first, and sent through text as another
  // process would send it: the combined result equals run_experiment's.
  for (const std::string& name : registered_muzero_experiments()) {
    BOOST_TEST_CONTEXT(name) {
      const lab::ExperimentSpec& spec = lab::find_experiment(name);
      BOOST_REQUIRE(spec.splits());
      lab::ExperimentSettings s;
      s.profile = lab::ExperimentProfile::Tiny;
      s.seeds = 2;
      if (name == "muzero-frozenlake") {  // its budget is per lake
        s.params["env_steps_4x4"] = {100};
      } else {
        s.params["env_steps"] = {100};
        s.params["eval_interval"] = {50};
      }
      const std::vector<lab::Cell> cells = lab::experiment_cells(spec, s);
      BOOST_TEST(cells.size() % 2 == 0u);
      BOOST_TEST(cells[1].id.find("/seed-1") != std::string::npos);
      std::vector<lab::ExperimentResult> parts(cells.size());
      for (std::size_t i = cells.size(); i-- > 0;)
        parts[i] = lab::decode_result(lab::encode_result(lab::run_cell(spec, s, cells[i])), "cell");
      const lab::ExperimentResult combined = lab::combine_cells(spec, s, parts);
      s.threads = 2;
      const lab::ExperimentResult direct = run_registered(name, s);
      BOOST_REQUIRE_EQUAL(combined.tables.size(), direct.tables.size());
      for (std::size_t t = 0; t < direct.tables.size(); ++t) {
        const CsvTable& a = combined.tables[t].table;
        const CsvTable& b = direct.tables[t].table;
        BOOST_REQUIRE_EQUAL(a.rows.size(), b.rows.size());
        BOOST_TEST(a.labels == b.labels, boost::test_tools::per_element());
        for (std::size_t r = 0; r < a.rows.size(); ++r)
          for (std::size_t c = 0; c < a.header.size(); ++c) {
            if (is_wall_column(a.header[c])) continue;
            const double x = a.rows[r][c], y = b.rows[r][c];
            BOOST_TEST(((std::isnan(x) && std::isnan(y)) || x == y), a.header[c] << " row " << r);
          }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(bad_settings_are_errors_naming_the_key) {
  const auto message = [](const std::string& name,
                          const std::map<std::string, std::vector<double>>& params) {
    lab::ExperimentSettings s;
    s.profile = lab::ExperimentProfile::Tiny;
    s.params = params;
    return error_of([&] { run_registered(name, s); });
  };
  // The ablation's key only.
  BOOST_TEST(contains(message("muzero-agents", {{"c1", {1}}}), "muzero-agents.c1"));
  BOOST_TEST(contains(message("muzero-ablation", {{"unroll_steps", {0}}}),
                      "muzero-ablation.unroll_steps"));
  BOOST_TEST(contains(message("muzero-ablation", {{"env_steps", {100, 200}}}),
                      "muzero-ablation.env_steps"));
  // No evaluation inside the run: the interval is named.
  BOOST_TEST(contains(message("muzero-agents", {{"env_steps", {50}}, {"eval_interval", {100}}}),
                      "muzero-agents.eval_interval"));
}

BOOST_AUTO_TEST_CASE(frozenlake_rows_agree_with_the_oracle_and_the_summary) {
  // Two tiny 4x4 runs: the oracle's shortest path is 6 (the registered map);
  // a run counted optimal ends at success 1 in exactly 6 steps; Dyna-Q and
  // Q-learning reach their first goal no later than an optimal policy.
  lab::ExperimentSettings s;
  s.profile = lab::ExperimentProfile::Tiny;
  s.threads = 2;
  s.seeds = 2;
  const lab::ExperimentResult r = run_registered("muzero-frozenlake", s);
  const CsvTable& runs = r.table("").table;
  const CsvTable& summary = r.table("summary").table;
  BOOST_REQUIRE_EQUAL(runs.rows.size(), 2u);
  BOOST_REQUIRE_EQUAL(summary.rows.size(), 1u);
  double optimal = 0;
  for (const auto& row : runs.rows) {
    const auto at = [&](const char* c) { return row[runs.column(c)]; };
    BOOST_TEST(at("shortest_path") == 6.0);
    BOOST_TEST(at("optimal_success") == 1.0);
    optimal += at("final_success") > 0 && at("final_length") == 6.0;
    for (const char* learner : {"dyna", "q"}) {
      const double goal = at((std::string(learner) + "_first_goal").c_str());
      const double best = at((std::string(learner) + "_optimal").c_str());
      BOOST_TEST(std::isfinite(best), learner);
      BOOST_TEST(goal <= best, learner);
    }
  }
  BOOST_TEST(summary.rows[0][summary.column("final_optimal")] == optimal);
  BOOST_TEST(summary.rows[0][summary.column("seeds")] == 2.0);
  for (const lab::Finding& f : r.findings) test::check_quoted_numbers(f);
  s.params["env_steps_4x4"] = {50};  // below its evaluation interval
  BOOST_TEST(contains(error_of([&] { run_registered("muzero-frozenlake", s); }),
                      "muzero-frozenlake.env_steps_4x4 = 50"));
}

BOOST_AUTO_TEST_SUITE_END()
