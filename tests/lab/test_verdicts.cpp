// The verdict rule applied to every finding of the tiny report: each
// finding that tests a claim carries the evidence its verdict rests on (its
// effect, spread and n, quoted in its text), and its verdict is judge() of
// that evidence, so no verdict contradicts its own numbers.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <string>

#include <lookahead/lab/experiment.hpp>

#include "lab_test_support.hpp"

using namespace lookahead::lab;

namespace {

bool recorded(const Finding& f, const std::string& name) {
  return std::any_of(f.numbers.begin(), f.numbers.end(),
                     [&](const auto& p) { return p.first == name; });
}

}  // namespace

BOOST_AUTO_TEST_SUITE(verdicts)

BOOST_AUTO_TEST_CASE(every_tiny_verdict_is_judge_of_its_evidence) {
  ExperimentSettings s;
  s.profile = ExperimentProfile::Tiny;
  s.threads = 2;
  int judged = 0;
  for (const ExperimentSpec* spec : experiments()) {
    const ExperimentResult r = lookahead::test::run_registered(spec->name, s);
    for (const Finding& f : r.findings) {
      if (f.verdict.empty()) {
        BOOST_TEST(f.evidence.empty(), spec->name);
        continue;
      }
      BOOST_TEST_CONTEXT(spec->name << " / " << f.claim) {
        BOOST_TEST(!f.evidence.empty());
        if (f.evidence.empty()) continue;
        BOOST_TEST(f.verdict == judge(f.evidence));
        lookahead::test::check_quoted_numbers(f);
        for (const Evidence& e : f.evidence) {
          if (!std::isfinite(e.effect)) continue;  // shown as "not measured"
          BOOST_TEST(recorded(f, e.name + "_effect"), e.name);
          BOOST_TEST(recorded(f, e.name + "_n"), e.name);
          BOOST_TEST((recorded(f, e.name + "_2se") || recorded(f, e.name + "_tolerance")), e.name);
        }
        ++judged;
      }
    }
  }
  BOOST_TEST(judged >= 30);
}

BOOST_AUTO_TEST_SUITE_END()
