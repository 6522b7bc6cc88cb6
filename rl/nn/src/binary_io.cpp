#include <lookahead/rl/nn/binary_io.hpp>

#include <bit>
#include <cstring>
#include <utility>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::nn {

namespace {

// Byte by byte rather than memcpy, so the files are little-endian on any
// host; compilers turn these loops into single loads and stores.
template <typename Unsigned>
void store_le(char* p, Unsigned v) {
  for (std::size_t i = 0; i < sizeof v; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xffu);
}

template <typename Unsigned>
Unsigned load_le(const char* p) {
  Unsigned v = 0;
  for (std::size_t i = 0; i < sizeof v; ++i)
    v |= static_cast<Unsigned>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

template <typename Unsigned>
void append_le(std::string& out, Unsigned v) {
  char b[sizeof v];
  store_le(b, v);
  out.append(b, sizeof b);
}

// Whole vectors at once: the replay buffer makes up most of a checkpoint.
// (n = 0 returns first: an empty Vec's data() may be null, which memcpy must not see.)
constexpr bool kLittleEndianHost = std::endian::native == std::endian::little;

void store_f64s(char* p, const double* v, std::size_t n) {
  if (n == 0) return;
  if constexpr (kLittleEndianHost) {
    std::memcpy(p, v, 8 * n);
  } else {
    for (std::size_t i = 0; i < n; ++i) store_le(p + 8 * i, std::bit_cast<std::uint64_t>(v[i]));
  }
}

void load_f64s(double* v, const char* p, std::size_t n) {
  if (n == 0) return;
  if constexpr (kLittleEndianHost) {
    std::memcpy(v, p, 8 * n);
  } else {
    for (std::size_t i = 0; i < n; ++i)
      v[i] = std::bit_cast<double>(load_le<std::uint64_t>(p + 8 * i));
  }
}

}  // namespace

bool ends_with_checksum(std::string_view bytes) {
  constexpr std::size_t n = sizeof(std::uint64_t);
  if (bytes.size() < n) return false;
  const std::string_view body = bytes.substr(0, bytes.size() - n);
  return load_le<std::uint64_t>(bytes.data() + body.size()) == fnv1a64(body);
}

void BinaryWriter::u32(std::uint32_t v) {
  append_le(bytes_, v);
}

void BinaryWriter::u64(std::uint64_t v) {
  append_le(bytes_, v);
}

void BinaryWriter::f64(double v) {
  append_le(bytes_, std::bit_cast<std::uint64_t>(v));
}

void BinaryWriter::str(std::string_view s) {
  u64(s.size());
  raw(s);
}

void BinaryWriter::vec(const Eigen::Ref<const Vec>& v) {
  const auto n = static_cast<std::size_t>(v.size());
  u64(n);
  const std::size_t at = bytes_.size();
  bytes_.resize(at + 8 * n);
  store_f64s(bytes_.data() + at, v.data(), n);
}

void BinaryWriter::set_u64_at(std::size_t offset, std::uint64_t v) {
  if (offset > bytes_.size() || bytes_.size() - offset < sizeof v)
    throw make_error("BinaryWriter::set_u64_at: offset ", offset, " is not 8 bytes inside the ",
                     bytes_.size(), " written");
  store_le(bytes_.data() + offset, v);
}

BinaryReader::BinaryReader(std::string_view bytes, std::string source, std::string what)
    : bytes_(bytes), source_(std::move(source)), what_(std::move(what)) {}

const char* BinaryReader::take(std::size_t n) {
  if (n > remaining())
    throw make_error(source_, ": truncated ", what_, " (", n, " bytes needed at byte ", pos_, ", ",
                     remaining(), " left)");
  const char* p = bytes_.data() + pos_;
  pos_ += n;
  return p;
}

std::uint32_t BinaryReader::u32() {
  return load_le<std::uint32_t>(take(4));
}

std::uint64_t BinaryReader::u64() {
  return load_le<std::uint64_t>(take(8));
}

double BinaryReader::f64() {
  return std::bit_cast<double>(u64());
}

std::size_t BinaryReader::count(std::size_t element_size) {
  if (element_size == 0) throw make_error("BinaryReader::count: element_size must be > 0");
  const std::size_t at = pos_;
  const std::uint64_t n = u64();
  if (n > remaining() / element_size)
    throw make_error(source_, ": damaged ", what_, " (a length of ", n, " at byte ", at,
                     " runs past the end)");
  return static_cast<std::size_t>(n);
}

std::string BinaryReader::str() {
  const std::size_t n = count(1);
  return std::string(take(n), n);
}

Vec BinaryReader::vec() {
  const std::size_t n = count(sizeof(double));
  Vec v(static_cast<Eigen::Index>(n));
  load_f64s(v.data(), take(8 * n), n);
  return v;
}

}  // namespace lookahead::nn
