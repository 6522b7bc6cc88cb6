// Stochastic MuZero's networks (chance_outcomes > 0): the unrolled loss and
// its gradient through φ, ψ, g, f, h and the encoder against central
// differences of a loss written from the public forward passes (the
// straight-through code and the dynamics gradient scale as honest
// derivatives of frozen-point surrogates), the search's afterstate and
// outcome inferences equal to the training passes, one batched call over
// both kinds of leaf equal to single calls, a sharded step equal to the
// undivided one, training that reduces the loss, a trainer that resumes
// bit for bit from its checkpoint (version 5) and refuses another
// configuration's, and clear errors.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <vector>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/config.hpp>
#include <lookahead/rl/muzero/training.hpp>
#include <lookahead/rl/nn/losses.hpp>
#include <lookahead/rl/search/puct.hpp>

#include "muzero_test_support.hpp"
#include "trainer_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;

namespace {

constexpr int kOutcomes = 3;

MuZeroNetworksOptions stochastic_options(int support) {
  MuZeroNetworksOptions o = tiny_network_options(support, 29);
  o.chance_outcomes = kOutcomes;
  return o;
}

// [o_{t+k-1}; o_{t+k}] for k = 1..K side by side, as the encoder reads them.
Mat transitions(const Batch& batch) {
  const int k_steps = batch.unroll_steps();
  const Eigen::Index obs = batch.observations.rows();
  const Eigen::Index b = batch.batch_size();
  Mat around(2 * obs, k_steps * b);
  for (int k = 0; k < k_steps; ++k) {
    around.block(0, k * b, obs, b) =
        k == 0 ? batch.observations : batch.next_observations[static_cast<std::size_t>(k - 1)];
    around.block(obs, k * b, obs, b) = batch.next_observations[static_cast<std::size_t>(k)];
  }
  return around;
}

// What the loss freezes at the point it is evaluated at: the latents entering
// each step (for the dynamics gradient scale), the one-hot codes and the
// encoder's softmax (for the straight-through code c + p - sg(p)).
struct Frozen {
  std::vector<Mat> latents;
  Mat codes, probabilities;
};

// The objective from the public forward passes. With `frozen`, φ sees
// σ s + (1 - σ) frozen s and g the code c + p - p₀: equal in value to the
// loss at the frozen point, with true derivatives equal to the scaled and
// straight-through gradients the learner uses.
double reference_loss(MuZeroNetworks& net, const Batch& batch, const TrainingOptions& o,
                      const Frozen* frozen, double sigma, Frozen* record) {
  const int k_steps = batch.unroll_steps();
  const Eigen::Index b = batch.batch_size();
  const Mat p = nn::softmax(net.encoder_logits(transitions(batch)));
  Mat codes;
  if (frozen != nullptr) {
    codes = frozen->codes;
  } else {
    codes = Mat::Zero(kOutcomes, p.cols());
    const Eigen::VectorXi c = net.encode(transitions(batch));
    for (Eigen::Index j = 0; j < c.size(); ++j) codes(c(j), j) = 1.0;
  }
  if (record != nullptr) {
    record->codes = codes;
    record->probabilities = p;
  }
  Mat s = net.represent(batch.observations);
  double total = 0.0;
  const double wk = 1.0 / k_steps;
  for (int k = 0; k <= k_steps; ++k) {
    if (record != nullptr) record->latents.push_back(s);
    const double w = k == 0 ? 1.0 : wk;
    const auto pred = net.predict(s);
    total +=
        w *
        (o.policy_loss_weight *
             nn::softmax_cross_entropy(pred.policy_logits, batch.target_policies[std::size_t(k)]) +
         o.value_loss_weight *
             reference_head_loss(net, pred.value, batch.target_values.row(k).transpose(), true));
    if (k == k_steps) break;
    const Mat in =
        frozen != nullptr ? Mat(sigma * s + (1.0 - sigma) * frozen->latents[std::size_t(k)]) : s;
    const Mat as = net.afterstate(in, batch.actions.row(k).transpose());
    const auto ap = net.predict_afterstate(as);
    total += wk * o.value_loss_weight *
             reference_head_loss(net, ap.value, batch.target_values.row(k).transpose(), true);
    const Mat c = codes.middleCols(k * b, b);
    const Mat pk = p.middleCols(k * b, b);
    Mat masked = c;
    double commitment = 0.0;
    for (Eigen::Index j = 0; j < b; ++j) {
      masked.col(j) *= batch.next_mask(k, j);
      commitment += batch.next_mask(k, j) * (pk.col(j) - c.col(j)).squaredNorm();
    }
    total += wk * (o.chance_loss_weight * nn::softmax_cross_entropy(ap.chance_logits, masked) +
                   o.commitment_loss_weight * commitment / double(b));
    const Mat code_in =
        frozen != nullptr ? Mat(c + pk - frozen->probabilities.middleCols(k * b, b)) : c;
    const Mat out = net.dynamics_net().forward(net.chance_input(as, code_in));
    total += wk * o.reward_loss_weight *
             reference_head_loss(net, out.bottomRows(net.reward_outputs()),
                                 batch.target_rewards.row(k + 1).transpose(), false);
    s = min_max_scale(out.topRows(net.latent_size()));
  }
  return total;
}

Vec gradients(MuZeroNetworks& net) {
  Vec g(net.num_parameters());
  Eigen::Index at = 0;
  for (nn::Mlp* p : net.parts()) {
    g.segment(at, p->num_parameters()) = p->gradients();
    at += p->num_parameters();
  }
  return g;
}

TrainingOptions weights(double sigma) {
  TrainingOptions o;
  o.policy_loss_weight = 1.0;
  o.value_loss_weight = 0.7;
  o.reward_loss_weight = 1.3;
  o.chance_loss_weight = 0.9;
  o.commitment_loss_weight = 0.6;
  o.dynamics_gradient_scale = sigma;
  return o;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(muzero_stochastic)

BOOST_AUTO_TEST_CASE(unrolled_gradient_matches_central_differences) {
  for (const int support : {0, 3})
    for (const double sigma : {1.0, 0.5}) {
      BOOST_TEST_CONTEXT("support " << support << ", scale " << sigma) {
        MuZeroNetworks net(stochastic_options(support));
        Rng rng(23);
        net.set_all_parameters(net.all_parameters() +
                               0.3 * random_vector(net.num_parameters(), rng));
        const Batch batch = random_batch(3, 4, 3, 2, 61 + std::uint64_t(support));
        const TrainingOptions o = weights(sigma);
        Frozen frozen;
        const double reference = reference_loss(net, batch, o, nullptr, 1.0, &frozen);
        const LossParts parts = unrolled_loss(net, batch, o, true);
        BOOST_TEST(std::fabs(parts.total - reference) < 1e-12);
        BOOST_TEST(parts.afterstate_value > 0.0);
        BOOST_TEST(parts.chance > 0.0);
        BOOST_TEST(parts.commitment > 0.0);
        BOOST_TEST(
            std::fabs(parts.total -
                      (o.policy_loss_weight * parts.policy +
                       o.value_loss_weight * (parts.value + parts.afterstate_value) +
                       o.reward_loss_weight * parts.reward + o.chance_loss_weight * parts.chance +
                       o.commitment_loss_weight * parts.commitment)) < 1e-12);
        const Vec analytic = gradients(net);
        const auto f = [&] { return reference_loss(net, batch, o, &frozen, sigma, nullptr); };
        Vec numeric(net.num_parameters());
        Eigen::Index at = 0;
        for (nn::Mlp* mlp : net.parts()) {
          numeric.segment(at, mlp->num_parameters()) =
              numeric_gradient(f, mlp->parameters().data(), mlp->num_parameters());
          at += mlp->num_parameters();
        }
        const double error = relative_error(analytic, numeric);
        BOOST_TEST_MESSAGE("stochastic unrolled gradient, support "
                           << support << ", scale " << sigma << ": rel. error " << error << " over "
                           << net.num_parameters() << " parameters");
        BOOST_TEST(error < 1e-6);
        // Every network gets a gradient, the encoder's included.
        at = 0;
        for (nn::Mlp* mlp : net.parts()) {
          BOOST_TEST(analytic.segment(at, mlp->num_parameters()).norm() > 1e-8);
          at += mlp->num_parameters();
        }
      }
    }
}

BOOST_AUTO_TEST_CASE(search_inferences_equal_the_training_passes) {
  MuZeroNetworks net(stochastic_options(3));
  BOOST_TEST(net.num_chance_outcomes() == kOutcomes);
  const Vec obs = Vec::LinSpaced(3, -0.5, 0.7);
  net.begin_search();
  search::Inference root, after, next;
  net.initial_inference_from_observation(obs, root);
  BOOST_TEST(!root.chance);
  const Mat s = net.represent(obs);
  for (int a = 0; a < 2; ++a) {
    net.recurrent_inference(root.state, a, after);
    BOOST_TEST(after.chance);
    BOOST_TEST(after.reward == 0.0);
    BOOST_TEST_REQUIRE(after.prior.size() == std::size_t(kOutcomes));
    const Mat as = net.afterstate(s, Eigen::VectorXi::Constant(1, a));
    const auto ap = net.predict_afterstate(as);
    const Mat sigma = nn::softmax(ap.chance_logits);
    BOOST_TEST(after.value == net.decode_value(ap.value)(0), boost::test_tools::tolerance(1e-12));
    for (int c = 0; c < kOutcomes; ++c) {
      BOOST_TEST(after.prior[std::size_t(c)] == sigma(c, 0), boost::test_tools::tolerance(1e-12));
      net.recurrent_inference(after.state, c, next);
      BOOST_TEST(!next.chance);
      const auto d = net.chance_dynamics(as, Eigen::VectorXi::Constant(1, c));
      const auto p = net.predict(d.latent);
      const Mat prior = nn::softmax(p.policy_logits);
      BOOST_TEST(next.reward == net.decode_reward(d.reward)(0),
                 boost::test_tools::tolerance(1e-12));
      BOOST_TEST(next.value == net.decode_value(p.value)(0), boost::test_tools::tolerance(1e-12));
      BOOST_TEST(next.prior[0] == prior(0, 0), boost::test_tools::tolerance(1e-12));
    }
  }
  // One batched call over decision states and afterstates together answers
  // each leaf as a call of its own.
  net.begin_search();
  net.initial_inference_from_observation(obs, root);
  std::vector<search::Inference> kids(2);
  net.recurrent_inference(root.state, 0, kids[0]);
  net.recurrent_inference(root.state, 1, kids[1]);
  const std::vector<search::StateHandle> states{kids[0].state, root.state, kids[1].state};
  const std::vector<int> actions{2, 1, 0};
  std::vector<search::Inference> together(3);
  net.recurrent_inference_batch(states, actions, together);
  for (std::size_t i = 0; i < 3; ++i) {
    search::Inference alone;
    net.recurrent_inference(states[i], actions[i], alone);
    BOOST_TEST(together[i].chance == alone.chance);
    BOOST_TEST(together[i].reward == alone.reward, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(together[i].value == alone.value, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(together[i].prior == alone.prior, boost::test_tools::per_element());
  }
  BOOST_CHECK_EXCEPTION(net.recurrent_inference(kids[0].state, kOutcomes, next), Error,
                        MessageHas{"outcome 3 outside [0, 3)"});
  BOOST_CHECK_EXCEPTION(net.recurrent_inference(root.state, 2, next), Error,
                        MessageHas{"action 2 outside [0, 2)"});
  // pUCT plans over them (and checks every inference on the way).
  search::PuctOptions po;
  po.simulations = 30;
  search::Puct puct(po);
  const search::SearchResult r = puct.search_from_observation(net, obs);
  BOOST_TEST(r.visit_counts[0] + r.visit_counts[1] == 30);
  BOOST_TEST(r.max_depth >= 2);
}

BOOST_AUTO_TEST_CASE(sharded_step_equals_the_undivided_one) {
  Batch batch = random_batch(3, 7, 3, 2, 43);
  batch.weights = Mat{{0.5, 1.0, 0.25, 1.0, 0.75, 0.125, 1.0}};
  const auto step = [&](int shards, LossParts& parts) {
    MuZeroNetworks net(stochastic_options(3));
    TrainingOptions o;
    o.shards = shards;
    o.threads = 2;
    Learner learner(net, o);
    parts = learner.train_step(batch);
    BOOST_TEST_REQUIRE(parts.applied);
    parts = learner.train_step(batch);
    return net.all_parameters();
  };
  LossParts whole, split;
  const Vec reference = step(1, whole);
  const Vec sharded = step(3, split);
  BOOST_TEST(relative_error(sharded, reference) < 1e-12);
  BOOST_TEST(std::fabs(split.chance - whole.chance) < 1e-12);
  BOOST_TEST(std::fabs(split.commitment - whole.commitment) < 1e-12);
  BOOST_TEST(std::fabs(split.afterstate_value - whole.afterstate_value) < 1e-12);
  // Every observed transition's code counted once, whatever the shards.
  BOOST_TEST(whole.code_counts.sum() == batch.next_mask.sum());
  BOOST_TEST((split.code_counts - whole.code_counts).cwiseAbs().maxCoeff() == 0.0);
}

BOOST_AUTO_TEST_CASE(training_reduces_the_loss_and_the_state_round_trips) {
  MuZeroNetworks net(stochastic_options(0));
  const Batch batch = random_batch(2, 16, 3, 2, 71);
  TrainingOptions o;
  Learner learner(net, o);
  const double first = unrolled_loss(net, batch, o, false).total;
  for (int i = 0; i < 300; ++i) BOOST_TEST_REQUIRE(learner.train_step(batch).applied);
  const double last = unrolled_loss(net, batch, o, false).total;
  BOOST_TEST_MESSAGE("stochastic loss " << first << " -> " << last << " in 300 steps");
  BOOST_TEST(last < 0.6 * first);  // the random targets hold the floor near half
  const LearnerState state = learner.state();
  BOOST_TEST(state.chance.size() == 3u);
  // A copy continues exactly as the original.
  MuZeroNetworks copy = net;
  Learner resumed(copy, o);
  resumed.set_state(state);
  learner.train_step(batch);
  resumed.train_step(batch);
  BOOST_TEST((net.all_parameters() - copy.all_parameters()).cwiseAbs().maxCoeff() == 0.0);
  // A deterministic learner's state does not fit.
  LearnerState wrong = state;
  wrong.chance.clear();
  BOOST_CHECK_EXCEPTION(resumed.set_state(wrong), Error,
                        MessageHas{"0 optimiser states of the afterstate and encoder networks"});
}

BOOST_AUTO_TEST_CASE(bad_options_and_misuse_are_errors) {
  MuZeroNetworksOptions o = stochastic_options(0);
  o.chance_outcomes = kMaxChanceOutcomes + 1;
  BOOST_CHECK_EXCEPTION(MuZeroNetworks{o}, Error, MessageHas{"chance_outcomes = 65"});
  o.chance_outcomes = -1;
  BOOST_CHECK_EXCEPTION(MuZeroNetworks{o}, Error, MessageHas{"chance_outcomes = -1"});
  MuZeroNetworks stochastic(stochastic_options(0));
  BOOST_CHECK_EXCEPTION(stochastic.dynamics(Mat::Zero(4, 1), Eigen::VectorXi::Zero(1)), Error,
                        MessageHas{"afterstate() then chance_dynamics()"});
  o.chance_outcomes = 0;
  MuZeroNetworks plain(o);
  BOOST_TEST(plain.parts().size() == 3u);
  BOOST_TEST(stochastic.parts().size() == 6u);
  BOOST_CHECK_EXCEPTION(plain.encoder(), Error, MessageHas{"no encoder network"});
  BOOST_CHECK_EXCEPTION(plain.afterstate(Mat::Zero(4, 1), Eigen::VectorXi::Zero(1)), Error,
                        MessageHas{"no afterstate dynamics network"});
  Batch batch = random_batch(2, 3, 3, 2, 5);
  batch.next_observations.clear();
  BOOST_CHECK_EXCEPTION(unrolled_loss(stochastic, batch, TrainingOptions{}, false), Error,
                        MessageHas{"stochastic networks need the batch's 2 next observations"});
  TrainingOptions t;
  t.commitment_loss_weight = -1.0;
  BOOST_CHECK_EXCEPTION(Learner(stochastic, t), Error, MessageHas{"commitment_loss_weight = -1"});
  t.commitment_loss_weight = 0.25;
  t.chance_loss_weight = std::nan("");
  BOOST_CHECK_EXCEPTION(Learner(stochastic, t), Error, MessageHas{"chance_loss_weight = nan"});
}

BOOST_AUTO_TEST_CASE(a_stochastic_trainer_resumes_exactly_and_is_its_own_configuration) {
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.networks.chance_outcomes = 4;
  o.reanalyse_fraction = 0.5;
  o.target_network_interval = 7;  // the copy holds the afterstate networks too
  const fs::path dir = temp_dir("stochastic");
  check_exact_resume(*env, o, dir, [](const Trainer& whole, const Trainer&) {
    BOOST_TEST(whole.networks().stochastic());
    BOOST_TEST(whole.summary().training_steps > 0);
  });
  // Every field written is read back.
  const std::string bytes = read_text_file((dir / "checkpoint.bin").string());
  TrainerOptions same = o;
  same.checkpoint_dir = dir.string();
  {
    Trainer t(*env, same);
    t.load_checkpoint(dir.string());
    t.save_checkpoint(dir.string());
  }
  BOOST_TEST((read_text_file((dir / "checkpoint.bin").string()) == bytes));
  // A deterministic configuration, or another outcome count, is refused by name.
  TrainerOptions plain = o;
  plain.networks.chance_outcomes = 0;
  const std::string missing = load_error(*env, plain, dir);
  BOOST_TEST(missing.find("network.chance_outcomes") != std::string::npos, missing);
  TrainerOptions best = o;
  best.agent.root_value_best = true;
  const std::string root = load_error(*env, best, dir);
  BOOST_TEST(root.find("agent.root_value") != std::string::npos, root);
  TrainerOptions other = o;
  other.networks.chance_outcomes = 5;
  const std::string differs = load_error(*env, other, dir);
  BOOST_TEST(differs.find("'network.chance_outcomes' is 4 there and 5 here") != std::string::npos,
             differs);
  fs::remove_all(dir);

  // Diagnostics carry the outcome terms and how many codes the encoder uses.
  TrainerOptions diagnosed = o;
  diagnosed.max_env_steps = 150;
  diagnosed.diagnostics_interval = 5;
  Trainer d(*env, diagnosed);
  d.run();
  BOOST_REQUIRE(!d.diagnostics().empty());
  for (const DiagnosticsRow& r : d.diagnostics()) {
    BOOST_TEST(r.loss_chance > 0.0);
    BOOST_TEST(r.loss_afterstate_value > 0.0);
    BOOST_TEST(r.code_perplexity >= 1.0);
    BOOST_TEST(r.code_perplexity <= 4.0 + 1e-12);
  }

  // Only pUCT (and the policy head) act with a stochastic model.
  TrainerOptions gumbel = o;
  gumbel.agent.mode = ActingMode::Gumbel;
  const std::string refused = error_of([&] { Trainer t(*env, gumbel); });
  BOOST_TEST(refused.find("network.chance_outcomes = 4") != std::string::npos, refused);
  BOOST_TEST(refused.find("agent.search = 'gumbel'") != std::string::npos, refused);
  TrainerOptions policy = o;
  policy.agent.mode = ActingMode::Policy;
  BOOST_CHECK_NO_THROW(Trainer(*env, policy));

  // Configuration keys: read as given, refused out of range by name.
  const TrainerOptions read = parse_trainer_config(
      "[network]\nchance_outcomes = 3\n[train]\nchance_loss_weight = 0.5\n"
      "commitment_loss_weight = 2\n",
      "c.toml", "cartpole");
  BOOST_TEST(read.networks.chance_outcomes == 3);
  BOOST_TEST(read.training.chance_loss_weight == 0.5);
  BOOST_TEST(read.training.commitment_loss_weight == 2.0);
  BOOST_TEST(!read.agent.root_value_best);
  BOOST_TEST(parse_trainer_config("[agent]\nroot_value = \"best\"\n", "c.toml", "cartpole")
                 .agent.root_value_best);
  const std::string kind = error_of(
      [] { parse_trainer_config("[agent]\nroot_value = \"max\"\n", "c.toml", "cartpole"); });
  BOOST_TEST(kind.find("agent.root_value") != std::string::npos, kind);
  const std::string range = error_of(
      [] { parse_trainer_config("[network]\nchance_outcomes = 65\n", "c.toml", "cartpole"); });
  BOOST_TEST(range.find("network.chance_outcomes") != std::string::npos, range);
  const std::string weight = error_of(
      [] { parse_trainer_config("[train]\ncommitment_loss_weight = -1\n", "c.toml", "cartpole"); });
  BOOST_TEST(weight.find("train.commitment_loss_weight") != std::string::npos, weight);
}

BOOST_AUTO_TEST_SUITE_END()
