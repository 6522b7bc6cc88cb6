// Losses against finite differences; MuZero's transform and two-hot support.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>

#include <lookahead/rl/nn/losses.hpp>

#include "nn_test_support.hpp"

using namespace lookahead;
using namespace lookahead::nn;
using namespace lookahead::nn::test;

BOOST_AUTO_TEST_SUITE(rl_nn_losses)

BOOST_AUTO_TEST_CASE(cross_entropy_gradient) {
  Rng rng(101);
  Mat logits = random_matrix(6, 4, rng, 3.0);
  // Target distributions (columns sum to 1), and one unnormalised column to
  // check the general gradient p * sum(t) - t.
  Mat targets = random_matrix(6, 4, rng).array().exp().matrix();
  for (Eigen::Index c = 0; c < 3; ++c) targets.col(c) /= targets.col(c).sum();
  Mat grad;
  softmax_cross_entropy(logits, targets, &grad);
  const Vec numeric = numeric_gradient([&] { return softmax_cross_entropy(logits, targets); },
                                       logits.data(), logits.size());
  const double err = relative_error(grad.reshaped(), numeric);
  BOOST_TEST_MESSAGE("gradient check softmax_cross_entropy: rel. error " << err);
  BOOST_TEST(err < 1e-6);
}

BOOST_AUTO_TEST_CASE(cross_entropy_terms_match_the_loss) {
  // The per-column terms average to the loss, each is that column's own
  // cross-entropy, and the gradient is the loss's, bit for bit.
  Rng rng(103);
  const Mat logits = random_matrix(5, 7, rng, 3.0);
  Mat targets = random_matrix(5, 7, rng).array().exp().matrix();
  for (Eigen::Index c = 0; c < targets.cols(); ++c) targets.col(c) /= targets.col(c).sum();
  Mat grad_loss, grad_terms;
  const double loss = softmax_cross_entropy(logits, targets, &grad_loss);
  const Eigen::RowVectorXd terms = softmax_cross_entropy_terms(logits, targets, &grad_terms);
  BOOST_REQUIRE_EQUAL(terms.size(), 7);
  BOOST_TEST(std::fabs(terms.mean() - loss) < 1e-14);
  for (Eigen::Index c = 0; c < terms.size(); ++c)
    BOOST_TEST(std::fabs(terms(c) - softmax_cross_entropy(logits.col(c), targets.col(c))) < 1e-14);
  BOOST_TEST((grad_terms.array() == grad_loss.array()).all());
  BOOST_CHECK_THROW(softmax_cross_entropy_terms(logits, targets.topRows(4)), Error);
}

BOOST_AUTO_TEST_CASE(cross_entropy_values_and_stability) {
  // Uniform logits against a one-hot target: log K.
  const Mat logits = Mat::Zero(4, 1);
  Mat target = Mat::Zero(4, 1);
  target(2, 0) = 1.0;
  BOOST_TEST(std::fabs(softmax_cross_entropy(logits, target) - std::log(4.0)) < 1e-15);
  // Huge logits neither overflow nor lose the answer: the shift is exact.
  const Mat big = Mat::Constant(4, 1, 1e4) + logits;
  Mat grad;
  const double loss = softmax_cross_entropy(big, target, &grad);
  BOOST_TEST(std::fabs(loss - std::log(4.0)) < 1e-12);
  BOOST_TEST(grad.allFinite());
  Mat huge(2, 1);
  huge << 1000.0, -1000.0;
  Mat first = Mat::Zero(2, 1);
  first(0, 0) = 1.0;
  BOOST_TEST(softmax_cross_entropy(huge, first) == 0.0);
  Mat second = Mat::Zero(2, 1);
  second(1, 0) = 1.0;
  BOOST_TEST(std::fabs(softmax_cross_entropy(huge, second) - 2000.0) < 1e-9);
  const Mat p = softmax(huge);
  BOOST_TEST(p.allFinite());
  BOOST_TEST(std::fabs(p.sum() - 1.0) < 1e-15);
}

BOOST_AUTO_TEST_CASE(mse_gradient) {
  Rng rng(111);
  Mat y = random_matrix(3, 5, rng);
  const Mat t = random_matrix(3, 5, rng);
  Mat grad;
  const double loss = mse(y, t, &grad);
  BOOST_TEST(std::fabs(loss - (y - t).squaredNorm() / 15.0) < 1e-15);
  const Vec numeric = numeric_gradient([&] { return mse(y, t); }, y.data(), y.size());
  const double err = relative_error(grad.reshaped(), numeric);
  BOOST_TEST_MESSAGE("gradient check mse: rel. error " << err);
  BOOST_TEST(err < 1e-6);
}

BOOST_AUTO_TEST_CASE(loss_shape_errors) {
  BOOST_CHECK_EXCEPTION(mse(Mat::Zero(2, 3), Mat::Zero(3, 2)), Error, MessageHas{"3 x 2"});
  BOOST_CHECK_EXCEPTION(softmax_cross_entropy(Mat::Zero(2, 3), Mat::Zero(2, 2)), Error,
                        MessageHas{"2 x 2"});
  BOOST_CHECK_EXCEPTION(mse(Mat::Zero(2, 0), Mat::Zero(2, 0)), Error, MessageHas{"empty"});
}

