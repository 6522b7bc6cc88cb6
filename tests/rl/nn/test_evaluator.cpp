// MlpEvaluator: forward-only evaluation equals Mlp::forward to the last bit
// in double (every layer kind, batch 1 and a batch), is within float
// rounding in float, follows weight changes, and refuses a wrong input.
#include <boost/test/unit_test.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/evaluator.hpp>
#include <lookahead/rl/nn/mlp.hpp>

#include "nn_test_support.hpp"

using namespace lookahead;
using namespace lookahead::nn;
using namespace lookahead::nn::test;

BOOST_AUTO_TEST_SUITE(rl_nn_evaluator)

BOOST_AUTO_TEST_CASE(double_equals_forward_and_float_is_close) {
  for (const char* act : {"relu", "tanh", "elu"})
    for (const bool layer_norm : {false, true}) {
      Mlp mlp(make_mlp_spec({5, 32, 24, 7}, act, "none", layer_norm), 3);
      Rng rng(9);
      MlpEvaluator<double> exact;
      MlpEvaluator<float> approx;
      for (const Eigen::Index batch : {1, 13}) {
        const Mat x = random_matrix(5, batch, rng, 2.0);
        const Mat y = mlp.forward(x);
        BOOST_TEST((exact.evaluate(mlp, x) == y));
        const Eigen::MatrixXf yf = approx.evaluate(mlp, x.cast<float>());
        const double err = (yf.cast<double>() - y).cwiseAbs().maxCoeff();
        BOOST_TEST(err < 1e-4 * (1.0 + y.cwiseAbs().maxCoeff()), act << " float error " << err);
      }
    }
}

BOOST_AUTO_TEST_CASE(float_follows_weight_changes_and_bad_input_is_refused) {
  Mlp mlp(make_mlp_spec({3, 8, 2}, "elu"), 4);
  Rng rng(1);
  const Eigen::MatrixXf x = random_matrix(3, 2, rng).cast<float>();
  MlpEvaluator<float> approx;
  const Eigen::MatrixXf before = approx.evaluate(mlp, x);
  const std::uint64_t stamp = mlp.parameter_stamp();
  mlp.parameters() *= 2.0;  // written through the map: the stamp moved
  BOOST_TEST(mlp.parameter_stamp() != stamp);
  const Eigen::MatrixXf after = approx.evaluate(mlp, x);
  BOOST_TEST(!(after == before));
  const Mlp copy(mlp);
  BOOST_TEST(copy.parameter_stamp() == mlp.parameter_stamp());
  BOOST_CHECK_THROW(approx.evaluate(mlp, Eigen::MatrixXf::Zero(4, 1)), Error);
}

BOOST_AUTO_TEST_SUITE_END()
