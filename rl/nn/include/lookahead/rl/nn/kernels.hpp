#pragma once
/// \file
/// The forward formulas of the layers and the softmax, written once for any
/// scalar type: the training code (double) and the forward-only evaluators
/// (double or float) call the same expressions, so an evaluation in double
/// gives the training arithmetic's numbers to the last bit. Outputs go into
/// caller-owned buffers, so repeated calls at one size do not allocate.

#include <cmath>
#include <type_traits>

#include <Eigen/Core>

namespace lookahead::nn::kernels {

template <class S>
using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S>
using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S>
using RowVector = Eigen::Matrix<S, 1, Eigen::Dynamic>;

/// y = w x + b (w: out x in column-major at `params`, then b).
template <class S>
void linear(const S* params, Eigen::Index in, Eigen::Index out,
            const Eigen::Ref<const Matrix<S>>& x, Matrix<S>& y) {
  const Eigen::Map<const Matrix<S>> w(params, out, in);
  const Eigen::Map<const Vector<S>> b(params + out * in, out);
  y.resize(out, x.cols());
  y.noalias() = w * x;
  y.colwise() += b;
}

template <class S>
void relu(const Eigen::Ref<const Matrix<S>>& x, Matrix<S>& y) {
  y = x.cwiseMax(S(0));
}

template <class S>
void tanh(const Eigen::Ref<const Matrix<S>>& x, Matrix<S>& y) {
  y = x.array().tanh().matrix();
}

/// ELU (alpha 1). In double, libm's expm1 where x <= 0 (one at a time; it
/// keeps precision for small negative x). In float, the whole array in SIMD
/// as max(x, 0) + (exp(min(x, 0)) - 1) with Eigen's vectorised exp: exactly x
/// for x > 0, and within 1.2e-7 (an ulp of 1) of expm1(x) otherwise, which
/// float rounding of the layer's sums exceeds anyway.
template <class S>
void elu(const Eigen::Ref<const Matrix<S>>& x, Matrix<S>& y) {
  if constexpr (std::is_same_v<S, float>) {
    y = (x.array().cwiseMax(S(0)) + (x.array().cwiseMin(S(0)).exp() - S(1))).matrix();
  } else {
    y = (x.array() > S(0))
            .select(x.array(), x.array().unaryExpr([](S v) { return std::expm1(v); }))
            .matrix();
  }
}

/// Per-sample (column) normalisation to zero mean and unit variance, then
/// gain * xhat + bias (gain at `params`, then bias). `xhat`, `mean` and
/// `inv_std` are left as backward needs them.
template <class S>
void layer_norm(const S* params, Eigen::Index size, S epsilon, const Eigen::Ref<const Matrix<S>>& x,
                Matrix<S>& xhat, RowVector<S>& mean, RowVector<S>& inv_std, Matrix<S>& y) {
  const Eigen::Map<const Vector<S>> gain(params, size);
  const Eigen::Map<const Vector<S>> bias(params + size, size);
  mean = x.colwise().mean();
  xhat = x.rowwise() - mean;
  inv_std = (xhat.array().square().colwise().mean() + epsilon).rsqrt();
  xhat.array().rowwise() *= inv_std.array();
  y = gain.asDiagonal() * xhat;
  y.colwise() += bias;
}

/// Column-wise softmax with the column maximum subtracted; `max` and `sum`
/// are scratch rows.
template <class S>
void softmax(const Eigen::Ref<const Matrix<S>>& logits, Matrix<S>& p, RowVector<S>& max,
             RowVector<S>& sum) {
  max = logits.colwise().maxCoeff();
  p = (logits.rowwise() - max).array().exp().matrix();
  sum = p.colwise().sum();
  p.array().rowwise() /= sum.array();
}

}  // namespace lookahead::nn::kernels
