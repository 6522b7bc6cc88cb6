#include <lookahead/rl/nn/evaluator.hpp>

#include <type_traits>

#include <lookahead/dynamics/error.hpp>

#include <lookahead/rl/nn/kernels.hpp>

namespace lookahead::nn {

std::string to_string(Precision precision) {
  switch (precision) {
    case Precision::Float64:
      return "float64";
    case Precision::Float32:
      return "float32";
  }
  return "unknown";
}

Precision parse_precision(const std::string& text, const std::string& field) {
  for (const Precision p : {Precision::Float64, Precision::Float32})
    if (to_string(p) == text) return p;
  throw make_error(field, " = '", text, "' (known: float64, float32)");
}

template <class Scalar>
const Scalar* MlpEvaluator<Scalar>::weights_of(const Mlp& net) {
  if constexpr (std::is_same_v<Scalar, double>) {
    return net.parameters().data();
  } else {
    if (converted_stamp_ != net.parameter_stamp() || converted_.size() != net.num_parameters()) {
      converted_ = net.parameters().template cast<Scalar>();
      converted_stamp_ = net.parameter_stamp();
    }
    return converted_.data();
  }
}

namespace {

template <class Scalar>
using Input = std::type_identity_t<Eigen::Ref<const kernels::Matrix<Scalar>>>;

template <class Scalar>
void apply(const Layer& layer, const Scalar* params, const Input<Scalar>& x,
           kernels::Matrix<Scalar>& y, kernels::Matrix<Scalar>& xhat,
           kernels::RowVector<Scalar>& mean, kernels::RowVector<Scalar>& inv_std) {
  switch (layer.kind()) {
    case LayerKind::Linear:
      kernels::linear<Scalar>(params, layer.in_size(), layer.out_size(), x, y);
      return;
    case LayerKind::Relu:
      kernels::relu<Scalar>(x, y);
      return;
    case LayerKind::Tanh:
      kernels::tanh<Scalar>(x, y);
      return;
    case LayerKind::Elu:
      kernels::elu<Scalar>(x, y);
      return;
    case LayerKind::LayerNorm:
      kernels::layer_norm<Scalar>(params, layer.out_size(),
                                  static_cast<Scalar>(LayerNorm::kEpsilon), x, xhat, mean, inv_std,
                                  y);
      return;
  }
}

}  // namespace

template <class Scalar>
const typename MlpEvaluator<Scalar>::Matrix& MlpEvaluator<Scalar>::evaluate(
    const Mlp& net, const Eigen::Ref<const Matrix>& x) {
  if (x.rows() != net.input_size())
    throw make_error("MlpEvaluator: input has ", x.rows(), " rows, network ", net.spec().describe(),
                     " expects ", net.input_size());
  const Scalar* params = weights_of(net);
  outputs_.resize(net.num_layers());
  xhat_.resize(net.num_layers());
  for (std::size_t i = 0; i < net.num_layers(); ++i) {
    const Layer& layer = net.layer(i);
    if (i == 0)
      apply(layer, params, x, outputs_[0], xhat_[0], mean_, inv_std_);
    else
      apply(layer, params, outputs_[i - 1], outputs_[i], xhat_[i], mean_, inv_std_);
    params += layer.num_parameters();
  }
  return outputs_.back();
}

template class MlpEvaluator<double>;
template class MlpEvaluator<float>;

}  // namespace lookahead::nn
