// Unrolled training: the full loss gradient (through prediction, dynamics,
// min-max scaling and representation, K steps, both head kinds, with and
// without the 1/2 dynamics gradient scale, with and without the consistency
// term) against central differences of an independently written forward loss; a few hundred Adam
// steps on a fixed synthetic replay reduce the loss; non-finite losses skip the update; importance
// weights scale each sample's loss and gradient (all-ones weights change nothing, bit for bit);
// per-sample value errors; reanalyse replaces exactly the bootstrap values by the network's,
// checked by hand; a sharded step equals the undivided one up to rounding, whatever the thread
// count.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/training.hpp>
#include <lookahead/rl/nn/losses.hpp>

#include "muzero_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;

namespace {

constexpr double kTolerance = 1e-6;

// The MuZero objective written directly from the networks' public forward
// passes. With `frozen`, the dynamics sees sigma s_k + (1 - sigma) frozen_k:
// equal in value to s_k at the parameters the latents were frozen at, but
// with a true gradient through it of sigma times the gradient through s_k, so
// the scaled "gradient" train_step uses is an honest derivative to check.
// `targets`: sg(h(o_{t+k})) for k = 1..K, computed once (the consistency
// term's targets carry no gradient); unused when its weight is 0.
double reference_loss(MuZeroNetworks& net, const Batch& batch, const TrainingOptions& o,
                      const std::vector<Mat>* frozen, double sigma, std::vector<Mat>* latents,
                      const std::vector<Mat>& targets) {
  const int k_steps = batch.unroll_steps();
  Mat s = net.represent(batch.observations);
  double total = 0.0;
  for (int k = 0; k <= k_steps; ++k) {
    if (latents != nullptr) latents->push_back(s);
    const double w = k == 0 ? 1.0 : 1.0 / k_steps;
    const auto p = net.predict(s);
    total +=
        w * (o.policy_loss_weight *
                 nn::softmax_cross_entropy(p.policy_logits, batch.target_policies[std::size_t(k)]) +
             o.value_loss_weight *
                 reference_head_loss(net, p.value, batch.target_values.row(k).transpose(), true));
    if (k == k_steps) break;
    const Mat in =
        frozen != nullptr ? Mat(sigma * s + (1.0 - sigma) * (*frozen)[std::size_t(k)]) : s;
    const auto d = net.dynamics(in, batch.actions.row(k).transpose());
    total += (1.0 / k_steps) * o.reward_loss_weight *
             reference_head_loss(net, d.reward, batch.target_rewards.row(k + 1).transpose(), false);
    s = d.latent;
    if (o.consistency_loss_weight > 0.0) {
      const Mat& c = targets[std::size_t(k)];
      double sum = 0.0;
      for (Eigen::Index j = 0; j < s.cols(); ++j)
        sum += batch.next_mask(k, j) * (s.col(j) - c.col(j)).squaredNorm() / double(s.rows());
      total += (1.0 / k_steps) * o.consistency_loss_weight * sum / double(s.cols());
    }
  }
  return total;
}

struct CheckResult {
  double forward_difference = 0.0;
  double gradient_error = 0.0;
  Vec analytic;
};

CheckResult check_gradient(int support, int k_steps, double sigma, double consistency = 0.0) {
  MuZeroNetworks net(tiny_network_options(support));
  // Nudge the initial weights so no parameter sits at an exact zero (biases).
  Rng rng(23);
  net.set_all_parameters(net.all_parameters() + 0.3 * random_vector(net.num_parameters(), rng));
  const Batch batch = random_batch(k_steps, 2, 3, 2, 31 + std::uint64_t(support));
  TrainingOptions o;
  o.policy_loss_weight = 1.0;
  o.value_loss_weight = 0.7;
  o.reward_loss_weight = 1.3;
  o.dynamics_gradient_scale = sigma;
  o.consistency_loss_weight = consistency;
  std::vector<Mat> targets;
  for (const Mat& next : batch.next_observations) targets.push_back(net.represent(next));

  std::vector<Mat> frozen;
  const double ref0 = reference_loss(net, batch, o, nullptr, 1.0, &frozen, targets);
  const LossParts parts = unrolled_loss(net, batch, o, true);
  Vec analytic(net.num_parameters());
  analytic << net.representation().gradients(), net.dynamics_net().gradients(),
      net.prediction().gradients();

  const auto f = [&] { return reference_loss(net, batch, o, &frozen, sigma, nullptr, targets); };
  Vec numeric(net.num_parameters());
  Eigen::Index at = 0;
  for (nn::Mlp* mlp : {&net.representation(), &net.dynamics_net(), &net.prediction()}) {
    numeric.segment(at, mlp->num_parameters()) =
        numeric_gradient(f, mlp->parameters().data(), mlp->num_parameters());
    at += mlp->num_parameters();
  }
  CheckResult r;
  r.forward_difference = std::fabs(parts.total - ref0);
  r.gradient_error = relative_error(analytic, numeric);
  r.analytic = analytic;
  BOOST_TEST_MESSAGE("unrolled loss gradient, support "
                     << support << ", K " << k_steps << ", scale " << sigma << ", c_c "
                     << consistency << ": loss " << parts.total << ", rel. error "
                     << r.gradient_error << " over " << net.num_parameters() << " parameters");
  return r;
}

// Sample j of `b` alone.
Batch column(const Batch& b, Eigen::Index j) {
  Batch c;
  c.observations = b.observations.col(j);
  c.actions = b.actions.col(j);
  c.target_values = b.target_values.col(j);
  c.target_rewards = b.target_rewards.col(j);
  for (const Mat& pi : b.target_policies) c.target_policies.push_back(pi.col(j));
  for (const Mat& o : b.next_observations) c.next_observations.push_back(o.col(j));
  c.next_mask = b.next_mask.col(j);
  return c;
}

Vec all_gradients(MuZeroNetworks& net) {
  Vec g(net.num_parameters());
  g << net.representation().gradients(), net.dynamics_net().gradients(),
      net.prediction().gradients();
  return g;
}

// Four steps, rewards 1..4, root values 10..40, 1-d observations 0..4.
Trajectory hand_trajectory(bool terminated) {
  Trajectory tr;
  for (int t = 0; t <= 4; ++t) tr.observations.push_back(Vec::Constant(1, t));
  tr.actions = {0, 1, 1, 0};
  tr.rewards = {1.0, 2.0, 3.0, 4.0};
  tr.root_values = {10.0, 20.0, 30.0, 40.0};
  for (int t = 0; t < 4; ++t) tr.policies.push_back(Vec::Constant(2, 0.5));
  tr.terminated = terminated;
  tr.final_value = 100.0;
  return tr;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_muzero_training)

BOOST_AUTO_TEST_CASE(importance_weights_scale_each_sample) {
  for (const int support : {0, 3}) {
    BOOST_TEST_CONTEXT("support " << support) {
      MuZeroNetworks net(tiny_network_options(support));
      TrainingOptions o;
      o.consistency_loss_weight = 0.7;  // its per-sample terms are weighted too
      Batch batch = random_batch(3, 4, 3, 2, 41);
      const LossParts plain = unrolled_loss(net, batch, o, true);
      const Vec plain_grad = all_gradients(net);
      // All-ones weights take the unweighted path: identical numbers.
      batch.weights = Mat::Ones(1, 4);
      const LossParts ones = unrolled_loss(net, batch, o, true);
      BOOST_TEST(ones.total == plain.total);
      BOOST_TEST((all_gradients(net) - plain_grad).cwiseAbs().maxCoeff() == 0.0);
      // Weighted: the mean of w_b times each sample's own loss and gradient.
      batch.weights = Mat{{0.5, 1.0, 0.25, 2.0}};
      const LossParts weighted = unrolled_loss(net, batch, o, true);
      const Vec weighted_grad = all_gradients(net);
      double total = 0.0, policy = 0.0, value = 0.0, reward = 0.0, consistency = 0.0;
      Vec grad = Vec::Zero(net.num_parameters());
      for (Eigen::Index j = 0; j < 4; ++j) {
        const double w = batch.weights(0, j);
        const LossParts one = unrolled_loss(net, column(batch, j), o, true);
        total += w * one.total / 4.0;
        policy += w * one.policy / 4.0;
        value += w * one.value / 4.0;
        reward += w * one.reward / 4.0;
        consistency += w * one.consistency / 4.0;
        grad += w * all_gradients(net) / 4.0;
      }
      BOOST_TEST(std::fabs(weighted.total - total) < 1e-12);
      BOOST_TEST(std::fabs(weighted.policy - policy) < 1e-12);
      BOOST_TEST(std::fabs(weighted.value - value) < 1e-12);
      BOOST_TEST(std::fabs(weighted.reward - reward) < 1e-12);
      BOOST_TEST(std::fabs(weighted.consistency - consistency) < 1e-12);
      BOOST_TEST(weighted.consistency > 0.0);
      BOOST_TEST(relative_error(weighted_grad, grad) < 1e-12);
      BOOST_TEST(std::fabs(weighted.total - plain.total) > 1e-6);
      // Per-sample value errors at k = 0.
      const Vec v = net.decode_value(net.predict(net.represent(batch.observations)).value);
      BOOST_REQUIRE_EQUAL(weighted.value_errors.size(), 4);
      for (Eigen::Index j = 0; j < 4; ++j)
        BOOST_TEST(std::fabs(weighted.value_errors(j) -
                             std::fabs(v(j) - batch.target_values(0, j))) < 1e-12);
      // Malformed weights.
      batch.weights = Mat::Ones(1, 3);
      BOOST_CHECK_THROW(unrolled_loss(net, batch, o, false), Error);
      batch.weights = Mat{{1.0, -1.0, 1.0, 1.0}};
      BOOST_CHECK_THROW(unrolled_loss(net, batch, o, false), Error);
    }
  }
}

BOOST_AUTO_TEST_CASE(reanalyse_rebootstraps_from_the_network) {
  MuZeroNetworks net({.observation_size = 1,
                      .num_actions = 2,
                      .latent_size = 4,
                      .representation_hidden = {6},
                      .dynamics_hidden = {6},
                      .prediction_hidden = {6},
                      .value_support = 3,
                      .reward_support = 3,
                      .seed = 5});
  const auto value_at = [&net](double x) {
    return net.decode_value(net.predict(net.represent(Mat::Constant(1, 1, x))).value)(0);
  };
  const double g = 0.5;
  for (const bool terminated : {false, true}) {
    BOOST_TEST_CONTEXT("terminated " << terminated) {
      ReplayBuffer buffer(1, 2, {.unroll_steps = 2, .td_steps = 2, .discount = g}, 1);
      buffer.add(hand_trajectory(terminated));
      Rng rng(0);
      Batch batch = buffer.make_batch({{0, 1}, {0, 0}}, rng);
      const Batch stored = batch;
      const int replaced = reanalyse_value_targets(batch, buffer, net, 1);
      // Sample 0 starts at t = 1 (T = 4, n = 2):
      //   z_1 = r_1 + g r_2 + g^2 v(o_3), always a bootstrap inside the episode;
      //   z_2 = r_2 + g r_3 + g^2 v(o_4) and z_3 = r_3 + g v(o_4) after a
      //   truncation (stored: final_value 100), nothing added after a termination.
      BOOST_TEST(std::fabs(batch.target_values(0, 0) - (2.0 + g * 3.0 + g * g * value_at(3.0))) <
                 1e-12);
      BOOST_TEST(std::fabs(stored.target_values(0, 0) - (2.0 + g * 3.0 + g * g * 40.0)) < 1e-12);
      if (terminated) {
        BOOST_TEST(replaced == 1);
        BOOST_TEST(batch.target_values(1, 0) == 3.0 + g * 4.0);
        BOOST_TEST(batch.target_values(2, 0) == 4.0);
      } else {
        BOOST_TEST(replaced == 3);
        BOOST_TEST(std::fabs(batch.target_values(1, 0) - (3.0 + g * 4.0 + g * g * value_at(4.0))) <
                   1e-12);
        BOOST_TEST(std::fabs(batch.target_values(2, 0) - (4.0 + g * value_at(4.0))) < 1e-12);
      }
      // Only the first `count` samples, only the values.
      BOOST_TEST((batch.target_values.col(1) == stored.target_values.col(1)));
      BOOST_TEST((batch.target_rewards == stored.target_rewards));
      BOOST_TEST((batch.target_policies[0] == stored.target_policies[0]));
      BOOST_TEST(reanalyse_value_targets(batch, buffer, net, 0) == 0);
      BOOST_CHECK_THROW(reanalyse_value_targets(batch, buffer, net, 3), Error);
      Batch unplaced = stored;
      unplaced.positions.pop_back();
      BOOST_CHECK_THROW(reanalyse_value_targets(unplaced, buffer, net, 1), Error);
    }
  }
}

BOOST_AUTO_TEST_CASE(unrolled_gradient_matches_central_differences) {
  for (const int support : {0, 3})
    for (const int k_steps : {2, 3}) {
      const CheckResult exact = check_gradient(support, k_steps, 1.0);
      const CheckResult halved = check_gradient(support, k_steps, 0.5);
      for (const CheckResult* r : {&exact, &halved}) {
        BOOST_TEST(r->forward_difference < 1e-12);
        BOOST_TEST(r->gradient_error < kTolerance);
      }
      // The scale must matter, or the second check would prove nothing.
      const double change = relative_error(exact.analytic, halved.analytic);
      BOOST_TEST_MESSAGE("  gradient change from scale 1 to 1/2: " << change);
      BOOST_TEST(change > 1e-3);
      // With the consistency term (one sample masked at the last step), at
      // both scales; it must change the gradient too.
      for (const double sigma : {1.0, 0.5}) {
        const CheckResult c = check_gradient(support, k_steps, sigma, 0.8);
        BOOST_TEST(c.forward_difference < 1e-12);
        BOOST_TEST(c.gradient_error < kTolerance);
        BOOST_TEST(relative_error(c.analytic, sigma == 1.0 ? exact.analytic : halved.analytic) >
                   1e-3);
      }
    }
}

BOOST_AUTO_TEST_CASE(loss_parts_add_up) {
  MuZeroNetworks net(tiny_network_options(0));
  const Batch batch = random_batch(3, 4, 3, 2, 5);
  TrainingOptions o;
  const LossParts p = unrolled_loss(net, batch, o, false);
  BOOST_TEST(std::fabs(p.total - (o.policy_loss_weight * p.policy + o.value_loss_weight * p.value +
                                  o.reward_loss_weight * p.reward)) < 1e-12);
  BOOST_TEST(p.gradient_norm == 0.0);
  BOOST_TEST(p.consistency == 0.0);  // off: not computed
  o.consistency_loss_weight = 0.6;
  const LossParts c = unrolled_loss(net, batch, o, false);
  BOOST_TEST(c.consistency > 0.0);
  BOOST_TEST(c.policy == p.policy);
  BOOST_TEST(std::fabs(c.total - (p.total + 0.6 * c.consistency)) < 1e-12);
  // The term needs the batch's next observations.
  Batch bare = batch;
  bare.next_observations.clear();
  BOOST_CHECK_EXCEPTION(unrolled_loss(net, bare, o, false), Error,
                        MessageHas{"consistency_loss_weight > 0 needs"});
  bare = batch;
  bare.next_observations[1].conservativeResize(2, Eigen::NoChange);
  BOOST_CHECK_EXCEPTION(unrolled_loss(net, bare, o, false), Error,
                        MessageHas{"next observation block is 2 x 4"});
  o.consistency_loss_weight = -1.0;
  BOOST_CHECK_EXCEPTION(Learner(net, o), Error, MessageHas{"consistency_loss_weight = -1"});
  o.consistency_loss_weight = 0.0;
  Batch wrong = batch;
  wrong.observations.conservativeResize(2, Eigen::NoChange);
  BOOST_CHECK_THROW(unrolled_loss(net, wrong, o, false), Error);
  o.dynamics_gradient_scale = 1.5;
  BOOST_CHECK_THROW(Learner(net, o), Error);
}

BOOST_AUTO_TEST_CASE(training_reduces_the_loss_on_a_fixed_replay) {
  for (const int support : {0, 5}) {
    const auto run = [support](int steps, LossParts& before, LossParts& after) {
      ReplayBuffer buffer(5, 2, {.unroll_steps = 3, .td_steps = 5, .discount = 0.9}, 101);
      Rng world(7);
      for (int i = 0; i < 20; ++i) buffer.add(chain_trajectory(5, 12, 0.9, world));
      MuZeroNetworks net({.observation_size = 5,
                          .num_actions = 2,
                          .latent_size = 8,
                          .representation_hidden = {32},
                          .dynamics_hidden = {32},
                          .prediction_hidden = {32},
                          .value_support = support,
                          .reward_support = support,
                          .seed = 3});
      Learner learner(net, {});
      Rng eval_rng(999);
      std::vector<SamplePosition> positions;
      for (std::size_t t = 0; t < buffer.num_trajectories(); ++t)
        for (std::size_t s = 0; s < buffer.trajectory(t).steps(); ++s) positions.push_back({t, s});
      const Batch eval = buffer.make_batch(positions, eval_rng);
      before = unrolled_loss(net, eval, learner.options(), false);
      // The policy loss cannot go below the targets' entropy.
      double floor = 0.0;
      for (std::size_t k = 0; k < eval.target_policies.size(); ++k) {
        const Mat& pi = eval.target_policies[k];
        floor += (k == 0 ? 1.0 : 1.0 / 3.0) * -(pi.array() * pi.array().log()).sum() /
                 static_cast<double>(pi.cols());
      }
      BOOST_TEST_MESSAGE("policy loss floor (target entropy) " << floor);
      for (int i = 0; i < steps; ++i) {
        const LossParts p = learner.train_step(buffer.sample(32));
        BOOST_TEST_REQUIRE(p.applied);
      }
      after = unrolled_loss(net, eval, learner.options(), false);
      return net.all_parameters();
    };
    LossParts before;
    LossParts after;
    const Vec params = run(300, before, after);
    BOOST_TEST_MESSAGE("support " << support << ", 300 steps: total " << before.total << " -> "
                                  << after.total << " (policy " << before.policy << " -> "
                                  << after.policy << ", value " << before.value << " -> "
                                  << after.value << ", reward " << before.reward << " -> "
                                  << after.reward << ")");
    BOOST_TEST(after.total < 0.6 * before.total);
    BOOST_TEST(after.value < 0.5 * before.value);
    BOOST_TEST(after.reward < 0.5 * before.reward);
    // The same seeds give the same numbers.
    LossParts b2;
    LossParts a2;
    BOOST_TEST((run(300, b2, a2) - params).norm() == 0.0);
    BOOST_TEST(a2.total == after.total);
  }
}

BOOST_AUTO_TEST_CASE(sharded_step_equals_the_undivided_one) {
  // A batch of 7 with importance weights cut into 2, 3 or 7 shards (64 is
  // more than the batch: 7): the same loss parts, value errors and update up
  // to rounding; the thread count changes nothing, bit for bit.
  for (const int support : {0, 3}) {
    BOOST_TEST_CONTEXT("support " << support) {
      const double consistency = support == 0 ? 0.0 : 0.6;  // the term sharded too
      Batch batch = random_batch(3, 7, 3, 2, 43);
      batch.weights = Mat{{0.5, 1.0, 0.25, 1.0, 0.75, 0.125, 1.0}};
      const auto step = [&](int shards, int threads, LossParts& parts) {
        MuZeroNetworks net(tiny_network_options(support));
        TrainingOptions o;
        o.shards = shards;
        o.threads = threads;
        o.consistency_loss_weight = consistency;
        Learner learner(net, o);
        parts = learner.train_step(batch);
        BOOST_TEST_REQUIRE(parts.applied);
        parts = learner.train_step(batch);  // the second with the copies already made
        return net.all_parameters();
      };
      LossParts whole;
      const Vec reference = step(1, 1, whole);
      for (const int shards : {2, 3, 7, 64}) {
        BOOST_TEST_CONTEXT("shards " << shards) {
          LossParts one, two;
          const Vec p1 = step(shards, 1, one);
          const Vec p2 = step(shards, 2, two);
          BOOST_TEST((p1 - p2).cwiseAbs().maxCoeff() == 0.0);
          BOOST_TEST(one.total == two.total);
          BOOST_TEST(relative_error(p1, reference) < 1e-12);
          BOOST_TEST(std::fabs(one.total - whole.total) < 1e-12 * std::fabs(whole.total));
          BOOST_TEST(std::fabs(one.policy - whole.policy) < 1e-12);
          BOOST_TEST(std::fabs(one.value - whole.value) < 1e-12);
          BOOST_TEST(std::fabs(one.reward - whole.reward) < 1e-12);
          BOOST_TEST(std::fabs(one.consistency - whole.consistency) < 1e-12);
          BOOST_TEST(std::fabs(one.gradient_norm - whole.gradient_norm) <
                     1e-12 * whole.gradient_norm);
          BOOST_TEST(relative_error(one.value_errors, whole.value_errors) < 1e-12);
        }
      }
    }
  }
  MuZeroNetworks net(tiny_network_options(0));
  TrainingOptions o;
  o.shards = 0;
  BOOST_CHECK_EXCEPTION(Learner(net, o), Error, MessageHas{"shards = 0"});
  o.shards = 65;
  BOOST_CHECK_EXCEPTION(Learner(net, o), Error, MessageHas{"shards = 65"});
  o.shards = 2;
  o.threads = 0;
  BOOST_CHECK_EXCEPTION(Learner(net, o), Error, MessageHas{"threads = 0"});
}

BOOST_AUTO_TEST_CASE(non_finite_loss_skips_the_step) {
  MuZeroNetworks net(tiny_network_options(0));
  Learner learner(net, {});
  Batch batch = random_batch(2, 2, 3, 2, 8);
  batch.target_values(1, 0) = std::nan("");
  const Vec params = net.all_parameters();
  const LossParts p = learner.train_step(batch);
  BOOST_TEST(!p.applied);
  BOOST_TEST(learner.steps() == 0);
  BOOST_TEST((net.all_parameters() - params).norm() == 0.0);
}

BOOST_AUTO_TEST_SUITE_END()
