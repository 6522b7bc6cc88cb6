#pragma once
/// \file
/// A versioned binary checkpoint of an Mlp: architecture and parameters.
///
/// Layout, all integers and doubles little-endian (binary_io.hpp):
///   magic "LKHDMLP\0" (8 bytes) | u32 format version | u64 total file length |
///   u32 input size | u32 layer count L | L x (u32 kind, u32 size) |
///   u64 parameter count P | P x f64 parameters | u64 FNV-1a-64 of all preceding bytes.
/// The length field lets truncation be told apart from corruption; the
/// checksum catches flipped bytes anywhere else.

#include <cstdint>
#include <string>
#include <string_view>

#include <lookahead/rl/nn/binary_io.hpp>  // fnv1a64, the checksum
#include <lookahead/rl/nn/mlp.hpp>

namespace lookahead::nn {

/// The format version this build writes and reads.
inline constexpr std::uint32_t kMlpFormatVersion = 1;

/// The network as bytes of the format above.
std::string serialize_mlp(const Mlp& mlp);
/// Rebuilds a network from bytes; `source` names them in errors. Error says
/// which check failed: "truncated", "wrong magic", "unsupported format
/// version", "checksum mismatch" (corrupted), or a malformed architecture.
Mlp deserialize_mlp(std::string_view bytes, const std::string& source);

/// Writes serialize_mlp(mlp) to `path` atomically (temporary file, then rename).
void save_mlp(const Mlp& mlp, const std::string& path);
/// Reads a network written by save_mlp; Error as deserialize_mlp, naming the path.
Mlp load_mlp(const std::string& path);
/// Loads parameters into an existing network whose architecture must equal
/// the file's; otherwise Error "architecture mismatch" with both described.
void load_mlp_parameters(const std::string& path, Mlp& into);

}  // namespace lookahead::nn
