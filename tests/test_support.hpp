#pragma once
// Helpers shared by the test suites: paths of the vendored reference data.

#include <string>

#include <lookahead/dynamics/csv.hpp>

namespace lookahead::test {

inline std::string reference_path(const std::string& file) {
  return std::string(LOOKAHEAD_REFERENCE_DIR) + "/" + file;
}

inline CsvTable reference_table(const std::string& file) {
  return read_csv(reference_path(file));
}

}  // namespace lookahead::test
