#pragma once
// Small parsing and output helpers shared by the subcommands.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include <lookahead/dynamics/output_set.hpp>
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

/// A CLI11 check for text options: "" (a flag given an empty value) is an
/// error rather than the option's default.
std::string refuse_empty(const std::string& text);

/// The handle add_optional_output gives for an output that was not asked for.
inline constexpr OutputSet::Handle kNoOutput = static_cast<OutputSet::Handle>(-1);
/// `outputs.add(flag, path)`, or kNoOutput when `path` is empty (the flag
/// was not given).
OutputSet::Handle add_optional_output(OutputSet& outputs, const std::string& flag,
                                      const std::string& path);

/// The largest --seed (2^32 - 1): every generator seeds from it exactly, and
/// seed + i for the runs of a command stays far from wrapping.
inline constexpr std::uint64_t kMaxFlagSeed = 4294967295ULL;

/// `j` as indented JSON text with a final newline. Text that is not UTF-8
/// (a path or command line in another encoding) is written with U+FFFD in
/// place of the bad bytes instead of failing the run after its work.
std::string json_text(const nlohmann::json& j);

/// The pre-flight check of a run's memory: Error unless `bytes` (an estimate
/// of what the run will hold at once) fits in `limit_gib` GiB. `what` names
/// the sizes behind the estimate ("--samples 100000 x --horizon 1000"),
/// `flag` the option that raises the limit.
void check_memory(double bytes, double limit_gib, const std::string& what, const std::string& flag);

/// What identifies this program's numbers: the version and a hash of the
/// executable itself ("0.1.0+3f2a..."), so that cells stored by another build
/// are never mixed into a result. The version alone when the executable
/// cannot be read.
const std::string& program_identity();

}  // namespace lookahead::cli
