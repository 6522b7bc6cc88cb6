#pragma once
/// \file
/// Little-endian binary fields, written and read back with a bounds check on
/// every read: the byte layer of the network files (serialization.hpp) and of
/// the MuZero checkpoint.
///
/// Fields: u32, u64, i64 (two's complement) and f64 (IEEE bits) as 4 or 8
/// little-endian bytes, whatever the host; a string is a u64 length and its
/// bytes; a vector is a u64 count and its f64 entries. Both formats end with
/// the FNV-1a-64 of every byte before it (append_checksum / ends_with_checksum).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Core>

#include <lookahead/dynamics/hash.hpp>
#include <lookahead/dynamics/types.hpp>

namespace lookahead::nn {

/// 64-bit FNV-1a of `bytes` (the checksum of the formats; dynamics/hash.hpp).
using lookahead::fnv1a64;

/// Whether `bytes` end with a u64 FNV-1a-64 of all bytes before it (false if
/// there are fewer than 8 bytes).
bool ends_with_checksum(std::string_view bytes);

/// Appends fields to a growing byte string.
class BinaryWriter {
 public:
  void raw(std::string_view bytes) { bytes_.append(bytes); }
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v);
  /// u64 length, then the bytes.
  void str(std::string_view s);
  /// u64 count, then the entries as f64.
  void vec(const Eigen::Ref<const Vec>& v);
  /// Overwrites the u64 at byte `offset`, written earlier (a length known
  /// only at the end); Error if it does not lie inside what was written.
  void set_u64_at(std::size_t offset, std::uint64_t v);
  /// Appends the u64 FNV-1a-64 of everything written so far.
  void append_checksum() { u64(fnv1a64(bytes_)); }

  std::size_t size() const { return bytes_.size(); }
  const std::string& bytes() const { return bytes_; }
  /// Hands the bytes over; the writer is empty afterwards.
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads fields in order from bytes it does not own (they must outlive it).
/// A read past the end throws Error "<source>: truncated <what> (...)", a
/// length or count larger than the bytes left "<source>: damaged <what>
/// (...)": a file that lies about its sizes can neither walk off the buffer
/// nor ask for an enormous allocation.
class BinaryReader {
 public:
  /// `source` names the bytes (a path), `what` their kind ("network file").
  BinaryReader(std::string_view bytes, std::string source, std::string what);

  void skip(std::size_t n) { take(n); }
  std::uint32_t u32();
  std::uint64_t u64();
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64();
  /// A u64 count of elements of `element_size` bytes each (> 0), checked
  /// against the bytes left.
  std::size_t count(std::size_t element_size);
  /// A string written by BinaryWriter::str.
  std::string str();
  /// A vector written by BinaryWriter::vec.
  Vec vec();

  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  // The next n bytes, after the bounds check.
  const char* take(std::size_t n);

  std::string_view bytes_;
  std::string source_;
  std::string what_;
  std::size_t pos_ = 0;
};

}  // namespace lookahead::nn
