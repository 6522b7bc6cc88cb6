// Checkpoints: save -> load gives bit-identical outputs; every kind of bad
// file is an Error that says what is wrong.
#include <boost/test/unit_test.hpp>

#include <unistd.h>
#include <filesystem>
#include <string>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/rl/nn/serialization.hpp>

#include "nn_test_support.hpp"

using namespace lookahead;
using namespace lookahead::nn;
using namespace lookahead::nn::test;

namespace {

// A per-process scratch directory, removed when the fixture ends.
struct TempDir {
  std::filesystem::path path;
  TempDir()
      : path(std::filesystem::temp_directory_path() /
             ("lookahead_rl_nn_test_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

Mlp sample_network() {
  return Mlp(make_mlp_spec({6, 16, 16, 4}, "elu", "tanh", true), 314);
}

}  // namespace

BOOST_FIXTURE_TEST_SUITE(rl_nn_serialization, TempDir)

BOOST_AUTO_TEST_CASE(round_trip_is_bit_identical) {
  Mlp mlp = sample_network();
  const std::string path = file("net.bin");
  save_mlp(mlp, path);
  Mlp loaded = load_mlp(path);
  BOOST_TEST((loaded.spec() == mlp.spec()));
  BOOST_TEST((loaded.parameters().array() == mlp.parameters().array()).all());
  Rng rng(7);
  const Mat x = random_matrix(6, 33, rng);
  const Mat a = mlp.forward(x);
  const Mat b = loaded.forward(x);
  BOOST_TEST((a.array() == b.array()).all());
  // Into an existing network of the same shape (different initial seed).
  Mlp other(mlp.spec(), 999);
  load_mlp_parameters(path, other);
  BOOST_TEST((other.forward(x).array() == a.array()).all());
  // Saving again gives the same bytes.
  BOOST_TEST(serialize_mlp(loaded) == read_text_file(path));
  BOOST_TEST(fnv1a64("") == 0xcbf29ce484222325ULL);
  BOOST_TEST(fnv1a64("a") == 0xaf63dc4c8601ec8cULL);  // published FNV-1a-64 test vector
}

BOOST_AUTO_TEST_CASE(bad_files_are_named_errors) {
  const Mlp mlp = sample_network();
  const std::string good = serialize_mlp(mlp);
  const auto load_bytes = [&](const std::string& name, const std::string& bytes) {
    const std::string path = file(name);
    write_file_atomic(path, bytes);
    return load_mlp(path);
  };
  // Truncated: in the parameters, inside the header, and nearly empty.
  BOOST_CHECK_EXCEPTION(load_bytes("cut.bin", good.substr(0, good.size() - 100)), Error,
                        MessageHas{"truncated"});
  BOOST_CHECK_EXCEPTION(load_bytes("cut2.bin", good.substr(0, 30)), Error, MessageHas{"truncated"});
  BOOST_CHECK_EXCEPTION(load_bytes("cut3.bin", good.substr(0, 5)), Error, MessageHas{"truncated"});
  BOOST_CHECK_EXCEPTION(load_bytes("empty.bin", ""), Error, MessageHas{"truncated"});
  // Corrupted: one flipped bit in a parameter, in a layer size, in the checksum.
  for (const std::size_t at : {good.size() / 2, std::size_t{30}, good.size() - 1}) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    BOOST_CHECK_EXCEPTION(load_bytes("flip.bin", bad), Error, MessageHas{"checksum mismatch"});
  }
  BOOST_CHECK_EXCEPTION(load_bytes("long.bin", good + "x"), Error, MessageHas{"corrupted"});
  // Wrong magic and a future version.
  std::string magic = good;
  magic[0] = 'X';
  BOOST_CHECK_EXCEPTION(load_bytes("magic.bin", magic), Error, MessageHas{"wrong magic"});
  BOOST_CHECK_EXCEPTION(load_bytes("text.bin", "step,x\n0,1\n2,3\n4,5\n"), Error,
                        MessageHas{"wrong magic"});
  BOOST_CHECK_EXCEPTION(load_bytes("short.bin", "abc"), Error, MessageHas{"wrong magic"});
  std::string version = good;
  version[8] = 2;
  BOOST_CHECK_EXCEPTION(load_bytes("version.bin", version), Error,
                        MessageHas{"unsupported format version 2"});
  // The error names the file.
  BOOST_CHECK_EXCEPTION(load_bytes("named.bin", magic), Error, MessageHas{"named.bin"});
  BOOST_CHECK_EXCEPTION(load_mlp(file("missing.bin")), Error, MessageHas{"missing.bin"});
}

BOOST_AUTO_TEST_CASE(architecture_mismatch) {
  const std::string path = file("arch.bin");
  save_mlp(sample_network(), path);
  Mlp wider(make_mlp_spec({6, 32, 16, 4}, "elu", "tanh", true), 1);
  BOOST_CHECK_EXCEPTION(load_mlp_parameters(path, wider), Error,
                        MessageHas{"architecture mismatch"});
  // Same sizes, another activation: also a different network.
  Mlp relu(make_mlp_spec({6, 16, 16, 4}, "relu", "tanh", true), 1);
  BOOST_CHECK_EXCEPTION(load_mlp_parameters(path, relu), Error,
                        MessageHas{"architecture mismatch"});
}

BOOST_AUTO_TEST_CASE(save_is_atomic_on_failure) {
  // A failed save (missing directory) leaves the earlier file intact.
  const std::string path = file("keep.bin");
  const Mlp mlp = sample_network();
  save_mlp(mlp, path);
  BOOST_CHECK_EXCEPTION(save_mlp(mlp, file("no/such/dir/net.bin")), Error,
                        MessageHas{"does not exist"});
  BOOST_TEST((load_mlp(path).spec() == mlp.spec()));
}

BOOST_AUTO_TEST_SUITE_END()
