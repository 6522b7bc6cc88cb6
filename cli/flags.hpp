#pragma once
// Numeric flags parsed strictly and the same way everywhere: decimal, the
// whole text, within the flag's documented range — never hex or octal, never
// a wrapped negative, never a silent default. CLI11 sees a string; the
// number is parsed here and a bad one is a parse error naming the flag and
// the value (exit 2).

#include <limits>
#include <optional>
#include <string>
#include <type_traits>

#include <CLI/CLI.hpp>

#include "cli_util.hpp"

namespace lookahead::cli {

namespace detail {

// The flag's first long name ("--iterations" of "--iterations,--lqr-iter").
inline std::string flag_name(const std::string& names) {
  const auto comma = names.find(',');
  return comma == std::string::npos ? names : names.substr(0, comma);
}

template <class T>
std::string range_text(T lo, T hi) {
  return " [" + lookahead::cli::number_text(static_cast<double>(lo)) + ", " +
         lookahead::cli::number_text(static_cast<double>(hi)) + "]";
}

template <class T>
T parse_as(const std::string& text, const std::string& what, T lo, T hi) {
  if constexpr (std::is_integral_v<T>) {
    return static_cast<T>(
        parse_integer(text, what, static_cast<long long>(lo), static_cast<long long>(hi)));
  } else {
    return static_cast<T>(parse_real(text, what, lo, hi));
  }
}

// The option: CLI11 hands over the text, parse_as checks it, and the value
// lands in `target` (a T, or a std::optional<T>).
template <class T, class Target>
CLI::Option* add_checked(CLI::App* cmd, const std::string& names, Target& target,
                         const std::string& description, T lo, T hi) {
  const std::string flag = flag_name(names);
  return cmd
      ->add_option_function<std::string>(
          names,
          [&target, flag, lo, hi](const std::string& text) {
            try {
              target = parse_as<T>(text, flag, lo, hi);
            } catch (const std::exception& e) {
              throw CLI::ValidationError(e.what());
            }
          },
          description + range_text(lo, hi))
      ->type_name(std::is_integral_v<T> ? "INT" : "NUMBER");
}

}  // namespace detail

/// A numeric option whose value must lie in [lo, hi]; the range is added to
/// the help text. Integers take an optional sign and decimal digits only;
/// reals a finite decimal number. An out-of-range or malformed value is a
/// parse error "<flag>: '<text>' ...".
template <class T>
CLI::Option* add_number(CLI::App* cmd, const std::string& names, T& target,
                        const std::string& description, T lo, T hi) {
  return detail::add_checked<T>(cmd, names, target, description, lo, hi);
}

/// The same for an optional setting: unset keeps nullopt (the library's
/// default), a given value is checked like any other.
template <class T>
CLI::Option* add_number(CLI::App* cmd, const std::string& names, std::optional<T>& target,
                        const std::string& description, T lo, T hi) {
  return detail::add_checked<T>(cmd, names, target, description, lo, hi);
}

}  // namespace lookahead::cli
