// The byte layer of the network files and the MuZero checkpoint: fields are
// little-endian whatever the host, read back exactly, and every read past the
// end or length beyond the bytes is an Error naming the source.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <lookahead/rl/nn/binary_io.hpp>
#include <lookahead/rl/nn/serialization.hpp>

#include "nn_test_support.hpp"

using namespace lookahead;
using namespace lookahead::nn;
using namespace lookahead::nn::test;

namespace {

std::string hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    out += digits[u >> 4];
    out += digits[u & 0xf];
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_nn_binary_io)

BOOST_AUTO_TEST_CASE(fields_are_little_endian) {
  BinaryWriter w;
  w.u32(0x01020304u);
  w.u64(0x0102030405060708ull);
  w.i64(-2);
  w.f64(1.0);
  w.str("ab");
  w.vec(Vec::Constant(1, -2.0));
  BOOST_TEST(hex(w.bytes()) ==
             "04030201"
             "0807060504030201"
             "feffffffffffffff"
             "000000000000f03f"
             "0200000000000000"
             "6162"
             "0100000000000000"
             "00000000000000c0");
}

BOOST_AUTO_TEST_CASE(round_trip_is_exact) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Vec v(4);
  v << 0.1, -0.0, std::numeric_limits<double>::infinity(), nan;
  BinaryWriter w;
  w.u32(std::numeric_limits<std::uint32_t>::max());
  w.u64(std::numeric_limits<std::uint64_t>::max());
  w.i64(std::numeric_limits<std::int64_t>::min());
  w.f64(std::numeric_limits<double>::denorm_min());
  w.str(std::string("with\0nul", 8));
  w.str("");
  w.vec(v);
  w.vec(Vec());
  const std::string bytes = w.take();
  BinaryReader r(bytes, "mem", "test data");
  BOOST_TEST(r.u32() == std::numeric_limits<std::uint32_t>::max());
  BOOST_TEST(r.u64() == std::numeric_limits<std::uint64_t>::max());
  BOOST_TEST(r.i64() == std::numeric_limits<std::int64_t>::min());
  BOOST_TEST(r.f64() == std::numeric_limits<double>::denorm_min());
  BOOST_TEST(r.str() == std::string("with\0nul", 8));
  BOOST_TEST(r.str().empty());
  const Vec back = r.vec();
  BOOST_REQUIRE_EQUAL(back.size(), 4);
  BOOST_TEST(back(0) == 0.1);
  BOOST_TEST(std::signbit(back(1)));
  BOOST_TEST(std::isinf(back(2)));
  BOOST_TEST(std::isnan(back(3)));
  BOOST_TEST(r.vec().size() == 0);
  BOOST_TEST(r.at_end());
  BOOST_TEST(r.position() == bytes.size());
}

BOOST_AUTO_TEST_CASE(reads_past_the_end_are_named_errors) {
  BinaryWriter w;
  w.u32(7);
  const std::string four = w.bytes();
  {
    BinaryReader r(four, "short.bin", "network file");
    BOOST_CHECK_EXCEPTION(r.u64(), Error, MessageHas{"short.bin: truncated network file"});
    // A failed read consumes nothing.
    BOOST_TEST(r.position() == 0u);
    BOOST_TEST(r.u32() == 7u);
    BOOST_CHECK_EXCEPTION(r.u32(), Error, MessageHas{"truncated"});
    BOOST_CHECK_EXCEPTION(r.skip(1), Error, MessageHas{"truncated"});
  }
  // A length or count that the bytes left cannot hold: "damaged", and no
  // allocation of that size is attempted.
  BinaryWriter lying;
  lying.u64(std::numeric_limits<std::uint64_t>::max());
  lying.u64(3);
  for (const int kind : {0, 1, 2}) {
    BinaryReader r(lying.bytes(), "lie.bin", "checkpoint");
    const MessageHas damaged{"lie.bin: damaged checkpoint (a length of 18446744073709551615"};
    if (kind == 0) BOOST_CHECK_EXCEPTION(r.str(), Error, damaged);
    if (kind == 1) BOOST_CHECK_EXCEPTION(r.vec(), Error, damaged);
    if (kind == 2) BOOST_CHECK_EXCEPTION(r.count(8), Error, damaged);
  }
  // 3 elements of 8 bytes, 0 bytes left; 3 of 0 bytes would be a misuse.
  BinaryReader r(lying.bytes(), "lie.bin", "checkpoint");
  r.skip(8);
  BOOST_CHECK_EXCEPTION(r.count(8), Error, MessageHas{"damaged checkpoint"});
  BinaryReader zero(lying.bytes(), "lie.bin", "checkpoint");
  BOOST_CHECK_THROW(zero.count(0), Error);
}

BOOST_AUTO_TEST_CASE(length_patch_and_checksum) {
  BinaryWriter w;
  w.u32(1);
  w.u64(0);
  w.set_u64_at(4, 0x1122334455667788ull);
  BOOST_TEST(hex(w.bytes()) == "010000008877665544332211");
  BOOST_CHECK_THROW(w.set_u64_at(5, 1), Error);
  BOOST_CHECK_THROW(w.set_u64_at(100, 1), Error);
  BOOST_TEST(!ends_with_checksum(w.bytes()));
  w.append_checksum();
  BOOST_TEST(w.size() == 20u);
  BOOST_TEST(ends_with_checksum(w.bytes()));
  std::string flipped = w.bytes();
  flipped[2] = static_cast<char>(flipped[2] ^ 1);
  BOOST_TEST(!ends_with_checksum(flipped));
  BOOST_TEST(!ends_with_checksum("1234567"));
  // Eight bytes holding the checksum of nothing.
  BinaryWriter empty;
  empty.append_checksum();
  BOOST_TEST(ends_with_checksum(empty.bytes()));
}

BOOST_AUTO_TEST_CASE(network_file_bytes_are_pinned) {
  // The format of serialization.hpp, byte for byte: a 1 -> 1 linear layer
  // with weight 0.5 and bias -2, as written by every version so far.
  Mlp mlp(make_mlp_spec({1, 1}, "tanh", "none", false), 1);
  Vec p(2);
  p << 0.5, -2.0;
  mlp.set_parameters(p);
  const std::string expected =
      "4c4b48444d4c5000"  // magic
      "01000000"          // version 1
      "4400000000000000"  // 68 bytes in all
      "01000000"          // input size
      "01000000"          // one layer:
      "0100000001000000"  //   linear, 1 wide
      "0200000000000000"  // two parameters
      "000000000000e03f"
      "00000000000000c0"
      "a366283c18adce91";  // FNV-1a-64 of the above
  BOOST_TEST(hex(serialize_mlp(mlp)) == expected);
}

BOOST_AUTO_TEST_SUITE_END()
