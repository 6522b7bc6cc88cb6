// The shared experiment types: number formatting in findings, profiles and
// settings validation.
#include <cmath>

#include <boost/test/unit_test.hpp>

#include <lookahead/dynamics/experiment.hpp>

#include "../test_support.hpp"

using namespace lookahead;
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

BOOST_AUTO_TEST_CASE(finding_builder_records_every_quoted_number) {
  FindingBuilder f;
  f << "1 iteration gives " << f.num("r1", -412.302) << " and 5 give " << f.num("r5", -373.56)
    << ".";
  const Finding x = f.done("refutes", "LQR converges in 5-10 iterations");
  BOOST_TEST(x.text == "1 iteration gives -412.3 and 5 give -373.6.");
  BOOST_TEST(x.numbers.size() == 2u);
  BOOST_TEST(x.numbers[0].first == "r1");
  BOOST_TEST(x.verdict == "refutes");
  BOOST_TEST(contains(error_of([] {
                        FindingBuilder g;
                        g.done("maybe");
                      }),
                      "maybe"));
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

BOOST_AUTO_TEST_SUITE_END()
