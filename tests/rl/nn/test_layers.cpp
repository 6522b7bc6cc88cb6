// Every layer's and the Mlp's backward pass against central finite
// differences, in double, for inputs and parameters.
#include <boost/test/unit_test.hpp>

#include <memory>

#include <lookahead/rl/nn/mlp.hpp>

#include "nn_test_support.hpp"

using namespace lookahead;
using namespace lookahead::nn;
using namespace lookahead::nn::test;

namespace {

constexpr double kTolerance = 1e-6;

struct GradientErrors {
  double input = 0.0;
  double parameters = 0.0;
};

// L = sum(R .* layer(X)) with a fixed random R, so dL/dY = R.
GradientErrors check_layer(Layer& layer, Mat x, std::uint64_t seed, bool randomise_params) {
  Rng rng(seed);
  Vec params = Vec::Zero(layer.num_parameters());
  Vec grads = Vec::Zero(layer.num_parameters());
  layer.bind(params.data(), grads.data());
  layer.initialize(rng);
  // Perturb away from the initial values (LayerNorm starts at gain 1, bias 0)
  // so every parameter's gradient is exercised generically.
  if (randomise_params)
    for (Eigen::Index i = 0; i < params.size(); ++i) params(i) += 0.5 * rng.normal();
  const Mat r = random_matrix(layer.out_size(), x.cols(), rng);
  const auto loss = [&] { return r.cwiseProduct(layer.forward(x)).sum(); };

  layer.forward(x);
  const Mat dx = layer.backward(x, r);
  const Vec analytic_dx = dx.reshaped();
  const Vec numeric_dx = numeric_gradient(loss, x.data(), x.size());
  GradientErrors e;
  e.input = relative_error(analytic_dx, numeric_dx);
  if (params.size() > 0) {
    const Vec numeric_dp = numeric_gradient(loss, params.data(), params.size());
    e.parameters = relative_error(grads, numeric_dp);
  }
  return e;
}

// Inputs kept at least 0.05 away from 0, where ReLU/ELU have kinks.
Mat away_from_zero(Mat x) {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    double& v = x.data()[i];
    if (std::fabs(v) < 0.05) v = v < 0 ? v - 0.05 : v + 0.05;
  }
  return x;
}

GradientErrors check_mlp(Mlp& mlp, Mat x, std::uint64_t seed) {
  Rng rng(seed);
  const Mat r = random_matrix(mlp.output_size(), x.cols(), rng);
  const auto loss = [&] { return r.cwiseProduct(mlp.forward(x)).sum(); };
  mlp.zero_grad();
  mlp.forward(x);
  const Vec analytic_dx = mlp.backward(r).reshaped();
  const Vec analytic_dp = mlp.gradients();
  GradientErrors e;
  e.input = relative_error(analytic_dx, numeric_gradient(loss, x.data(), x.size()));
  e.parameters = relative_error(
      analytic_dp, numeric_gradient(loss, mlp.parameters().data(), mlp.num_parameters()));
  return e;
}

void report(const char* what, const GradientErrors& e) {
  BOOST_TEST_MESSAGE("gradient check " << what << ": input rel. error " << e.input
                                       << ", parameter rel. error " << e.parameters);
  BOOST_TEST(e.input < kTolerance);
  BOOST_TEST(e.parameters < kTolerance);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_nn_layers)

BOOST_AUTO_TEST_CASE(linear_gradients) {
  Rng rng(11);
  Linear layer(5, 4, Init::Glorot);
  report("linear", check_layer(layer, random_matrix(5, 3, rng), 12, true));
}

BOOST_AUTO_TEST_CASE(activation_gradients) {
  Rng rng(21);
  const Mat x = away_from_zero(random_matrix(6, 4, rng));
  Relu relu(6);
  report("relu", check_layer(relu, x, 22, false));
  Tanh tanh_layer(6);
  report("tanh", check_layer(tanh_layer, x, 23, false));
  Elu elu(6);
  report("elu", check_layer(elu, x, 24, false));
}

BOOST_AUTO_TEST_CASE(layer_norm_gradients) {
  Rng rng(31);
  LayerNorm layer(7);
  report("layer_norm", check_layer(layer, random_matrix(7, 5, rng, 2.0), 32, true));
  // Batch 1 takes the same code path with one column.
  LayerNorm single(7);
  report("layer_norm batch 1", check_layer(single, random_matrix(7, 1, rng), 33, true));
}

BOOST_AUTO_TEST_CASE(layer_norm_normalises_each_sample) {
  Rng rng(41);
  LayerNorm layer(8);
  Vec params(layer.num_parameters()), grads(layer.num_parameters());
  layer.bind(params.data(), grads.data());
  layer.initialize(rng);
  const Mat y = layer.forward(random_matrix(8, 3, rng, 5.0));
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    BOOST_TEST(std::fabs(y.col(c).mean()) < 1e-12);
    const double var = (y.col(c).array() - y.col(c).mean()).square().mean();
    BOOST_TEST(std::fabs(var - 1.0) < 1e-5);  // epsilon 1e-5 inside the sqrt
  }
}

