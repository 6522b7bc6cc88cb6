#pragma once
/// \file
/// The one exception type of lookahead: misuse (bad options, wrong sizes,
/// malformed files) throws lookahead::Error with a message that names the
/// thing and the value. What an algorithm did is a status, never an Error.

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lookahead {

/// Thrown for invalid input at a library boundary.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Builds an Error message from streamable parts: `throw make_error("dt = ", dt, " must be > 0")`.
template <typename... Parts>
Error make_error(Parts&&... parts) {
  std::ostringstream os;
  os.precision(17);
  (os << ... << std::forward<Parts>(parts));
  return Error(os.str());
}

/// The items separated by `sep`: the "(valid: a, b, c)" of error messages.
inline std::string join(const std::vector<std::string>& items, std::string_view sep = ", ") {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out.append(sep);
    out.append(item);
  }
  return out;
}

}  // namespace lookahead
