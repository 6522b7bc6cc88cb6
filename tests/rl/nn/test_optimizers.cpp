// Optimisers, clipping and schedules: hand-computed steps, a convex
// quadratic, and a small MLP regression fitted with Adam.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <numbers>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/losses.hpp>
#include <lookahead/rl/nn/mlp.hpp>
#include <lookahead/rl/nn/optimizers.hpp>

#include "nn_test_support.hpp"

using namespace lookahead;
using namespace lookahead::nn;
using namespace lookahead::nn::test;

namespace {

// f(p) = 0.5 sum a_i (p_i - c_i)^2 with curvatures spread over 3 decades.
struct Quadratic {
  Vec a{{1.0, 10.0, 100.0, 1000.0, 0.5}};
  Vec c{{1.0, -2.0, 0.5, 3.0, -1.0}};
  double value(const Vec& p) const { return 0.5 * (a.array() * (p - c).array().square()).sum(); }
  Vec gradient(const Vec& p) const { return (a.array() * (p - c).array()).matrix(); }
};

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_nn_optimizers)

BOOST_AUTO_TEST_CASE(adam_first_step_is_bias_corrected) {
  // After bias correction the first step is lr * g / (|g| + eps): lr * sign(g).
  Adam adam(3, {.learning_rate = 0.1});
  Vec p = Vec::Zero(3);
  const Vec g{{2.0, -0.001, 50.0}};
  adam.step(p, g);
  BOOST_TEST(std::fabs(p(0) + 0.1) < 1e-8);
  BOOST_TEST(std::fabs(p(1) - 0.1) < 1e-5);
  BOOST_TEST(std::fabs(p(2) + 0.1) < 1e-8);
  BOOST_TEST(adam.steps() == 1);
}

BOOST_AUTO_TEST_CASE(adamw_decay_is_decoupled) {
  // With a zero gradient only the decoupled decay acts: p *= 1 - lr * wd.
  Adam adam(2, {.learning_rate = 0.1, .weight_decay = 0.5});
  Vec p{{1.0, -2.0}};
  for (int i = 0; i < 3; ++i) adam.step(p, Vec::Zero(2));
  const double f = std::pow(1.0 - 0.05, 3);
  BOOST_TEST(std::fabs(p(0) - f) < 1e-15);
  BOOST_TEST(std::fabs(p(1) + 2.0 * f) < 1e-15);
}

BOOST_AUTO_TEST_CASE(adam_minimises_quadratic) {
  const Quadratic q;
  Vec p = Vec::Zero(5);
  Adam adam(5, {.learning_rate = 0.1});
  const LrSchedule schedule{.kind = LrSchedule::Kind::Cosine,
                            .base_rate = 0.1,
                            .warmup_steps = 10,
                            .decay_steps = 2000,
                            .min_rate = 1e-5};
  for (int t = 0; t < 2010; ++t) {
    adam.set_learning_rate(schedule.rate(t));
    adam.step(p, q.gradient(p));
  }
  BOOST_TEST_MESSAGE("Adam quadratic: f = " << q.value(p) << ", |p - c| = " << (p - q.c).norm());
  BOOST_TEST(q.value(p) < 1e-8);
  BOOST_TEST((p - q.c).norm() < 1e-4);
}

