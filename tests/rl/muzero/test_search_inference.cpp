// MuZeroNetworks' search face (forward-only, batched, float64 or float32)
// against its training passes: float64 equals represent/dynamics/predict to
// the last bit at batch 1; a batch of B answers as B single calls (to GEMM
// rounding); float32 stays within float rounding; nothing is allocated once
// warm; bad handles and actions are refused.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <functional>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/networks.hpp>
#include <lookahead/rl/nn/evaluator.hpp>
#include <lookahead/rl/search/puct.hpp>

#include "muzero_test_support.hpp"

#include "../../malloc_counter.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;

namespace {

MuZeroNetworksOptions options(int support, bool layer_norm, Activation activation) {
  return {.observation_size = 4,
          .num_actions = 3,
          .latent_size = 6,
          .representation_hidden = {16},
          .dynamics_hidden = {16, 12},
          .prediction_hidden = {16},
          .activation = activation,
          .layer_norm = layer_norm,
          .value_support = support,
          .reward_support = support,
          .seed = 11};
}

Vec observation(Rng& rng) {
  Vec o(4);
  for (Eigen::Index i = 0; i < 4; ++i) o(i) = rng.normal();
  return o;
}

// What the training passes say for one inference: value, prior, reward.
struct Expected {
  double value = 0.0;
  double reward = 0.0;
  std::vector<double> prior;
  Vec latent;
};

Expected expect_from(MuZeroNetworks& net, const Vec& latent, double reward) {
  const MuZeroNetworks::PredictionOutput p = net.predict(latent);
  Expected e;
  e.value = net.decode_value(p.value)(0);
  const Mat prior = nn::softmax(p.policy_logits);
  e.prior.assign(prior.data(), prior.data() + prior.size());
  e.reward = reward;
  e.latent = latent;
  return e;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_muzero_search_inference)

BOOST_AUTO_TEST_CASE(float64_equals_the_training_passes_bit_for_bit) {
  for (const int support : {0, 5})
    for (const bool layer_norm : {false, true})
      for (const Activation act : {Activation::Elu, Activation::Relu, Activation::Tanh}) {
        MuZeroNetworks net(options(support, layer_norm, act));
        Rng rng(3);
        const Vec obs = observation(rng);
        net.begin_search();
        search::Inference root;
        net.initial_inference_from_observation(obs, root);
        const Vec s0 = net.represent(obs).col(0);
        const Expected e0 = expect_from(net, s0, 0.0);
        BOOST_TEST(root.value == e0.value);
        BOOST_TEST(root.prior == e0.prior);
        // Two steps down the learned model.
        Vec s = s0;
        search::Inference node = root;
        for (const int action : {2, 0}) {
          Eigen::VectorXi a(1);
          a(0) = action;
          const MuZeroNetworks::DynamicsOutput d = net.dynamics(s, a);
          const Expected e = expect_from(net, d.latent.col(0), net.decode_reward(d.reward)(0));
          search::Inference next;
          net.recurrent_inference(node.state, action, next);
          BOOST_TEST(next.reward == e.reward);
          BOOST_TEST(next.value == e.value);
          BOOST_TEST(next.prior == e.prior);
          BOOST_TEST(!next.terminal);
          s = e.latent;
          node = next;
        }
      }
}

BOOST_AUTO_TEST_CASE(a_batch_answers_as_single_calls_in_both_precisions) {
  for (const nn::Precision precision : {nn::Precision::Float64, nn::Precision::Float32})
    for (const int support : {0, 5}) {
      MuZeroNetworks net(options(support, false, Activation::Elu));
      MuZeroNetworks reference(net);  // float64, one at a time
      net.set_search_precision(precision);
      BOOST_TEST((net.search_precision() == precision));
      Rng rng(8);
      const int batch = 9;
      std::vector<Vec> obs;
      for (int i = 0; i < batch; ++i) obs.push_back(observation(rng));
      std::vector<search::Inference> roots(batch), single(batch);
      net.begin_search();
      net.initial_inference_batch(obs, roots);
      reference.begin_search();
      for (int i = 0; i < batch; ++i)
        reference.initial_inference_from_observation(obs[i], single[i]);
      std::vector<search::StateHandle> states;
      std::vector<int> actions;
      for (int i = 0; i < batch; ++i) {
        states.push_back(roots[i].state);
        actions.push_back(i % 3);
      }
      std::vector<search::Inference> next(batch), next_single(batch);
      net.recurrent_inference_batch(states, actions, next);
      for (int i = 0; i < batch; ++i)
        reference.recurrent_inference(single[i].state, i % 3, next_single[i]);
      // float64: GEMM against GEMV rounding; float32: float rounding
      // through three networks of two layers each.
      const double tol = precision == nn::Precision::Float64 ? 1e-12 : 2e-4;
      for (int i = 0; i < batch; ++i) {
        BOOST_TEST(std::fabs(roots[i].value - single[i].value) <=
                   tol * (1 + std::fabs(single[i].value)));
        BOOST_TEST(std::fabs(next[i].value - next_single[i].value) <=
                   tol * (1 + std::fabs(next_single[i].value)));
        BOOST_TEST(std::fabs(next[i].reward - next_single[i].reward) <=
                   tol * (1 + std::fabs(next_single[i].reward)));
        for (int a = 0; a < 3; ++a)
          BOOST_TEST(std::fabs(next[i].prior[a] - next_single[i].prior[a]) <= tol);
      }
    }
}

BOOST_AUTO_TEST_CASE(float32_sees_new_weights_and_copies_keep_the_precision) {
  MuZeroNetworks net(options(5, false, Activation::Elu));
  net.set_search_precision(nn::Precision::Float32);
  Rng rng(4);
  const Vec obs = observation(rng);
  search::Inference before, after;
  net.begin_search();
  net.initial_inference_from_observation(obs, before);
  // Scale the prediction network's weights: its cached float copy must go.
  Vec p = net.prediction().parameters();
  net.prediction().set_parameters(3.0 * p);
  net.begin_search();
  net.initial_inference_from_observation(obs, after);
  BOOST_TEST(after.value != before.value);
  MuZeroNetworks reference(net);
  reference.set_search_precision(nn::Precision::Float64);
  search::Inference exact;
  reference.begin_search();
  reference.initial_inference_from_observation(obs, exact);
  BOOST_TEST(std::fabs(after.value - exact.value) <= 2e-4 * (1 + std::fabs(exact.value)));
  const MuZeroNetworks copy(net);
  BOOST_TEST((copy.search_precision() == nn::Precision::Float32));
}

BOOST_AUTO_TEST_CASE(batched_inference_does_not_allocate_once_warm) {
#if LOOKAHEAD_COUNT_MALLOC
  for (const nn::Precision precision : {nn::Precision::Float64, nn::Precision::Float32}) {
    MuZeroNetworks net(options(5, true, Activation::Elu));
    net.set_search_precision(precision);
    Rng rng(2);
    const int batch = 16;
    std::vector<Vec> obs;
    for (int i = 0; i < batch; ++i) obs.push_back(observation(rng));
    std::vector<search::Inference> roots(batch), next(batch);
    std::vector<search::StateHandle> states(batch);
    std::vector<int> actions(batch, 1);
    auto one_search = [&] {
      net.begin_search();
      net.initial_inference_batch(obs, roots);
      for (int i = 0; i < batch; ++i) states[i] = roots[i].state;
      for (int depth = 0; depth < 5; ++depth) {
        net.recurrent_inference_batch(states, actions, next);
        for (int i = 0; i < batch; ++i) states[i] = next[i].state;
      }
    };
    // One tree: batch 1 throughout.
    auto one_tree = [&] {
      net.begin_search();
      net.initial_inference_from_observation(obs[0], roots[0]);
      search::StateHandle s = roots[0].state;
      for (int depth = 0; depth < 5; ++depth) {
        net.recurrent_inference(s, depth % 3, next[0]);
        s = next[0].state;
      }
    };
    for (const auto& run : {std::function<void()>(one_search), std::function<void()>(one_tree)}) {
      run();
      const std::size_t before = g_mallocs;
      for (int i = 0; i < 20; ++i) run();
      BOOST_TEST(g_mallocs - before == 0u, "mallocs in 20 warm searches: " << g_mallocs - before);
    }
  }
#else
  BOOST_TEST_MESSAGE("malloc counting is off under the sanitizers");
#endif
}

BOOST_AUTO_TEST_CASE(bad_handles_actions_and_batches_are_refused) {
  MuZeroNetworks net(options(0, false, Activation::Elu));
  Rng rng(1);
  search::Inference root, next;
  net.begin_search();
  net.initial_inference_from_observation(observation(rng), root);
  BOOST_CHECK_THROW(net.recurrent_inference(root.state + 1, 0, next), Error);
  BOOST_CHECK_THROW(net.recurrent_inference(-1, 0, next), Error);
  BOOST_CHECK_THROW(net.recurrent_inference(root.state, 3, next), Error);
  BOOST_CHECK_THROW(net.initial_inference_from_observation(Vec::Zero(5), next), Error);
  std::vector<search::StateHandle> states{root.state, root.state};
  std::vector<int> actions{0};
  std::vector<search::Inference> out(2);
  BOOST_CHECK_THROW(net.recurrent_inference_batch(states, actions, out), Error);
  net.begin_search();  // the old handle is gone
  BOOST_CHECK_THROW(net.recurrent_inference(root.state, 0, next), Error);
  BOOST_CHECK_THROW(nn::parse_precision("half", "search.precision"), Error);
  BOOST_TEST((nn::parse_precision("float32", "x") == nn::Precision::Float32));
}

BOOST_AUTO_TEST_CASE(batched_puct_over_the_networks_matches_single_trees) {
  // BatchedPuct's trees see the same model answers (to GEMM rounding) as
  // one Puct per tree, so their visit counts agree.
  MuZeroNetworks net(options(5, false, Activation::Elu));
  MuZeroNetworks single_net(net);
  Rng rng(6);
  std::vector<Vec> obs;
  std::vector<search::PuctOptions> opts;
  for (int i = 0; i < 4; ++i) {
    obs.push_back(observation(rng));
    opts.push_back({.simulations = 30, .discount = 0.97, .seed = static_cast<std::uint64_t>(i)});
  }
  search::BatchedPuct batched(opts);
  const std::vector<search::SearchResult> results = batched.search_from_observations(net, obs);
  for (int i = 0; i < 4; ++i) {
    search::Puct puct(opts[i]);
    const search::SearchResult r = puct.search_from_observation(single_net, obs[i]);
    BOOST_TEST(r.visit_counts == results[i].visit_counts);
    BOOST_TEST(std::fabs(r.root_value - results[i].root_value) < 1e-9);
  }
}

BOOST_AUTO_TEST_SUITE_END()
