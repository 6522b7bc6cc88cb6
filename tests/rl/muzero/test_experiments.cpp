// The MuZero experiments at the Tiny profile: every table is filled, the
// findings quote only recorded numbers, and results do not depend on the
// number of threads (wall-time columns aside).
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/experiments.hpp>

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

BOOST_AUTO_TEST_SUITE_END()