BOOST_AUTO_TEST_CASE(support_transform_round_trip) {
  BOOST_TEST(support_transform(0.0) == 0.0);
  // h(3) = sqrt(4) - 1 + 0.003 = 1.003, by hand.
  BOOST_TEST(std::fabs(support_transform(3.0) - 1.003) < 1e-15);
  BOOST_TEST(std::fabs(support_transform(-3.0) + 1.003) < 1e-15);
  double worst = 0.0;
  // From 1e-12 to 1e9 on a log grid, both signs, plus integers around zero.
  for (double mag = 1e-12; mag < 1e9; mag *= 1.37) {
    for (const double x : {mag, -mag}) {
      const double back = inverse_support_transform(support_transform(x));
      worst = std::max(worst, std::fabs(back - x) / std::max(1.0, std::fabs(x)));
    }
  }
  for (int i = -50; i <= 50; ++i) {
    const double x = 0.25 * i;
    const double back = inverse_support_transform(support_transform(x));
    worst = std::max(worst, std::fabs(back - x) / std::max(1.0, std::fabs(x)));
  }
  BOOST_TEST_MESSAGE("h^-1(h(x)) worst error (relative to max(1,|x|)): " << worst);
  BOOST_TEST(worst < 1e-9);
  // And the other way: h(h^-1(y)) on the range a 300-bin support covers.
  double worst_y = 0.0;
  for (double y = -300.0; y <= 300.0; y += 0.37)
    worst_y = std::max(worst_y, std::fabs(support_transform(inverse_support_transform(y)) - y));
  BOOST_TEST(worst_y < 1e-9);
  BOOST_CHECK_EXCEPTION(inverse_support_transform(1.0, 0.0), Error, MessageHas{"eps = 0"});
}

BOOST_AUTO_TEST_CASE(two_hot_exact) {
  const int s = 5;
  // Values whose fractional part is a short binary fraction are encoded and
  // decoded without rounding.
  for (const double x : {0.0, 1.0, -1.0, 2.25, -2.25, 3.5, -0.75, 4.875, 5.0, -5.0}) {
    const Vec p = scalar_to_two_hot(x, s);
    BOOST_TEST(p.size() == 11);
    BOOST_TEST(p.sum() == 1.0);
    BOOST_TEST((p.array() >= 0.0).all());
    BOOST_TEST((p.array() > 0.0).count() <= 2);
    BOOST_TEST(two_hot_to_scalar(p, s) == x);
  }
  // 2.25 puts 0.75 on bin 2 and 0.25 on bin 3 (indices 7 and 8).
  const Vec p = scalar_to_two_hot(2.25, s);
  BOOST_TEST(p(7) == 0.75);
  BOOST_TEST(p(8) == 0.25);
  // Arbitrary values round-trip to rounding error; outside the support clamp.
  Rng rng(121);
  for (int i = 0; i < 1000; ++i) {
    const double x = rng.uniform(-5.0, 5.0);
    BOOST_TEST(std::fabs(two_hot_to_scalar(scalar_to_two_hot(x, s), s) - x) < 1e-14);
  }
  BOOST_TEST(two_hot_to_scalar(scalar_to_two_hot(17.0, s), s) == 5.0);
  BOOST_TEST(two_hot_to_scalar(scalar_to_two_hot(-17.0, s), s) == -5.0);
  BOOST_CHECK_EXCEPTION(scalar_to_two_hot(std::numeric_limits<double>::quiet_NaN(), s), Error,
                        MessageHas{"NaN"});
  BOOST_CHECK_EXCEPTION(scalar_to_two_hot(1.0, 0), Error, MessageHas{"support_size = 0"});
  BOOST_CHECK_EXCEPTION(two_hot_to_scalar(Vec::Zero(10), s), Error, MessageHas{"expected 11"});
}

BOOST_AUTO_TEST_CASE(categorical_support_round_trip) {
  const CategoricalSupport support{.support_size = 300, .epsilon = 0.001};
  Vec values(6);
  values << 0.0, 1.0, -7.5, 42.0, 1000.0, -12345.0;
  const Mat targets = support.encode(values);
  BOOST_TEST(targets.rows() == 601);
  // Logits whose softmax is exactly the target, up to rounding: log of it.
  const Mat logits = (targets.array() + 1e-300).log().matrix();
  const Vec decoded = support.decode_logits(logits);
  for (Eigen::Index i = 0; i < values.size(); ++i)
    BOOST_TEST(std::fabs(decoded(i) - values(i)) < 1e-9 * std::max(1.0, std::fabs(values(i))));
  BOOST_CHECK_EXCEPTION((CategoricalSupport{.support_size = 0}.validate()), Error,
                        MessageHas{"support_size = 0"});
  BOOST_CHECK_EXCEPTION((CategoricalSupport{.support_size = 3, .epsilon = -1.0}.validate()), Error,
                        MessageHas{"epsilon = -1"});
  BOOST_CHECK_EXCEPTION(support.decode_logits(Mat::Zero(5, 1)), Error, MessageHas{"601 bins"});
}

BOOST_AUTO_TEST_SUITE_END()
