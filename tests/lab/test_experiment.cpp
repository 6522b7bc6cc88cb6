// The lab's experiment framework: number formatting in findings, profiles,
// settings validation, figures and findings checked against a spec.
#include <cmath>

#include <boost/test/unit_test.hpp>

#include <lookahead/lab/experiment.hpp>
#include <lookahead/lab/questions.hpp>

#include "../test_support.hpp"

using namespace lookahead::lab;
using lookahead::CsvTable;
using lookahead::test::contains;
using lookahead::test::error_of;

BOOST_AUTO_TEST_SUITE(experiment)

BOOST_AUTO_TEST_CASE(format_quoted_keeps_four_significant_digits) {
  BOOST_TEST(format_quoted(-373.5645) == "-373.6");
  BOOST_TEST(format_quoted(412.302) == "412.3");
  BOOST_TEST(format_quoted(0.886) == "0.8860");
  BOOST_TEST(format_quoted(0.0012345) == "0.001234");
  BOOST_TEST(format_quoted(0.01) == "0.01000");
  BOOST_TEST(format_quoted(14.0) == "14");
  BOOST_TEST(format_quoted(-2.0) == "-2");
  BOOST_TEST(format_quoted(7.9) == "7.900");
  BOOST_TEST(format_quoted(201000.5) == "201000");
  BOOST_TEST(format_quoted(2.5e-5) == "2.500e-05");
  BOOST_TEST(format_quoted(std::nan("")) == "nan");
}

BOOST_AUTO_TEST_CASE(judge_confirms_or_refutes_only_beyond_the_uncertainty) {
  const auto seeded = [](double effect, double se, int n) {
    return Evidence{.name = "x", .what = "x", .effect = effect, .standard_error = se, .n = n};
  };
  BOOST_TEST(judge(seeded(1.0, 0.4, 5)) == "confirms");      // 1 > 2 * 0.4
  BOOST_TEST(judge(seeded(1.0, 0.5, 5)) == "inconclusive");  // within 2 s.e.
  BOOST_TEST(judge(seeded(-1.0, 0.4, 5)) == "refutes");
  BOOST_TEST(judge(seeded(1.0, 0.0, 2)) == "inconclusive");   // too few seeds
  BOOST_TEST(judge(seeded(0.0, 0.0, 10)) == "inconclusive");  // an exact tie
  Evidence lower = seeded(-1.0, 0.1, 5);
  lower.predicts = Evidence::Predicts::Lower;
  BOOST_TEST(judge(lower) == "confirms");
  Evidence ceiling = seeded(0.0, 0.0, 5);
  ceiling.ceiling = true;
  BOOST_TEST(judge(ceiling) == "inconclusive");
  // Deterministic: the stated tolerance is the uncertainty, n does not matter.
  Evidence det{.name = "d", .what = "d", .effect = 0.02, .tolerance = 0.01, .deterministic = true};
  BOOST_TEST(judge(det) == "confirms");
  det.effect = 0.005;
  BOOST_TEST(judge(det) == "inconclusive");
  det.effect = -0.02;
  BOOST_TEST(judge(det) == "refutes");
  // No difference claimed: inside the band with its noise, or clearly outside.
  Evidence same = seeded(0.1, 0.05, 5);
  same.predicts = Evidence::Predicts::Same;
  same.tolerance = 0.25;
  BOOST_TEST(judge(same) == "confirms");  // 0.1 + 0.1 <= 0.25
  same.effect = 0.2;
  BOOST_TEST(judge(same) == "inconclusive");
  same.effect = -0.5;
  BOOST_TEST(judge(same) == "refutes");  // 0.5 - 0.1 > 0.25
  same.effect = std::nan("");
  BOOST_TEST(judge(same) == "inconclusive");
  // Parts: all confirm, some refute, the rest.
  BOOST_TEST(judge({seeded(1, 0, 5), seeded(1, 0, 5)}) == "confirms");
  BOOST_TEST(judge({seeded(1, 0, 5), seeded(-1, 0, 5)}) == "partly");
  BOOST_TEST(judge({seeded(0, 0, 5), seeded(-1, 0, 5)}) == "refutes");
  BOOST_TEST(judge({seeded(1, 0, 5), seeded(0, 0, 5)}) == "inconclusive");
  BOOST_TEST(contains(error_of([] { judge(std::vector<Evidence>{}); }), "at least one"));
}