BOOST_AUTO_TEST_CASE(adam_state_round_trips) {
  // A second optimiser restored from the first's state takes the same steps, bit for bit.
  const Quadratic q;
  const AdamOptions o{.learning_rate = 0.05, .weight_decay = 0.01};
  Adam a(5, o);
  Vec p = Vec::Zero(5);
  for (int t = 0; t < 7; ++t) a.step(p, q.gradient(p));
  const AdamState s = a.state();
  BOOST_TEST(s.t == 7);
  BOOST_TEST(std::fabs(s.beta1_power - std::pow(0.9, 7)) < 1e-15);
  BOOST_TEST(std::fabs(s.beta2_power - std::pow(0.999, 7)) < 1e-15);
  Adam b(5, o);
  b.set_state(s);
  BOOST_TEST(b.steps() == 7);
  Vec pa = p;
  Vec pb = p;
  for (int t = 0; t < 5; ++t) {
    a.step(pa, q.gradient(pa));
    b.step(pb, q.gradient(pb));
  }
  BOOST_TEST((pa - pb).cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST((a.state().m - b.state().m).cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST((a.state().v - b.state().v).cwiseAbs().maxCoeff() == 0.0);
  // A fresh optimiser differs (the state matters).
  Adam fresh(5, o);
  Vec pf = p;
  fresh.step(pf, q.gradient(pf));
  Vec pc = p;
  Adam c(5, o);
  c.set_state(s);
  c.step(pc, q.gradient(pc));
  BOOST_TEST((pf - pc).norm() > 1e-6);

  // Bad states are named and leave the optimiser unchanged.
  const auto message = [&](AdamState bad) {
    try {
      b.set_state(bad);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  AdamState bad = s;
  bad.m.resize(2);
  BOOST_TEST(message(bad).find("m has 2 entries, the optimiser has 5") != std::string::npos);
  bad = s;
  bad.v.resize(6);
  BOOST_TEST(message(bad).find("v has 6 entries") != std::string::npos);
  bad = s;
  bad.t = -1;
  BOOST_TEST(message(bad).find("t = -1") != std::string::npos);
  bad = s;
  bad.beta2_power = 1.5;
  BOOST_TEST(message(bad).find("beta2_power = 1.5") != std::string::npos);
  bad = s;
  bad.v(0) = std::nan("");
  BOOST_TEST(message(bad).find("v is not finite") != std::string::npos);
  BOOST_TEST(b.steps() == 12);
}

BOOST_AUTO_TEST_CASE(sgd_steps_and_quadratic) {
  // Two steps by hand: v1 = g1, p1 = -lr g1; v2 = mu g1 + g2.
  Sgd sgd(1, {.learning_rate = 0.1, .momentum = 0.5});
  Vec p = Vec::Zero(1);
  sgd.step(p, Vec::Constant(1, 2.0));
  BOOST_TEST(std::fabs(p(0) + 0.2) < 1e-15);
  sgd.step(p, Vec::Constant(1, 1.0));
  BOOST_TEST(std::fabs(p(0) - (-0.2 - 0.1 * (0.5 * 2.0 + 1.0))) < 1e-15);
  // Heavy-ball momentum on the quadratic (step below 2(1+mu)/a_max).
  const Quadratic q;
  for (const bool nesterov : {false, true}) {
    Vec x = Vec::Zero(5);
    Sgd opt(5, {.learning_rate = 1e-3, .momentum = 0.9, .nesterov = nesterov});
    for (int t = 0; t < 3000; ++t) opt.step(x, q.gradient(x));
    BOOST_TEST_MESSAGE("SGD quadratic (nesterov " << nesterov << "): f = " << q.value(x));
    BOOST_TEST(q.value(x) < 1e-8);
  }
}

BOOST_AUTO_TEST_CASE(adam_fits_sine) {
  // 1-32-32-1 tanh network, 64 points on [-pi, pi], full batch, seed 2024.
  constexpr int kSteps = 1500;
  constexpr int kPoints = 64;
  Mat x(1, kPoints), y(1, kPoints);
  for (int i = 0; i < kPoints; ++i) {
    x(0, i) = -std::numbers::pi + 2.0 * std::numbers::pi * i / (kPoints - 1);
    y(0, i) = std::sin(x(0, i));
  }
  Mlp mlp(make_mlp_spec({1, 32, 32, 1}, "tanh"), 2024);
  Adam adam(mlp.num_parameters(), {.learning_rate = 1e-2});
  const LrSchedule schedule{.kind = LrSchedule::Kind::Cosine,
                            .base_rate = 1e-2,
                            .warmup_steps = 20,
                            .decay_steps = kSteps,
                            .min_rate = 1e-4};
  Mat grad;
  double loss = 0.0;
  for (int t = 0; t < kSteps; ++t) {
    mlp.zero_grad();
    loss = mse(mlp.forward(x), y, &grad);
    mlp.backward(grad);
    clip_grad_norm(mlp.gradients(), 10.0);
    adam.set_learning_rate(schedule.rate(t));
    adam.step(mlp.parameters(), mlp.gradients());
  }
  const double final_loss = mse(mlp.forward(x), y);
  BOOST_TEST_MESSAGE("sin regression: MSE " << final_loss << " after " << kSteps
                                            << " Adam steps (last training loss " << loss << ")");
  BOOST_TEST(final_loss < 1e-3);
}

BOOST_AUTO_TEST_CASE(clipping) {
  Vec g{{3.0, 4.0}};
  BOOST_TEST(clip_grad_norm(g, 1.0) == 5.0);
  BOOST_TEST(std::fabs(g.norm() - 1.0) < 1e-15);
  BOOST_TEST(std::fabs(g(0) - 0.6) < 1e-15);
  Vec small{{0.3, 0.4}};
  BOOST_TEST(clip_grad_norm(small, 1.0) == 0.5);
  BOOST_TEST(small(1) == 0.4);
  Vec bad{{1.0, std::nan("")}};
  BOOST_TEST(std::isnan(clip_grad_norm(bad, 1.0)));
  BOOST_TEST(bad(0) == 1.0);
  BOOST_CHECK_EXCEPTION(clip_grad_norm(g, 0.0), Error, MessageHas{"max_norm = 0"});
}

BOOST_AUTO_TEST_CASE(schedules) {
  const LrSchedule constant{.base_rate = 0.5};
  BOOST_TEST(constant.rate(0) == 0.5);
  BOOST_TEST(constant.rate(100000) == 0.5);
  const LrSchedule warm{.base_rate = 1.0, .warmup_steps = 4};
  BOOST_TEST(warm.rate(0) == 0.2);
  BOOST_TEST(warm.rate(3) == 0.8);
  BOOST_TEST(warm.rate(4) == 1.0);
  const LrSchedule step{
      .kind = LrSchedule::Kind::Step, .base_rate = 1.0, .step_size = 10, .gamma = 0.5};
  BOOST_TEST(step.rate(9) == 1.0);
  BOOST_TEST(step.rate(10) == 0.5);
  BOOST_TEST(step.rate(25) == 0.25);
  const LrSchedule cosine{
      .kind = LrSchedule::Kind::Cosine, .base_rate = 1.0, .decay_steps = 100, .min_rate = 0.1};
  BOOST_TEST(cosine.rate(0) == 1.0);
  BOOST_TEST(std::fabs(cosine.rate(50) - 0.55) < 1e-15);
  BOOST_TEST(std::fabs(cosine.rate(100) - 0.1) < 1e-15);
  BOOST_TEST(std::fabs(cosine.rate(1000) - 0.1) < 1e-15);
  BOOST_CHECK_EXCEPTION(constant.rate(-1), Error, MessageHas{"step -1"});
}

BOOST_AUTO_TEST_CASE(bad_options) {
  BOOST_CHECK_EXCEPTION((AdamOptions{.learning_rate = -1.0}.validate()), Error,
                        MessageHas{"learning_rate = -1"});
  BOOST_CHECK_EXCEPTION((AdamOptions{.beta1 = 1.0}.validate()), Error, MessageHas{"beta1 = 1"});
  BOOST_CHECK_EXCEPTION((AdamOptions{.beta2 = -0.5}.validate()), Error, MessageHas{"beta2 = -0.5"});
  BOOST_CHECK_EXCEPTION((AdamOptions{.epsilon = 0.0}.validate()), Error, MessageHas{"epsilon = 0"});
  BOOST_CHECK_EXCEPTION((AdamOptions{.weight_decay = -0.1}.validate()), Error,
                        MessageHas{"weight_decay = -0.1"});
  BOOST_CHECK_EXCEPTION(Adam(3, {.learning_rate = std::nan("")}), Error,
                        MessageHas{"learning_rate = nan"});
  BOOST_CHECK_EXCEPTION((SgdOptions{.momentum = 1.5}.validate()), Error,
                        MessageHas{"momentum = 1.5"});
  BOOST_CHECK_EXCEPTION((SgdOptions{.weight_decay = -1.0}.validate()), Error,
                        MessageHas{"weight_decay = -1"});
  BOOST_CHECK_EXCEPTION((LrSchedule{.base_rate = 0.0}.validate()), Error,
                        MessageHas{"base_rate = 0"});
  BOOST_CHECK_EXCEPTION((LrSchedule{.warmup_steps = -3}.validate()), Error,
                        MessageHas{"warmup_steps = -3"});
  BOOST_CHECK_EXCEPTION((LrSchedule{.kind = LrSchedule::Kind::Step, .step_size = 0}.validate()),
                        Error, MessageHas{"step_size = 0"});
  BOOST_CHECK_EXCEPTION((LrSchedule{.kind = LrSchedule::Kind::Step, .gamma = 2.0}.validate()),
                        Error, MessageHas{"gamma = 2"});
  BOOST_CHECK_EXCEPTION((LrSchedule{.kind = LrSchedule::Kind::Cosine, .decay_steps = 0}.validate()),
                        Error, MessageHas{"decay_steps = 0"});
  BOOST_CHECK_EXCEPTION(
      (LrSchedule{.kind = LrSchedule::Kind::Cosine, .base_rate = 0.1, .min_rate = 0.2}.validate()),
      Error, MessageHas{"min_rate = 0.2"});
  Adam adam(3);
  Vec p = Vec::Zero(4);
  BOOST_CHECK_EXCEPTION(adam.step(p, Vec::Zero(4)), Error, MessageHas{"optimiser of 3"});
  BOOST_CHECK_EXCEPTION(adam.set_learning_rate(-2.0), Error, MessageHas{"learning_rate = -2"});
}

BOOST_AUTO_TEST_SUITE_END()
