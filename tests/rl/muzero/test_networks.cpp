// The three networks: shapes, min-max scaling and its backward pass, the
// categorical heads, and the SearchModel face driven by Puct.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <numeric>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/networks.hpp>
#include <lookahead/rl/search/puct.hpp>

#include "muzero_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;

namespace {

MuZeroNetworksOptions small_options(int value_support, int reward_support) {
  return {.observation_size = 4,
          .num_actions = 3,
          .latent_size = 6,
          .representation_hidden = {8},
          .dynamics_hidden = {8},
          .prediction_hidden = {8},
          .value_support = value_support,
          .reward_support = reward_support,
          .seed = 5};
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_muzero_networks)

BOOST_AUTO_TEST_CASE(min_max_scaling_and_its_gradient) {
  Rng rng(3);
  Mat x(5, 3);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.normal();
  const Mat s = min_max_scale(x);
  for (Eigen::Index b = 0; b < 3; ++b) {
    BOOST_TEST(s.col(b).minCoeff() == 0.0);
    BOOST_TEST(std::fabs(s.col(b).maxCoeff() - 1.0) < 1e-15);
  }
  Mat r(5, 3);
  for (Eigen::Index i = 0; i < r.size(); ++i) r.data()[i] = rng.normal();
  const auto loss = [&] { return r.cwiseProduct(min_max_scale(x)).sum(); };
  const Vec analytic = min_max_scale_backward(x, r).reshaped();
  const double err = relative_error(analytic, numeric_gradient(loss, x.data(), x.size()));
  BOOST_TEST_MESSAGE("min-max scaling gradient rel. error " << err);
  BOOST_TEST(err < 1e-8);
  // A constant column: the range is held at kMinMaxRange, output 0, and the
  // gradient is that of (x - min) / kMinMaxRange.
  Mat c = Mat::Constant(4, 1, 2.0);
  BOOST_TEST(min_max_scale(c).norm() == 0.0);
  Mat dc = min_max_scale_backward(c, Mat::Ones(4, 1));
  BOOST_TEST(std::fabs(dc.sum()) < 1e-9);
}

BOOST_AUTO_TEST_CASE(shapes_and_heads) {
  for (const int support : {0, 5}) {
    MuZeroNetworks net(small_options(support, support));
    BOOST_TEST(net.value_outputs() == (support == 0 ? 1 : 11));
    Rng rng(1);
    Mat obs(4, 2);
    for (Eigen::Index i = 0; i < obs.size(); ++i) obs.data()[i] = rng.normal();
    const Mat s = net.represent(obs);
    BOOST_TEST(s.rows() == 6);
    BOOST_TEST(s.minCoeff() >= 0.0);
    BOOST_TEST(s.maxCoeff() <= 1.0 + 1e-15);
    Eigen::VectorXi a(2);
    a << 0, 2;
    const auto d = net.dynamics(s, a);
    BOOST_TEST(d.latent.rows() == 6);
    BOOST_TEST(d.reward.rows() == net.reward_outputs());
    const auto p = net.predict(d.latent);
    BOOST_TEST(p.policy_logits.rows() == 3);
    BOOST_TEST(net.decode_value(p.value).size() == 2);
    BOOST_TEST(net.decode_value(p.value).allFinite());
    a(1) = 3;
    BOOST_CHECK_THROW(net.dynamics(s, a), Error);
    const Vec all = net.all_parameters();
    BOOST_TEST(all.size() == net.num_parameters());
    net.set_all_parameters(all * 2.0);
    BOOST_TEST((net.all_parameters() - 2.0 * all).norm() == 0.0);
  }
  BOOST_CHECK_THROW(MuZeroNetworks(MuZeroNetworksOptions{.observation_size = 4, .num_actions = 0}),
                    Error);
  BOOST_CHECK_EXCEPTION(parse_activation("sigmoid", "activation"), Error, [](const Error& e) {
    return std::string(e.what()) == "activation = 'sigmoid' (known: relu, elu, tanh)";
  });
  for (const Activation a : {Activation::Relu, Activation::Elu, Activation::Tanh})
    BOOST_TEST((parse_activation(to_string(a), "activation") == a), to_string(a));
}

BOOST_AUTO_TEST_CASE(same_seed_same_networks) {
  const MuZeroNetworks a(small_options(0, 0));
  const MuZeroNetworks b(small_options(0, 0));
  MuZeroNetworksOptions other = small_options(0, 0);
  other.seed = 6;
  const MuZeroNetworks c(other);
  BOOST_TEST((a.all_parameters() == b.all_parameters()));
  BOOST_TEST(!(a.all_parameters() == c.all_parameters()));
}

BOOST_AUTO_TEST_CASE(puct_searches_the_untrained_model) {
  for (const int support : {0, 5}) {
    MuZeroNetworks net(small_options(support, support));
    search::Puct puct({.simulations = 40, .discount = 0.97, .seed = 9});
    Vec obs(4);
    obs << 0.1, -0.2, 0.3, 0.05;
    const search::SearchResult res = puct.search_from_observation(net, obs);
    BOOST_TEST(res.simulations == 40);
    BOOST_TEST(res.policy.size() == 3u);
    BOOST_TEST(std::fabs(std::accumulate(res.policy.begin(), res.policy.end(), 0.0) - 1.0) < 1e-12);
    for (const double p : res.policy) BOOST_TEST(p >= 0.0);
    BOOST_TEST(std::accumulate(res.visit_counts.begin(), res.visit_counts.end(), 0) == 40);
    BOOST_TEST((res.action >= 0 && res.action < 3));
    BOOST_TEST(std::isfinite(res.root_value));
    BOOST_TEST(res.max_depth >= 2);  // the learned dynamics was unrolled
    // The same seed and model give the same search.
    search::Puct again({.simulations = 40, .discount = 0.97, .seed = 9});
    const search::SearchResult res2 = again.search_from_observation(net, obs);
    BOOST_TEST(res2.visit_counts == res.visit_counts);
    BOOST_TEST(res2.root_value == res.root_value);
    BOOST_CHECK_THROW(puct.search_from_observation(net, Vec::Zero(3)), Error);
  }
}

BOOST_AUTO_TEST_SUITE_END()