BOOST_AUTO_TEST_CASE(finding_builder_shows_and_checks_its_evidence) {
  FindingBuilder f;
  f << "Success 1 against 1.";
  f.add({.name = "gap", .what = "the gap", .effect = 0.0, .n = 5, .ceiling = true});
  const Finding x = f.judged("ucb-sqrt2-lake");
  BOOST_TEST(x.verdict == "inconclusive");
  BOOST_TEST(x.evidence.size() == 1u);
  BOOST_TEST(x.text ==
             "Success 1 against 1 (evidence: the gap 0 ± 0 (2 s.e.), n = 5, both at the ceiling).");
  for (const auto& [key, value] : x.numbers) BOOST_TEST(contains(x.text, format_quoted(value)));
  // A verdict typed by hand must agree with the evidence.
  BOOST_TEST(contains(error_of([] {
                        FindingBuilder g;
                        g.add(
                            {.name = "gap", .what = "gap", .effect = 0.0, .n = 5, .ceiling = true});
                        g.done("confirms", "ucb-sqrt2-lake");
                      }),
                      "evidence gives 'inconclusive'"));
  BOOST_TEST(
      contains(error_of([] { FindingBuilder().judged("ucb-sqrt2-lake"); }), "needs evidence"));
  FindingBuilder h;
  h << "x";
  BOOST_TEST(h.done("inconclusive", "ucb-sqrt2-lake").verdict == "inconclusive");
}

