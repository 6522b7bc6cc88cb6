#pragma once
/// \file
/// Forward-only evaluation of an Mlp, in double or float, with buffers kept
/// between calls: what a search calls thousands of times per move, where
/// Mlp::forward would also copy its input and keep what backward needs.
///
/// Batch convention (as in layers.hpp): one column per sample.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <lookahead/rl/nn/mlp.hpp>

namespace lookahead::nn {

/// The arithmetic of forward-only evaluation.
enum class Precision {
  /// The training arithmetic: results equal Mlp::forward's to the last bit.
  Float64,
  /// A float copy of the weights and float arithmetic (twice the SIMD
  /// width, Eigen's vectorised expm1 for ELU); results differ from
  /// Mlp::forward by float rounding (relative 1e-6 or so per layer).
  Float32,
};
/// "float64" or "float32".
std::string to_string(Precision precision);
/// The names of to_string; otherwise Error "<field> = '<text>' (known: float64, float32)".
Precision parse_precision(const std::string& text, const std::string& field);

/// Evaluates any Mlp given to evaluate() in the precision `Scalar` (double
/// or float). Repeated calls at one batch size do not allocate. The float
/// evaluator converts the network's weights once and again only when the
/// network's parameter_stamp() changes. Not thread-safe: one per thread.
template <class Scalar>
class MlpEvaluator {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  /// Y (output_size x batch) for X (input_size x batch) through `net`. The
  /// reference is to a buffer of this evaluator, valid until the next call.
  /// Error on a wrong number of rows.
  const Matrix& evaluate(const Mlp& net, const Eigen::Ref<const Matrix>& x);

 private:
  const Scalar* weights_of(const Mlp& net);

  std::vector<Matrix> outputs_;  // one per layer
  std::vector<Matrix> xhat_;     // LayerNorm scratch, one per layer (sizes differ)
  Eigen::Matrix<Scalar, 1, Eigen::Dynamic> mean_, inv_std_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> converted_;  // float weights
  std::uint64_t converted_stamp_ = 0;
};

extern template class MlpEvaluator<double>;
extern template class MlpEvaluator<float>;

}  // namespace lookahead::nn
