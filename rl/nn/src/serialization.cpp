#include <lookahead/rl/nn/serialization.hpp>

#include <algorithm>
#include <cstring>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/binary_io.hpp>

namespace lookahead::nn {

namespace {

constexpr char kMagic[8] = {'L', 'K', 'H', 'D', 'M', 'L', 'P', '\0'};
// magic + version + total length: what must be read before anything else.
constexpr std::size_t kPreambleBytes = 8 + 4 + 8;
// preamble + input size + layer count + parameter count + checksum.
constexpr std::size_t kMinimalBytes = kPreambleBytes + 4 + 4 + 8 + 8;

}  // namespace

std::string serialize_mlp(const Mlp& mlp) {
  const MlpSpec& spec = mlp.spec();
  BinaryWriter w;
  w.raw({kMagic, sizeof kMagic});
  w.u32(kMlpFormatVersion);
  w.u64(0);  // the total length, known at the end
  w.u32(static_cast<std::uint32_t>(spec.input_size));
  w.u32(static_cast<std::uint32_t>(spec.layers.size()));
  for (const LayerSpec& l : spec.layers) {
    w.u32(static_cast<std::uint32_t>(l.kind));
    w.u32(static_cast<std::uint32_t>(l.size));
  }
  w.vec(mlp.parameters());
  w.set_u64_at(sizeof kMagic + sizeof kMlpFormatVersion, w.size() + 8);  // and the checksum
  w.append_checksum();
  return w.take();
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
  BinaryReader r(bytes, source, "network file");
  r.skip(sizeof kMagic);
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
  if (!ends_with_checksum(bytes))
    throw make_error(source, ": checksum mismatch, the network file is corrupted");

  // Past the checksum the bytes are what was written; the checks below catch
  // files written by something else that got the checksum right.
  const std::string_view body = bytes.substr(0, length - 8);
  BinaryReader h(body, source, "network file");
  h.skip(kPreambleBytes);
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
  if (!h.at_end())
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
