#include <lookahead/rl/nn/losses.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/kernels.hpp>

namespace lookahead::nn {

namespace {

void check_same_shape(const char* what, const Eigen::Ref<const Mat>& a,
                      const Eigen::Ref<const Mat>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    throw make_error(what, ": prediction is ", a.rows(), " x ", a.cols(), ", target is ", b.rows(),
                     " x ", b.cols());
  if (a.size() == 0) throw make_error(what, ": empty batch");
}

}  // namespace

Mat log_softmax(const Eigen::Ref<const Mat>& logits) {
  const Eigen::RowVectorXd max = logits.colwise().maxCoeff();
  Mat shifted = logits.rowwise() - max;
  const Eigen::RowVectorXd lse = shifted.array().exp().colwise().sum().log();
  shifted.rowwise() -= lse;
  return shifted;
}

Mat softmax(const Eigen::Ref<const Mat>& logits) {
  Mat p;
  Eigen::RowVectorXd max;
  Eigen::RowVectorXd sum;
  kernels::softmax<double>(logits, p, max, sum);
  return p;
}

namespace {

// d/dlogits of the mean cross-entropy, from the log-softmax `logp`.
void cross_entropy_gradient(const Mat& logp, const Eigen::Ref<const Mat>& targets, Mat& grad) {
  const Eigen::RowVectorXd mass = targets.colwise().sum();
  grad = logp.array().exp().matrix();
  grad.array().rowwise() *= mass.array();
  grad -= targets;
  grad /= static_cast<double>(logp.cols());
}

}  // namespace

double softmax_cross_entropy(const Eigen::Ref<const Mat>& logits,
                             const Eigen::Ref<const Mat>& targets, Mat* grad) {
  check_same_shape("softmax_cross_entropy", logits, targets);
  const Mat logp = log_softmax(logits);
  const double batch = static_cast<double>(logits.cols());
  const double loss = -(targets.array() * logp.array()).sum() / batch;
  if (grad != nullptr) cross_entropy_gradient(logp, targets, *grad);
  return loss;
}

Eigen::RowVectorXd softmax_cross_entropy_terms(const Eigen::Ref<const Mat>& logits,
                                               const Eigen::Ref<const Mat>& targets, Mat* grad) {
  check_same_shape("softmax_cross_entropy_terms", logits, targets);
  const Mat logp = log_softmax(logits);
  if (grad != nullptr) cross_entropy_gradient(logp, targets, *grad);
  return -(targets.array() * logp.array()).colwise().sum();
}

double mse(const Eigen::Ref<const Mat>& prediction, const Eigen::Ref<const Mat>& target,
           Mat* grad) {
  check_same_shape("mse", prediction, target);
  const double n = static_cast<double>(prediction.size());
  if (grad != nullptr) {
    *grad = prediction - target;
    const double loss = grad->squaredNorm() / n;
    *grad *= 2.0 / n;
    return loss;
  }
  return (prediction - target).squaredNorm() / n;
}

double support_transform(double x, double eps) {
  const double s = x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
  return s * (std::sqrt(std::fabs(x) + 1.0) - 1.0) + eps * x;
}

double inverse_support_transform(double y, double eps) {
  if (!(eps > 0.0)) throw make_error("inverse_support_transform: eps = ", eps, " must be > 0");
  // With a = |y|, r = sqrt(1 + 4 eps (a + 1 + eps)), the textbook inverse is
  // ((r - 1) / (2 eps))^2 - 1. Writing q = (r - 1) / (2 eps) = 2 (a + 1 + eps) / (r + 1)
  // and q - 1 = 2a (1 - 2 eps / (1 + 2 eps + r)) / (r + 1) removes both
  // cancellations, so h^-1(h(x)) keeps full precision near zero.
  const double a = std::fabs(y);
  const double r = std::sqrt(1.0 + 4.0 * eps * (a + 1.0 + eps));
  const double q = 2.0 * (a + 1.0 + eps) / (r + 1.0);
  const double q_minus_1 = 2.0 * a * (1.0 - 2.0 * eps / (1.0 + 2.0 * eps + r)) / (r + 1.0);
  const double x = q_minus_1 * (q + 1.0);
  return y < 0.0 ? -x : x;
}

Vec scalar_to_two_hot(double x, int support_size) {
  if (support_size < 1)
    throw make_error("scalar_to_two_hot: support_size = ", support_size, " must be >= 1");
  if (std::isnan(x)) throw make_error("scalar_to_two_hot: value is NaN");
  const double s = static_cast<double>(support_size);
  const double c = std::fmin(std::fmax(x, -s), s);
  const double lower = std::floor(c);
  const double upper_weight = c - lower;
  Vec p = Vec::Zero(2 * support_size + 1);
  const int lo = static_cast<int>(lower) + support_size;
  p(lo) = 1.0 - upper_weight;
  if (upper_weight > 0.0) p(lo + 1) = upper_weight;
  return p;
}

double two_hot_to_scalar(const Eigen::Ref<const Vec>& probabilities, int support_size) {
  if (support_size < 1)
    throw make_error("two_hot_to_scalar: support_size = ", support_size, " must be >= 1");
  if (probabilities.size() != 2 * support_size + 1)
    throw make_error("two_hot_to_scalar: ", probabilities.size(), " probabilities for support ",
                     support_size, " (expected ", 2 * support_size + 1, ")");
  double sum = 0.0;
  for (Eigen::Index i = 0; i < probabilities.size(); ++i)
    sum += probabilities(i) * static_cast<double>(i - support_size);
  return sum;
}

void CategoricalSupport::validate() const {
  if (support_size < 1)
    throw make_error("CategoricalSupport: support_size = ", support_size, " must be >= 1");
  if (!(epsilon > 0.0)) throw make_error("CategoricalSupport: epsilon = ", epsilon, " must be > 0");
}

Mat CategoricalSupport::encode(const Eigen::Ref<const Vec>& values) const {
  validate();
  Mat out(bins(), values.size());
  for (Eigen::Index b = 0; b < values.size(); ++b)
    out.col(b) = scalar_to_two_hot(support_transform(values(b), epsilon), support_size);
  return out;
}

Vec CategoricalSupport::decode_logits(const Eigen::Ref<const Mat>& logits) const {
  validate();
  if (logits.rows() != bins())
    throw make_error("CategoricalSupport::decode_logits: ", logits.rows(), " rows, expected ",
                     bins(), " bins");
  const Mat p = softmax(logits);
  Vec out(logits.cols());
  for (Eigen::Index b = 0; b < logits.cols(); ++b)
    out(b) = inverse_support_transform(two_hot_to_scalar(p.col(b), support_size), epsilon);
  return out;
}

}  // namespace lookahead::nn
