#pragma once
/// \file
/// Losses with their gradients, and MuZero's categorical value support.
///
/// Batch convention: one column per sample (features x batch). Every loss
/// is the MEAN over the batch (columns); when `grad` is not null it is
/// resized and set to dLoss/dprediction, ready for Mlp::backward.

#include <Eigen/Core>

#include <lookahead/dynamics/types.hpp>

namespace lookahead::nn {

/// Column-wise softmax, computed with the column maximum subtracted so
/// large logits do not overflow.
Mat softmax(const Eigen::Ref<const Mat>& logits);
/// Column-wise log-softmax by a stable log-sum-exp.
Mat log_softmax(const Eigen::Ref<const Mat>& logits);

/// Cross-entropy of target distributions against softmax(logits):
/// mean over columns of -sum_k target_k log softmax(logits)_k. Targets need
/// not be normalised; the gradient is (softmax * sum(target) - target) / batch.
/// Error on mismatched shapes or an empty batch.
double softmax_cross_entropy(const Eigen::Ref<const Mat>& logits,
                             const Eigen::Ref<const Mat>& targets, Mat* grad = nullptr);
/// The per-column terms -sum_k target_k log softmax(logits)_k of
/// softmax_cross_entropy (whose loss is their mean) and the same gradient,
/// from one log-softmax. Same errors.
Eigen::RowVectorXd softmax_cross_entropy_terms(const Eigen::Ref<const Mat>& logits,
                                               const Eigen::Ref<const Mat>& targets,
                                               Mat* grad = nullptr);

/// Mean squared error over all entries: sum (y - t)^2 / (rows * cols).
/// Error on mismatched shapes or an empty batch.
double mse(const Eigen::Ref<const Mat>& prediction, const Eigen::Ref<const Mat>& target,
           Mat* grad = nullptr);

/// MuZero's value transform h(x) = sign(x) (sqrt(|x| + 1) - 1) + eps x,
/// which compresses large returns before they are put on a categorical support.
double support_transform(double x, double eps = 0.001);
/// The exact inverse of support_transform (closed form, arranged without
/// cancellation so small values keep full precision). eps must be > 0.
double inverse_support_transform(double y, double eps = 0.001);

/// Two-hot encoding on the integer support {-S, ..., S} (2S + 1 bins, bin i
/// holds the value i - S): x is clamped to [-S, S] and split between the two
/// neighbouring integers so that the expected value is x. Error if S < 1 or
/// x is NaN.
Vec scalar_to_two_hot(double x, int support_size);
/// The expected value sum_i p_i (i - S) of a distribution over the support.
/// Error if the length is not 2S + 1.
double two_hot_to_scalar(const Eigen::Ref<const Vec>& probabilities, int support_size);

/// A categorical value/reward head as in MuZero: values pass through h and
/// are two-hot encoded on {-S..S}; network logits are decoded by softmax,
/// expectation and h^-1.
struct CategoricalSupport {
  int support_size = 300;  ///< S: the bins are -S..S
  double epsilon = 0.001;  ///< eps of h
  /// Error naming the field if S < 1 or epsilon <= 0.
  void validate() const;
  int bins() const { return 2 * support_size + 1; }
  /// Targets (bins x batch) for a batch of scalars: two_hot(h(x)).
  Mat encode(const Eigen::Ref<const Vec>& values) const;
  /// Scalars for a batch of logits (bins x batch): h^-1(E[softmax]).
  Vec decode_logits(const Eigen::Ref<const Mat>& logits) const;
};

}  // namespace lookahead::nn
