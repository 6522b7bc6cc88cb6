#pragma once
// Small parsing and output helpers shared by the subcommands.

#include <string>
#include <vector>

#include <lookahead/dynamics/types.hpp>

namespace lookahead::cli {

/// `text` as a double; Error "<what>: '<text>' is not a number" otherwise.
double parse_number(const std::string& text, const std::string& what);
/// Comma-separated numbers, e.g. "3.14,0"; `what` names the flag in errors.
Vec parse_vector(const std::string& text, const std::string& what);
std::vector<std::string> split(const std::string& s, char sep);
/// Writes `content` to stdout for "-", else atomically to the file (creating
/// its parent directories).
void write_output(const std::string& path, const std::string& content);

}  // namespace lookahead::cli
