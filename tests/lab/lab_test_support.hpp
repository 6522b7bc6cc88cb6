#pragma once
// Helpers of the lab's suites: the checks every experiment's result must pass.

#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>

#include <lookahead/lab/experiment.hpp>

#include "../test_support.hpp"

namespace lookahead::test {

/// A finding records numbers, and each is finite and printed in its text.
inline void check_quoted_numbers(const lab::Finding& f) {
  BOOST_TEST(!f.numbers.empty());
  for (const auto& [key, value] : f.numbers) {
    BOOST_TEST(std::isfinite(value), key);
    BOOST_TEST(f.text.find(lab::format_quoted(value)) != std::string::npos, key);
  }
}

/// Runs the registered experiment `name` (run_experiment checks its tables
/// against its figures and its findings against the questions).
inline lab::ExperimentResult run_registered(const std::string& name,
                                            const lab::ExperimentSettings& s) {
  return lab::run_experiment(lab::find_experiment(name), s);
}

}  // namespace lookahead::test
