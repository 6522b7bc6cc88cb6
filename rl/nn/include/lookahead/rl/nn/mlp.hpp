#pragma once
/// \file
/// A sequential network of layers over one flat parameter vector.
///
/// Batch convention (as in layers.hpp): inputs are features x batch, one
/// column per sample; outputs likewise.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <lookahead/dynamics/types.hpp>
#include <lookahead/rl/nn/layers.hpp>

namespace lookahead::nn {

/// One layer of a spec: its kind and, for Linear, its output width (for
/// the other kinds `size` is ignored on input and set to the width they see).
struct LayerSpec {
  LayerKind kind = LayerKind::Linear;
  int size = 0;
  bool operator==(const LayerSpec&) const = default;
};

/// The architecture: the input width and the layers in order. The
/// parameter initialisation is a function of the spec (see Mlp), so the
/// spec is all a file needs to record besides the parameters.
struct MlpSpec {
  int input_size = 0;
  std::vector<LayerSpec> layers;
  bool operator==(const MlpSpec&) const = default;

  /// Width of the last layer (input_size for an empty spec).
  int output_size() const;
  /// Error naming the bad layer (non-positive sizes, no layers).
  void validate() const;
  /// "8 -> linear 64 -> relu -> linear 8": for error messages.
  std::string describe() const;
};

/// The usual dense stack: sizes = {in, hidden..., out}; a Linear layer
/// between each pair of sizes; after every Linear except the last an
/// optional LayerNorm and then `hidden_activation`; after the last Linear
/// `output_activation`. Activation names: "relu", "tanh", "elu", or "none"
/// (the output default). An unknown name or fewer than two sizes throws
/// Error naming it.
MlpSpec make_mlp_spec(const std::vector<int>& sizes, std::string_view hidden_activation,
                      std::string_view output_activation = "none", bool layer_norm = false);

/// A sequential network. Parameters and gradients live in two flat vectors
/// (layer by layer: Linear W column-major then b; LayerNorm gain then bias);
/// layers are views into them. Not thread-safe: forward/backward reuse
/// per-layer buffers, so give each thread its own copy.
class Mlp {
 public:
  /// Builds the layers and initialises parameters from `seed`: a Linear
  /// followed (possibly through a LayerNorm) by ReLU or ELU gets He
  /// initialisation, any other Linear Glorot. Error if the spec is invalid.
  Mlp(MlpSpec spec, std::uint64_t seed);
  Mlp(const Mlp& other);
  Mlp& operator=(const Mlp& other);
  Mlp(Mlp&&) noexcept = default;
  Mlp& operator=(Mlp&&) noexcept = default;
  ~Mlp() = default;

  const MlpSpec& spec() const { return spec_; }
  int input_size() const { return spec_.input_size; }
  int output_size() const { return spec_.output_size(); }
  std::size_t num_layers() const { return layers_.size(); }
  const Layer& layer(std::size_t i) const { return *layers_.at(i); }

  /// Y (output_size x batch) for X (input_size x batch). Keeps a copy of X
  /// and every layer's output for backward. The reference stays valid until
  /// the next forward. Error on a wrong number of rows.
  const Mat& forward(const Eigen::Ref<const Mat>& x);
  /// Given dL/dY for the last forward, ADDS dL/dparameters to gradients()
  /// and returns dL/dX (input_size x batch). Error if the shape of dY does
  /// not match the last forward's output.
  const Mat& backward(const Eigen::Ref<const Mat>& dy);
  /// What forward keeps for backward (the input's copy and every layer's
  /// cache), held outside the network. A caller that unrolls one network
  /// over several inputs swaps each forward's cache out and back in before
  /// its backward, instead of recomputing that forward: the same numbers.
  struct ForwardCache {
    Mat input;
    std::vector<LayerCache> layers;
  };
  /// Exchanges the network's forward cache with `cache` in O(1) (buffers are
  /// swapped; the network then holds whatever `cache` held, e.g. nothing).
  void swap_cache(ForwardCache& cache);
  /// Sets every gradient to zero (call before accumulating a new batch).
  void zero_grad() { grads_.setZero(); }

  Eigen::Index num_parameters() const { return params_.size(); }
  /// The flat parameter vector, writable in place (for optimisers). Taking
  /// it renews parameter_stamp(): write through the map before the next
  /// evaluation, do not keep it.
  Eigen::Map<Vec> parameters() {
    stamp_ = next_parameter_stamp();
    return {params_.data(), params_.size()};
  }
  Eigen::Map<const Vec> parameters() const { return {params_.data(), params_.size()}; }
  /// The flat gradient vector, laid out as parameters().
  Eigen::Map<Vec> gradients() { return {grads_.data(), grads_.size()}; }
  Eigen::Map<const Vec> gradients() const { return {grads_.data(), grads_.size()}; }
  /// Copies `values` into the parameters; Error if the length differs.
  void set_parameters(const Eigen::Ref<const Vec>& values);
  /// Changes whenever the parameters may have changed (construction, the
  /// writable parameters(), set_parameters, assignment) and is unique across
  /// all networks of the process; a copy keeps its source's stamp. Caches of
  /// converted weights (MlpEvaluator<float>) key on it.
  std::uint64_t parameter_stamp() const { return stamp_; }

 private:
  void build();
  static std::uint64_t next_parameter_stamp();

  MlpSpec spec_;
  Vec params_;
  Vec grads_;
  std::vector<std::unique_ptr<Layer>> layers_;
  Mat input_;  // copy of the last forward's X: the caller's may not outlive backward
  std::uint64_t stamp_ = 0;
};

}  // namespace lookahead::nn
