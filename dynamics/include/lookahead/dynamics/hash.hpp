#pragma once
/// \file
/// 64-bit FNV-1a: the checksum of the project's file formats (networks,
/// checkpoints, value files) and the name of stored results (cells, the
/// program's identity). One definition, so every format hashes alike.

#include <cstdint>
#include <string_view>

namespace lookahead {

/// FNV-1a's offset basis: the hash of no bytes.
inline constexpr std::uint64_t kFnv1aBasis = 0xcbf29ce484222325ULL;

/// The FNV-1a-64 of `bytes`; `h` continues the hash of earlier bytes, so a
/// stream can be hashed chunk by chunk.
inline std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = kFnv1aBasis) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace lookahead
