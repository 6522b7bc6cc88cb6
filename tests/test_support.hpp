#pragma once
// Helpers shared by the test suites: paths of the vendored reference data,
// and the message of an expected lookahead::Error.

#include <boost/test/unit_test.hpp>

#include <functional>
#include <string>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

namespace lookahead::test {

inline std::string reference_path(const std::string& file) {
  return std::string(LOOKAHEAD_REFERENCE_DIR) + "/" + file;
}

inline CsvTable reference_table(const std::string& file) {
  return read_csv(reference_path(file));
}

/// what() of the lookahead::Error that f throws, or "no error".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace lookahead::test
