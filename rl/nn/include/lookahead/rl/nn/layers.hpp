#pragma once
/// \file
/// Dense network layers on Eigen with hand-written backward passes.
///
/// Batch convention: a batch is an Eigen matrix with ONE COLUMN PER SAMPLE
/// (features x batch). A single sample is a features x 1 matrix (a Vec binds
/// to the `Eigen::Ref<const Mat>` arguments without a copy).
///
/// A layer does not own its parameters: it is bound to a slice of a flat
/// parameter vector and the matching slice of a flat gradient vector (see
/// Mlp), so optimisers and checkpoints see one contiguous vector. Each layer
/// owns its output and input-gradient buffers, which are resized only when
/// the batch size changes, so repeated calls at one batch size do not
/// allocate.

#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/dynamics/types.hpp>

namespace lookahead::nn {

/// The layer kinds; the numeric values are part of the file format.
enum class LayerKind : std::uint32_t { Linear = 1, Relu = 2, Tanh = 3, Elu = 4, LayerNorm = 5 };

/// "linear", "relu", "tanh", "elu", "layer_norm".
std::string_view layer_kind_name(LayerKind kind);
/// Inverse of layer_kind_name; Error naming `name` and the known names if unknown.
LayerKind layer_kind_from_name(std::string_view name);

/// How a Linear layer's weights are drawn: zero-mean Gaussian with standard
/// deviation sqrt(2 / fan_in) (He, for ReLU/ELU) or sqrt(2 / (fan_in + fan_out))
/// (Glorot, for tanh and linear outputs). Biases start at zero.
enum class Init { He, Glorot };

/// What a layer's forward leaves for its backward: the output, and for
/// LayerNorm the normalised input and per-sample inverse deviations.
struct LayerCache {
  Mat y;
  Mat xhat;
  Eigen::RowVectorXd inv_std;
};

/// One layer: forward caches what backward needs; backward accumulates
/// parameter gradients into the bound gradient slice and returns dL/dx.
class Layer {
 public:
  virtual ~Layer() = default;
  Layer() = default;
  Layer(const Layer&) = delete;
  Layer& operator=(const Layer&) = delete;

  virtual LayerKind kind() const = 0;
  Eigen::Index in_size() const { return in_; }
  Eigen::Index out_size() const { return out_; }
  /// Number of parameters this layer reads from its bound slice.
  virtual Eigen::Index num_parameters() const { return 0; }
  /// Points the layer at its parameter and gradient slices (each
  /// num_parameters() long, owned by the caller and kept alive by it).
  void bind(double* parameters, double* gradients) {
    params_ = parameters;
    grads_ = gradients;
  }
  /// Writes initial parameters into the bound slice.
  virtual void initialize(Rng& /*rng*/) {}

  /// Y = layer(X) for X of in_size() x batch; the reference stays valid
  /// until the next forward.
  virtual const Mat& forward(const Eigen::Ref<const Mat>& x) = 0;
  /// Given the X of the last forward and dL/dY, accumulates dL/dparameters
  /// and returns dL/dX (in_size() x batch).
  virtual const Mat& backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) = 0;

  /// The output of the last forward.
  const Mat& output() const { return y_; }
  /// Exchanges what the last forward cached with `cache` (O(1): buffers are
  /// swapped, not copied).
  virtual void swap_cache(LayerCache& cache) { y_.swap(cache.y); }

 protected:
  Layer(Eigen::Index in, Eigen::Index out) : in_(in), out_(out) {}
  void check_input(const Eigen::Ref<const Mat>& x) const;
  void check_gradient(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) const;

  Eigen::Index in_ = 0;
  Eigen::Index out_ = 0;
  double* params_ = nullptr;
  double* grads_ = nullptr;
  Mat y_;
  Mat dx_;
};

/// Y = W X + b. Parameters: W (out x in, column-major), then b (out).
class Linear final : public Layer {
 public:
  Linear(Eigen::Index in, Eigen::Index out, Init init);
  LayerKind kind() const override { return LayerKind::Linear; }
  Eigen::Index num_parameters() const override { return out_ * in_ + out_; }
  void initialize(Rng& rng) override;
  const Mat& forward(const Eigen::Ref<const Mat>& x) override;
  const Mat& backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) override;
  Init init() const { return init_; }

 private:
  Init init_;
};

/// max(x, 0) elementwise; at x = 0 the gradient is taken as 0.
class Relu final : public Layer {
 public:
  explicit Relu(Eigen::Index size) : Layer(size, size) {}
  LayerKind kind() const override { return LayerKind::Relu; }
  const Mat& forward(const Eigen::Ref<const Mat>& x) override;
  const Mat& backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) override;
};

/// tanh(x) elementwise.
class Tanh final : public Layer {
 public:
  explicit Tanh(Eigen::Index size) : Layer(size, size) {}
  LayerKind kind() const override { return LayerKind::Tanh; }
  const Mat& forward(const Eigen::Ref<const Mat>& x) override;
  const Mat& backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) override;
};

/// ELU with alpha = 1: x for x > 0, exp(x) - 1 otherwise.
class Elu final : public Layer {
 public:
  explicit Elu(Eigen::Index size) : Layer(size, size) {}
  LayerKind kind() const override { return LayerKind::Elu; }
  const Mat& forward(const Eigen::Ref<const Mat>& x) override;
  const Mat& backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) override;
};

/// Normalises each sample (column) over its features to zero mean and unit
/// variance (biased variance, epsilon 1e-5 inside the square root), then
/// y = gain * xhat + bias. Parameters: gain (size, starts at 1), bias (size, 0).
class LayerNorm final : public Layer {
 public:
  static constexpr double kEpsilon = 1e-5;
  explicit LayerNorm(Eigen::Index size) : Layer(size, size) {}
  LayerKind kind() const override { return LayerKind::LayerNorm; }
  Eigen::Index num_parameters() const override { return 2 * out_; }
  void initialize(Rng& rng) override;
  const Mat& forward(const Eigen::Ref<const Mat>& x) override;
  const Mat& backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) override;
  void swap_cache(LayerCache& cache) override {
    y_.swap(cache.y);
    xhat_.swap(cache.xhat);
    inv_std_.swap(cache.inv_std);
  }

 private:
  Mat xhat_;                    // normalised input, kept for backward
  Eigen::RowVectorXd inv_std_;  // 1 / sqrt(var + eps) per sample
  Mat dxhat_;                   // scratch for backward
  Eigen::RowVectorXd mean_;     // per-sample scratch (forward mean, backward means)
  Eigen::RowVectorXd mean2_;
};

}  // namespace lookahead::nn
