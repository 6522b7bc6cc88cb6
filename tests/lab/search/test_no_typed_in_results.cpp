// No measured result is typed into the lab: search-pendulum once carried the
// MPC rewards (−412.3, −373.56) and the optima (295.30, 280.94) of its
// starts as constants. They are computed now; this test fails when one of
// them comes back as a literal anywhere in lab/src.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <lookahead/dynamics/csv.hpp>

#include "lab_test_support.hpp"

namespace fs = std::filesystem;

namespace {

// <repo>/lab/src, found from the reference data's <repo>/tests/data/reference.
fs::path lab_sources() {
  return fs::path(LOOKAHEAD_REFERENCE_DIR).parent_path().parent_path().parent_path() / "lab" /
         "src";
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lab_search_sources)

BOOST_AUTO_TEST_CASE(the_pendulum_comparison_is_not_typed_in) {
  const fs::path root = lab_sources();
  BOOST_TEST_REQUIRE(fs::is_directory(root / "search"), root.string());
  const std::vector<std::string> literals{"412.3", "373.56", "295.30", "280.94"};
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const std::string text = lookahead::read_text_file(entry.path().string());
    std::istringstream lines(text);
    std::string line;
    for (int n = 1; std::getline(lines, line); ++n)
      for (const std::string& l : literals) {
        const bool found = line.find(l) != std::string::npos;
        BOOST_TEST(!found, entry.path().string() + ":" + std::to_string(n) + " types in " + l +
                               ": " + line);
      }
  }
  BOOST_TEST(files > 0);
}

BOOST_AUTO_TEST_SUITE_END()
