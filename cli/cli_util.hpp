#pragma once
// Small parsing and output helpers shared by the subcommands.

#include <string>
#include <vector>

#include <lookahead/dynamics/types.hpp>

namespace lookahead::cli {

/// `text` as a finite decimal number (the whole text: no spaces, hex, inf or
/// nan); Error "<what>: '<text>' is not a number" otherwise.
double parse_number(const std::string& text, const std::string& what);
/// A finite decimal number in [lo, hi]; Error naming `what` and the value.
double parse_real(const std::string& text, const std::string& what, double lo, double hi);
/// A whole decimal number (optional sign, digits only: no hex, octal,
/// exponent or spaces) in [lo, hi]; Error naming `what` and the value, also
/// for one too large to represent.
long long parse_integer(const std::string& text, const std::string& what, long long lo,
                        long long hi);
/// A number as limits print it: whole numbers without a decimal point, up
/// to 10 significant digits otherwise ("1e+06" style for big ones).
std::string number_text(double v);
/// Comma-separated numbers, e.g. "3.14,0"; `what` names the flag in errors.
Vec parse_vector(const std::string& text, const std::string& what);
std::vector<std::string> split(const std::string& s, char sep);
/// Writes `content` to stdout for "-", else atomically to the file (creating
/// its parent directories).
void write_output(const std::string& path, const std::string& content);

}  // namespace lookahead::cli
