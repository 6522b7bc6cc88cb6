#include "cli_util.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/hash.hpp>

namespace lookahead::cli {

double parse_number(const std::string& text, const std::string& what) {
  const char* first = text.data();
  const char* last = first + text.size();
  if (first != last && *first == '+') ++first;  // from_chars takes no '+'
  double v = 0.0;
  const auto [end, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (first == last || ec == std::errc::invalid_argument || end != last || *first == '+')
    throw make_error(what, ": '", text, "' is not a number");
  if (ec == std::errc::result_out_of_range || !std::isfinite(v))
    throw make_error(what, ": '", text, "' is not a finite number");
  return v;
}

double parse_real(const std::string& text, const std::string& what, double lo, double hi) {
  const double v = parse_number(text, what);
  if (!(v >= lo && v <= hi))
    throw make_error(what, ": ", text, " is out of range [", number_text(lo), ", ", number_text(hi),
                     "]");
  return v;
}

long long parse_integer(const std::string& text, const std::string& what, long long lo,
                        long long hi) {
  const char* first = text.data();
  const char* last = first + text.size();
  if (first != last && *first == '+') ++first;
  bool digits = first != last;
  for (const char* p = (first != last && *first == '-') ? first + 1 : first; p != last; ++p)
    digits = digits && *p >= '0' && *p <= '9';
  if (!digits || (last - first == 1 && *first == '-'))
    throw make_error(what, ": '", text, "' is not a whole number");
  long long v = 0;
  const auto [end, ec] = std::from_chars(first, last, v, 10);
  if (ec == std::errc::result_out_of_range || end != last || v < lo || v > hi)
    throw make_error(what, ": ", text, " is out of range [", number_text(static_cast<double>(lo)),
                     ", ", number_text(static_cast<double>(hi)), "]");
  return v;
}

std::string number_text(double v) {
  char buf[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream is(s);
  while (std::getline(is, item, sep)) out.push_back(item);
  return out;
}

Vec parse_vector(const std::string& text, const std::string& what) {
  const auto parts = split(text, ',');
  if (parts.empty()) throw make_error(what, ": '", text, "' has no values");
  Vec v(static_cast<Eigen::Index>(parts.size()));
  for (std::size_t i = 0; i < parts.size(); ++i)
    v(static_cast<Eigen::Index>(i)) =
        parse_number(parts[i], what + " value " + std::to_string(i + 1));
  return v;
}

std::string refuse_empty(const std::string& text) {
  return text.empty() ? "the value is empty (leave the option out for its default)" : "";
}

OutputSet::Handle add_optional_output(OutputSet& outputs, const std::string& flag,
                                      const std::string& path) {
  return path.empty() ? kNoOutput : outputs.add(flag, path);
}

std::string json_text(const nlohmann::json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void check_memory(double bytes, double limit_gib, const std::string& what,
                  const std::string& flag) {
  constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
  if (bytes <= limit_gib * kGiB) return;
  std::ostringstream os;
  os.precision(3);
  os << what << " needs about " << bytes / kGiB << " GiB of memory, more than the limit of "
     << limit_gib << " GiB (" << flag << " raises it)";
  throw Error(os.str());
}

const std::string& program_identity() {
  static const std::string identity = [] {
    std::string id = LOOKAHEAD_VERSION;
    std::ifstream exe("/proc/self/exe", std::ios::binary);
    if (!exe) return id;
    std::uint64_t h = kFnv1aBasis;  // FNV-1a over the bytes, chunk by chunk
    char buf[1 << 16];
    while (exe.read(buf, sizeof buf) || exe.gcount() > 0) {
      h = fnv1a64(std::string_view(buf, static_cast<std::size_t>(exe.gcount())), h);
      if (!exe) break;
    }
    char hex[24];
    std::snprintf(hex, sizeof hex, "+%016llx", static_cast<unsigned long long>(h));
    return id + hex;
  }();
  return identity;
}

}  // namespace lookahead::cli
