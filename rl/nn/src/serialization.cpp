#include <lookahead/rl/nn/serialization.hpp>

#include <algorithm>
#include <bit>
#include <cstring>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

namespace lookahead::nn {

namespace {

constexpr char kMagic[8] = {'L', 'K', 'H', 'D', 'M', 'L', 'P', '\0'};
// magic + version + total length: what must be read before anything else.
constexpr std::size_t kPreambleBytes = 8 + 4 + 8;
// preamble + input size + layer count + parameter count + checksum.
constexpr std::size_t kMinimalBytes = kPreambleBytes + 4 + 4 + 8 + 8;

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}

void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}

// Reads little-endian fields with a bounds check on every read, so a header
// that lies about its sizes cannot walk off the buffer.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& source) : bytes_(bytes), source_(source) {}
  std::uint64_t u64() { return read(8); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(read(4)); }
  double f64() { return std::bit_cast<double>(read(8)); }
  std::size_t position() const { return pos_; }

 private:
  std::uint64_t read(std::size_t n) {
    if (bytes_.size() - pos_ < n)
      throw make_error(source_, ": truncated network file (needs more than ", bytes_.size(),
                       " bytes)");
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes_[pos_ + i])) << (8 * i);
    pos_ += n;
    return v;
  }
  std::string_view bytes_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string serialize_mlp(const Mlp& mlp) {
  const MlpSpec& spec = mlp.spec();
  const auto params = mlp.parameters();
  const std::uint64_t length = kPreambleBytes + 4 + 4 + 8 * spec.layers.size() + 8 +
                               8 * static_cast<std::uint64_t>(params.size()) + 8;
  std::string out;
  out.reserve(length);
  out.append(kMagic, sizeof kMagic);
  put_u32(out, kMlpFormatVersion);
  put_u64(out, length);
  put_u32(out, static_cast<std::uint32_t>(spec.input_size));
  put_u32(out, static_cast<std::uint32_t>(spec.layers.size()));
  for (const LayerSpec& l : spec.layers) {
    put_u32(out, static_cast<std::uint32_t>(l.kind));
    put_u32(out, static_cast<std::uint32_t>(l.size));
  }
  put_u64(out, static_cast<std::uint64_t>(params.size()));
  for (Eigen::Index i = 0; i < params.size(); ++i)
    put_u64(out, std::bit_cast<std::uint64_t>(params(i)));
  put_u64(out, fnv1a64(out));
  return out;
}

Mlp deserialize_mlp(std::string_view bytes, const std::string& source) {
  // Magic first, on however many bytes there are: a short file of another
  // kind is "wrong magic", a short prefix of a network file "truncated".
  if (!bytes.empty() &&
      std::memcmp(bytes.data(), kMagic, std::min(bytes.size(), sizeof kMagic)) != 0)
    throw make_error(source, ": wrong magic, not a lookahead network file");
  if (bytes.size() < kPreambleBytes)
    throw make_error(source, ": truncated network file (", bytes.size(),
                     " bytes, the header alone is ", kPreambleBytes, ")");
  Reader r(bytes.substr(sizeof kMagic), source);
  const std::uint32_t version = r.u32();
  if (version != kMlpFormatVersion)
    throw make_error(source, ": unsupported format version ", version, " (this build reads ",
                     kMlpFormatVersion, ")");
  const std::uint64_t length = r.u64();
  if (bytes.size() < length)
    throw make_error(source, ": truncated network file (", bytes.size(), " of ", length, " bytes)");
  if (bytes.size() > length)
    throw make_error(source, ": corrupted network file (", bytes.size() - length,
                     " bytes after the declared end)");
  if (length < kMinimalBytes)
    throw make_error(source, ": corrupted network file (declared length ", length, " bytes)");
  const std::string_view body = bytes.substr(0, length - 8);
  Reader tail(bytes.substr(length - 8), source);
  const std::uint64_t stored = tail.u64();
  if (stored != fnv1a64(body))
    throw make_error(source, ": checksum mismatch, the network file is corrupted");

  // Past the checksum the bytes are what was written; the checks below catch
  // files written by something else that got the checksum right.
  Reader h(body.substr(kPreambleBytes), source);
  MlpSpec spec;
  spec.input_size = static_cast<int>(h.u32());
  const std::uint32_t n_layers = h.u32();
  if (n_layers > body.size() / 8)
    throw make_error(source, ": malformed network file (", n_layers, " layers)");
  for (std::uint32_t i = 0; i < n_layers; ++i) {
    LayerSpec l;
    l.kind = static_cast<LayerKind>(h.u32());
    l.size = static_cast<int>(h.u32());
    spec.layers.push_back(l);
  }
  const std::uint64_t n_params = h.u64();
  if (n_params > body.size() / 8)
    throw make_error(source, ": malformed network file (", n_params, " parameters in ", body.size(),
                     " bytes)");
  // Bound each Linear's size by the stored count before building, so a
  // crafted header cannot ask for an enormous allocation.
  std::uint64_t width = static_cast<std::uint32_t>(spec.input_size);
  for (const LayerSpec& l : spec.layers) {
    if (l.kind != LayerKind::Linear) continue;
    const std::uint64_t out = static_cast<std::uint32_t>(l.size);
    if (width * out > n_params)
      throw make_error(source, ": malformed network file: linear ", width, " -> ", out,
                       " exceeds the ", n_params, " stored parameters");
    width = out;
  }
  try {
    spec.validate();
  } catch (const Error& e) {
    throw make_error(source, ": malformed network file: ", e.what());
  }
  Mlp mlp(spec, 0);
  if (mlp.spec() != spec)
    throw make_error(source, ": malformed network file: layer sizes do not chain (",
                     spec.describe(), ")");
  if (n_params != static_cast<std::uint64_t>(mlp.num_parameters()))
    throw make_error(source, ": malformed network file: ", n_params, " parameters stored, ",
                     spec.describe(), " has ", mlp.num_parameters());
  Vec params(mlp.num_parameters());
  for (Eigen::Index i = 0; i < params.size(); ++i) params(i) = h.f64();
  if (kPreambleBytes + h.position() != body.size())
    throw make_error(source, ": malformed network file: length field disagrees with contents");
  mlp.set_parameters(params);
  return mlp;
}

void save_mlp(const Mlp& mlp, const std::string& path) {
  write_file_atomic(path, serialize_mlp(mlp));
}

Mlp load_mlp(const std::string& path) {
  return deserialize_mlp(read_text_file(path), path);
}

void load_mlp_parameters(const std::string& path, Mlp& into) {
  const Mlp loaded = load_mlp(path);
  if (loaded.spec() != into.spec())
    throw make_error(path, ": architecture mismatch: file has ", loaded.spec().describe(),
                     ", network is ", into.spec().describe());
  into.set_parameters(loaded.parameters());
}

}  // namespace lookahead::nn
