#include <lookahead/rl/nn/layers.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>

#include <lookahead/rl/nn/kernels.hpp>

namespace lookahead::nn {

std::string_view layer_kind_name(LayerKind kind) {
  switch (kind) {
    case LayerKind::Linear:
      return "linear";
    case LayerKind::Relu:
      return "relu";
    case LayerKind::Tanh:
      return "tanh";
    case LayerKind::Elu:
      return "elu";
    case LayerKind::LayerNorm:
      return "layer_norm";
  }
  return "unknown";
}

LayerKind layer_kind_from_name(std::string_view name) {
  for (const LayerKind k : {LayerKind::Linear, LayerKind::Relu, LayerKind::Tanh, LayerKind::Elu,
                            LayerKind::LayerNorm}) {
    if (layer_kind_name(k) == name) return k;
  }
  throw make_error("unknown layer kind '", name, "' (known: linear, relu, tanh, elu, layer_norm)");
}

void Layer::check_input(const Eigen::Ref<const Mat>& x) const {
  if (x.rows() != in_)
    throw make_error(layer_kind_name(kind()), " layer: input has ", x.rows(), " rows, expected ",
                     in_);
  if (num_parameters() > 0 && params_ == nullptr)
    throw make_error(layer_kind_name(kind()), " layer: parameters are not bound");
}

void Layer::check_gradient(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) const {
  check_input(x);
  if (dy.rows() != out_ || dy.cols() != x.cols())
    throw make_error(layer_kind_name(kind()), " layer: output gradient is ", dy.rows(), " x ",
                     dy.cols(), ", expected ", out_, " x ", x.cols());
  if (num_parameters() > 0 && grads_ == nullptr)
    throw make_error(layer_kind_name(kind()), " layer: gradients are not bound");
}

// ---- Linear -------------------------------------------------------------

Linear::Linear(Eigen::Index in, Eigen::Index out, Init init) : Layer(in, out), init_(init) {
  if (in <= 0 || out <= 0)
    throw make_error("linear layer: sizes ", in, " -> ", out, " must be > 0");
}

void Linear::initialize(Rng& rng) {
  const double fan_in = static_cast<double>(in_);
  const double fan_out = static_cast<double>(out_);
  const double stddev =
      init_ == Init::He ? std::sqrt(2.0 / fan_in) : std::sqrt(2.0 / (fan_in + fan_out));
  const Eigen::Index nw = out_ * in_;
  for (Eigen::Index i = 0; i < nw; ++i) params_[i] = stddev * rng.normal();
  for (Eigen::Index i = 0; i < out_; ++i) params_[nw + i] = 0.0;
}

const Mat& Linear::forward(const Eigen::Ref<const Mat>& x) {
  check_input(x);
  kernels::linear<double>(params_, in_, out_, x, y_);
  return y_;
}

const Mat& Linear::backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) {
  check_gradient(x, dy);
  const Eigen::Map<const Mat> w(params_, out_, in_);
  Eigen::Map<Mat> dw(grads_, out_, in_);
  Eigen::Map<Vec> db(grads_ + out_ * in_, out_);
  if (x.cols() == 1) {
    // A vector outer product: Eigen's general product would pack it as a
    // depth-1 GEMM, several times slower at batch 1.
    dw.noalias() += dy.col(0) * x.col(0).transpose();
    db += dy.col(0);
  } else {
    dw.noalias() += dy * x.transpose();
    db += dy.rowwise().sum();
  }
  dx_.resize(in_, x.cols());
  dx_.noalias() = w.transpose() * dy;
  return dx_;
}

// ---- activations --------------------------------------------------------

const Mat& Relu::forward(const Eigen::Ref<const Mat>& x) {
  check_input(x);
  kernels::relu<double>(x, y_);
  return y_;
}

const Mat& Relu::backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) {
  check_gradient(x, dy);
  dx_ = (x.array() > 0.0).select(dy.array(), 0.0).matrix();
  return dx_;
}

const Mat& Tanh::forward(const Eigen::Ref<const Mat>& x) {
  check_input(x);
  kernels::tanh<double>(x, y_);
  return y_;
}

const Mat& Tanh::backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) {
  check_gradient(x, dy);
  // tanh' = 1 - tanh^2, from the cached output rather than a second tanh.
  dx_ = (dy.array() * (1.0 - y_.array().square())).matrix();
  return dx_;
}

const Mat& Elu::forward(const Eigen::Ref<const Mat>& x) {
  check_input(x);
  kernels::elu<double>(x, y_);
  return y_;
}

const Mat& Elu::backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) {
  check_gradient(x, dy);
  // For x <= 0 the derivative exp(x) equals y + 1.
  dx_ = (x.array() > 0.0).select(dy.array(), dy.array() * (y_.array() + 1.0)).matrix();
  return dx_;
}

// ---- LayerNorm ----------------------------------------------------------

void LayerNorm::initialize(Rng& /*rng*/) {
  for (Eigen::Index i = 0; i < out_; ++i) params_[i] = 1.0;
  for (Eigen::Index i = 0; i < out_; ++i) params_[out_ + i] = 0.0;
}

const Mat& LayerNorm::forward(const Eigen::Ref<const Mat>& x) {
  check_input(x);
  kernels::layer_norm<double>(params_, out_, kEpsilon, x, xhat_, mean_, inv_std_, y_);
  return y_;
}

const Mat& LayerNorm::backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& dy) {
  check_gradient(x, dy);
  if (xhat_.cols() != x.cols())
    throw make_error("layer_norm layer: backward without a matching forward");
  const Eigen::Map<const Vec> gain(params_, out_);
  Eigen::Map<Vec> dgain(grads_, out_);
  Eigen::Map<Vec> dbias(grads_ + out_, out_);
  dgain += (dy.array() * xhat_.array()).rowwise().sum().matrix();
  dbias += dy.rowwise().sum();
  dxhat_ = gain.asDiagonal() * dy;
  // dx = inv_std * (dxhat - mean(dxhat) - xhat * mean(dxhat * xhat)), per sample.
  mean_ = dxhat_.colwise().mean();
  mean2_ = (dxhat_.array() * xhat_.array()).colwise().mean();
  dx_ = dxhat_.rowwise() - mean_;
  dx_.array() -= xhat_.array().rowwise() * mean2_.array();
  dx_.array().rowwise() *= inv_std_.array();
  return dx_;
}

}  // namespace lookahead::nn