BOOST_AUTO_TEST_CASE(mean_difference_combines_standard_errors) {
  const Evidence e = mean_difference("d", "d", {1, 2, 3}, {0, 0, 0, 0});
  BOOST_TEST(e.effect == 2.0);
  BOOST_TEST(e.n == 3);
  BOOST_TEST(e.standard_error == standard_error({1, 2, 3}), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(standard_error({1, 2, 3}) == 1.0 / std::sqrt(3.0),
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(standard_error({4}) == 0.0);
}

BOOST_AUTO_TEST_CASE(finding_builder_records_every_quoted_number) {
  FindingBuilder f;
  f << "1 iteration gives " << f.num("r1", -412.302) << " and 5 give " << f.num("r5", -373.56)
    << ".";
  const Finding x = f.done("refutes", "lqr-converges-5-10");
  BOOST_TEST(x.text == "1 iteration gives -412.3 and 5 give -373.6.");
  BOOST_TEST(x.numbers.size() == 2u);
  BOOST_TEST(x.numbers[0].first == "r1");
  BOOST_TEST(x.verdict == "refutes");
  BOOST_TEST(contains(error_of([] {
                        FindingBuilder g;
                        g.done("maybe", "lqr-converges-5-10");
                      }),
                      "maybe"));
  BOOST_TEST(contains(error_of([] {
                        FindingBuilder g;
                        g.done("confirms", "no-such-claim");
                      }),
                      "unknown claim id 'no-such-claim'"));
  BOOST_TEST(contains(error_of([] {
                        FindingBuilder g;
                        g.done("confirms");
                      }),
                      "needs a claim id"));
  FindingBuilder h;
  h << "a note";
  BOOST_TEST(h.note("3.x").question == "3.x");
  BOOST_TEST(contains(error_of([] {
                        FindingBuilder g;
                        g.note("9.9");
                      }),
                      "unknown question id '9.9'"));
}

BOOST_AUTO_TEST_CASE(profiles_and_settings_are_validated) {
  BOOST_TEST(to_string(parse_experiment_profile("quick")) == "quick");
  BOOST_TEST(contains(error_of([] { parse_experiment_profile("huge", "--profile"); }),
                      "--profile: 'huge'"));
  ExperimentSettings s;
  s.threads = 0;
  BOOST_TEST(contains(error_of([&] { s.validate(); }), "threads: 0"));
}

BOOST_AUTO_TEST_CASE(sweeps_are_sorted_without_repeats_and_long_enough) {
  ExperimentSettings s;
  BOOST_TEST(s.sweep("x", "c", {3.0, 1.0, 3.0}) == (std::vector<double>{1.0, 3.0}));
  s.params["c"] = {20.0, 0.5, 20.0};
  BOOST_TEST(s.sweep("x", "c", {1.0}) == (std::vector<double>{0.5, 20.0}));
  BOOST_TEST(s.int_sweep("x", "c", {1}) == (std::vector<int>{1, 20}));  // 0.5 rounds to 1
  s.params["n"] = {5.0, 5.0};
  BOOST_TEST(contains(error_of([&] {
                        s.int_sweep("dyna-planning", "n", {0, 5}, 2);
                      }),
                      "dyna-planning.n: needs at least 2 different values (got 1)"));
}

namespace {

// A spec over a two-column table, and a result that matches it.
ExperimentSpec toy_spec() {
  ExperimentSpec s;
  s.name = "toy";
  s.family = "mpc";
  s.title = "a toy";
  s.questions = {"3.1", "3.x"};
  Series line;
  line.x = "k";
  line.y = "reward";
  line.title = "reward";
  Series sweep;
  sweep.x = "k";
  sweep.y = "time_*";
  sweep.title = "time {}";
  s.figures = {{"", "toy figure", {{"k", "reward", {line, sweep}}}}};
  s.run = [](const ExperimentSettings&) { return ExperimentResult{}; };
  return s;
}

ExperimentResult toy_result() {
  ExperimentResult e;
  e.name = "toy";
  CsvTable t;
  t.header = {"k", "reward", "time_a", "time_b"};
  t.rows = {{1, -400, 1, 2}, {5, -370, 3, 4}};
  e.tables.push_back({"", "toy table", t});
  FindingBuilder f;
  f << "converged";
  e.findings.push_back(f.done("confirms", "lqr-converges-5-10"));
  FindingBuilder g;
  g << "a note on the first question";
  e.findings.push_back(g.done());
  return e;
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_result_is_checked_against_its_spec) {
  const ExperimentSpec spec = toy_spec();
  check_result(spec, toy_result());  // no error
  BOOST_TEST(finding_question(spec, toy_result().findings[1]) == "3.1");
  BOOST_TEST(series_columns(spec.figures[0].panels[0].series[1], toy_result().tables[0].table,
                            "toy") == (std::vector<std::string>{"time_a", "time_b"}));

  ExperimentResult missing_column = toy_result();
  missing_column.tables[0].table.header[1] = "total_reward";
  BOOST_TEST(contains(error_of([&] { check_result(spec, missing_column); }),
                      "reads y column 'reward', which the table lacks"));
  ExperimentResult no_pattern_match = toy_result();
  no_pattern_match.tables[0].table.header = {"k", "reward", "cost_a", "cost_b"};
  BOOST_TEST(contains(error_of([&] { check_result(spec, no_pattern_match); }),
                      "pattern 'time_*' matches no column"));
  ExperimentResult other_task = toy_result();
  FindingBuilder f;
  f << "a claim of another task";
  other_task.findings.push_back(f.done("confirms", "dyna-n-plus-1"));
  BOOST_TEST(contains(error_of([&] { check_result(spec, other_task); }),
                      "claim 'dyna-n-plus-1' belongs to no question of the spec"));
  ExperimentResult other_question = toy_result();
  FindingBuilder g;
  g << "a note on another question";
  other_question.findings.push_back(g.note("1.1"));
  BOOST_TEST(contains(error_of([&] { check_result(spec, other_question); }),
                      "question '1.1' is not one of the spec's"));
  ExperimentResult no_table = toy_result();
  no_table.tables[0].suffix = "other";
  BOOST_TEST(contains(error_of([&] { check_result(spec, no_table); }), "no table ''"));
}

BOOST_AUTO_TEST_CASE(run_experiment_validates_settings_and_names_the_result) {
  ExperimentSpec spec = toy_spec();
  spec.params = {{"lqr_iter", "caps", 1, 100, true, true}};
  spec.run = [](const ExperimentSettings&) { return toy_result(); };
  ExperimentSettings s;
  s.params["lqr_iter"] = {0.5};
  BOOST_TEST(contains(error_of([&] { run_experiment(spec, s); }), "toy.lqr_iter = 0.5"));
  s.params["lqr_iter"] = {5};
  BOOST_TEST(run_experiment(spec, s).name == "toy");
  s.params = {{"horizon", {10}}};
  BOOST_TEST(contains(error_of([&] { run_experiment(spec, s); }),
                      "toy.horizon: unknown setting (valid: lqr_iter)"));
}

BOOST_AUTO_TEST_SUITE_END()