BOOST_AUTO_TEST_CASE(mlp_gradients_every_activation) {
  Rng rng(51);
  const Mat x = random_matrix(4, 3, rng);
  for (const char* act : {"relu", "tanh", "elu"}) {
    Mlp mlp(make_mlp_spec({4, 6, 5, 3}, act, "tanh"), 52);
    report(act, check_mlp(mlp, x, 53));
  }
  Mlp normed(make_mlp_spec({4, 6, 5, 3}, "elu", "none", true), 54);
  report("elu + layer_norm mlp", check_mlp(normed, x, 55));
}

BOOST_AUTO_TEST_CASE(mlp_gradients_accumulate) {
  Rng rng(61);
  Mlp mlp(make_mlp_spec({3, 4, 2}, "tanh"), 62);
  const Mat x = random_matrix(3, 2, rng);
  const Mat r = random_matrix(2, 2, rng);
  mlp.zero_grad();
  mlp.forward(x);
  mlp.backward(r);
  const Vec once = mlp.gradients();
  mlp.forward(x);
  mlp.backward(r);
  BOOST_TEST(relative_error(mlp.gradients(), 2.0 * once) < 1e-15);
}

BOOST_AUTO_TEST_CASE(batch_columns_are_independent) {
  // A batch gives the same columns as one-sample calls (LayerNorm included).
  Rng rng(71);
  Mlp mlp(make_mlp_spec({5, 8, 8, 3}, "relu", "none", true), 72);
  const Mat x = random_matrix(5, 4, rng);
  const Mat batched = mlp.forward(x);
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const Vec single = mlp.forward(x.col(c));
    BOOST_TEST((single - batched.col(c)).norm() < 1e-13);
  }
}

BOOST_AUTO_TEST_CASE(spec_and_init) {
  const MlpSpec spec = make_mlp_spec({8, 64, 64, 8}, "relu");
  BOOST_TEST(spec.describe() == "8 -> linear 64 -> relu -> linear 64 -> relu -> linear 8");
  Mlp mlp(spec, 1);
  BOOST_TEST(mlp.num_parameters() == 8 * 64 + 64 + 64 * 64 + 64 + 64 * 8 + 8);
  BOOST_TEST((static_cast<const Linear&>(mlp.layer(0)).init() == Init::He));
  BOOST_TEST((static_cast<const Linear&>(mlp.layer(4)).init() == Init::Glorot));
  // Same seed, same parameters; another seed, others.
  BOOST_TEST((Mlp(spec, 1).parameters() - mlp.parameters()).norm() == 0.0);
  BOOST_TEST((Mlp(spec, 2).parameters() - mlp.parameters()).norm() > 0.0);
  // He scale: the first layer's weights have standard deviation ~ sqrt(2/8) = 0.5.
  const Vec w = mlp.parameters().head(8 * 64);
  const double sd = std::sqrt((w.array() - w.mean()).square().mean());
  BOOST_TEST(std::fabs(sd - 0.5) < 0.05);
}

BOOST_AUTO_TEST_CASE(copies_are_independent) {
  Rng rng(81);
  Mlp a(make_mlp_spec({3, 5, 2}, "tanh"), 82);
  Mlp b = a;
  const Mat x = random_matrix(3, 2, rng);
  const Mat ya = a.forward(x);
  BOOST_TEST((b.forward(x) - ya).norm() == 0.0);
  b.parameters().array() += 1.0;
  BOOST_TEST((a.forward(x) - ya).norm() == 0.0);
  Mlp c = std::move(b);
  BOOST_TEST((c.forward(x) - ya).norm() > 0.0);
  a = c;
  BOOST_TEST((a.forward(x) - c.forward(x)).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(bad_input_errors) {
  BOOST_CHECK_EXCEPTION(make_mlp_spec({4, 8, 2}, "sigmoid"), Error, MessageHas{"sigmoid"});
  BOOST_CHECK_EXCEPTION(make_mlp_spec({4, 8, 2}, "relu", "softplus"), Error,
                        MessageHas{"softplus"});
  BOOST_CHECK_EXCEPTION(make_mlp_spec({4}, "relu"), Error, MessageHas{"at least"});
  BOOST_CHECK_EXCEPTION(make_mlp_spec({4, 0, 2}, "relu"), Error, MessageHas{"size = 0"});
  BOOST_CHECK_EXCEPTION(layer_kind_from_name("conv"), Error, MessageHas{"conv"});
  Mlp mlp(make_mlp_spec({4, 8, 2}, "relu"), 3);
  BOOST_CHECK_EXCEPTION(mlp.forward(Mat::Zero(5, 1)), Error, MessageHas{"5 rows"});
  mlp.forward(Mat::Zero(4, 3));
  BOOST_CHECK_EXCEPTION(mlp.backward(Mat::Zero(2, 2)), Error, MessageHas{"2 x 2"});
  BOOST_CHECK_EXCEPTION(mlp.set_parameters(Vec::Zero(3)), Error, MessageHas{"3 values"});
  Linear unbound(2, 2, Init::He);
  BOOST_CHECK_EXCEPTION(unbound.forward(Mat::Zero(2, 1)), Error, MessageHas{"not bound"});
}

BOOST_AUTO_TEST_SUITE_END()
