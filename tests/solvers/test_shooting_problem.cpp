// ShootingProblem and costs: rollouts, the adjoint gradient against finite
// differences, the quadratic cost's derivatives and angle wrapping; the
// solver registry.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/shooting_problem.hpp>
#include <lookahead/solvers/solver_registry.hpp>

#include "../test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;

namespace {

// Largest |adjoint - central difference| / max(1, |fd|) of the rollout cost's gradient.
double gradient_error(const ShootingProblem& p, const Vec& x0, const std::vector<Vec>& u) {
  std::vector<Vec> grad;
  p.cost_gradient(x0, u, grad);
  Trajectory t;
  double worst = 0.0;
  for (int k = 0; k < p.horizon(); ++k)
    for (int i = 0; i < p.nu(); ++i) {
      std::vector<Vec> up = u, um = u;
      const double h = 1e-6 * (1.0 + std::abs(u[k](i)));
      up[k](i) += h;
      um[k](i) -= h;
      const double fd = (p.rollout(x0, up, t) - p.rollout(x0, um, t)) / (2 * h);
      worst = std::max(worst, std::abs(grad[k](i) - fd) / std::max(1.0, std::abs(fd)));
    }
  return worst;
}

std::shared_ptr<const QuadraticCost> swingup() {
  return std::make_shared<QuadraticCost>(pendulum_swingup_cost());
}

}  // namespace

BOOST_AUTO_TEST_SUITE(shooting_problem)

BOOST_AUTO_TEST_CASE(pendulum_cost_is_minus_gym_reward) {
  // Summed over a Pendulum-v1 episode, the stage cost equals minus the reward.
  const ShootingProblem p(std::make_shared<GymPendulumDynamics>(), swingup(), nullptr, 200,
                          Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
  std::vector<Vec> u;
  for (int k = 0; k < 200; ++k) u.push_back(Vec::Constant(1, 2.0 * std::sin(0.3 * k)));
  Trajectory t;
  const double cost = p.rollout(Vec{{std::numbers::pi, 0.0}}, u, t);
  PendulumEnv env;
  env.reset(0);
  env.set_state(Vec{{std::numbers::pi, 0.0}});
  double reward = 0.0;
  for (const Vec& uk : u) reward += env.step(uk).reward;
  BOOST_TEST(cost == -reward, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(t.x.back()(0) == env.state()(0));
  BOOST_TEST(p.cost(t) == cost);
}

BOOST_AUTO_TEST_CASE(adjoint_gradient_matches_finite_differences) {
  const Vec box = Vec::Constant(1, 2.0);
  std::vector<Vec> u;
  for (int k = 0; k < 25; ++k) u.push_back(Vec::Constant(1, 1.5 * std::sin(0.4 * k)));
  // Gym pendulum with a terminal cost.
  const ShootingProblem pend(std::make_shared<GymPendulumDynamics>(), swingup(), swingup(), 25,
                             -box, box);
  BOOST_TEST(gradient_error(pend, Vec{{2.5, 0.3}}, u) < 1e-6);
  // CVODE-integrated pendulum: Jacobians from sensitivities.
  const auto ode = std::make_shared<CvodeDynamics>(std::make_shared<GymPendulumOde>(), 0.05,
                                                   CvodeOptions{.rtol = 1e-12, .atol = 1e-12});
  const ShootingProblem cv(ode, swingup(), swingup(), 25, -box, box);
  BOOST_TEST(gradient_error(cv, Vec{{2.5, 0.3}}, u) < 1e-5);
  // CartPole with a quadratic cost around the upright centre.
  Mat Q = Mat::Identity(4, 4);
  const auto cp_cost = std::make_shared<QuadraticCost>(Vec::Zero(4), Q, Mat::Constant(1, 1, 0.01));
  const ShootingProblem cart(std::make_shared<CartPoleDynamics>(), cp_cost, cp_cost, 25);
  std::vector<Vec> f;
  for (int k = 0; k < 25; ++k) f.push_back(Vec::Constant(1, 5.0 * std::cos(0.3 * k)));
  BOOST_TEST(gradient_error(cart, Vec{{0.1, 0.0, 0.1, -0.2}}, f) < 1e-6);
}

BOOST_AUTO_TEST_CASE(quadratic_cost_derivatives_and_wrapping) {
  const QuadraticCost c = pendulum_swingup_cost();
  // 2 pi from upright costs what upright costs.
  BOOST_TEST(c.value(0, Vec{{2 * std::numbers::pi, 0.0}}, Vec::Zero(1)) ==
                 c.value(0, Vec{{0.0, 0.0}}, Vec::Zero(1)),
             boost::test_tools::tolerance(1e-20));
  BOOST_TEST(c.value(0, Vec{{0.5, 1.0}}, Vec::Constant(1, 2.0)) == 0.25 + 0.1 + 0.004,
             boost::test_tools::tolerance(1e-14));
  // Analytic derivatives against the finite-difference defaults of the base class.
  struct Numeric final : StageCost {
    const QuadraticCost& q;
    explicit Numeric(const QuadraticCost& q) : q(q) {}
    double value(int k, const Vec& x, const Vec& u) const override { return q.value(k, x, u); }
  } numeric(c);
  for (const Vec& x : {Vec{{0.3, -1.0}}, Vec{{7.0, 2.0}}, Vec{{-2.5, 0.1}}}) {
    StageDerivatives a, n;
    c.derivatives(0, x, Vec::Constant(1, 0.7), a);
    numeric.derivatives(0, x, Vec::Constant(1, 0.7), n);
    BOOST_TEST((a.lx - n.lx).norm() < 1e-7);
    BOOST_TEST((a.lu - n.lu).norm() < 1e-7);
    BOOST_TEST((a.lxx - n.lxx).norm() < 1e-4);
    BOOST_TEST((a.luu - n.luu).norm() < 1e-4);
    BOOST_TEST((a.lux - n.lux).norm() < 1e-4);
  }
}

BOOST_AUTO_TEST_CASE(bad_input_is_a_clear_error) {
  const auto f = std::make_shared<GymPendulumDynamics>();
  BOOST_TEST(error_of([&] { ShootingProblem(f, swingup(), nullptr, 0); }).find("horizon = 0") !=
             std::string::npos);
  BOOST_TEST(error_of([&] {
               ShootingProblem(f, swingup(), nullptr, 5, Vec::Constant(1, 1.0),
                               Vec::Constant(1, -1.0));
             }).find("u_min[0] = 1") != std::string::npos);
  BOOST_TEST(error_of([&] { ShootingProblem(f, nullptr, nullptr, 5); }).find("stage cost") !=
             std::string::npos);
  const ShootingProblem p(f, swingup(), nullptr, 5);
  Trajectory t;
  BOOST_TEST(error_of([&] {
               p.rollout(Vec::Zero(2), std::vector<Vec>(4, Vec::Zero(1)), t);
             }).find("4 controls, the horizon is 5") != std::string::npos);
  BOOST_TEST(error_of([&] {
               QuadraticCost(Vec::Zero(2), Mat::Identity(3, 3), Mat::Identity(1, 1));
             }).find("Q is 3x3") != std::string::npos);
  BOOST_TEST(error_of([&] {
               QuadraticCost(Vec::Zero(2), Mat::Identity(2, 2), Mat::Identity(1, 1), {2});
             }).find("angle dimension 2") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(solver_names_lists_every_solver_make_solver_takes) {
  for (std::string name : solver_names()) {
    if (name == "nlopt:<ALGORITHM>") name = "nlopt:LN_BOBYQA";
    SolverSpec spec;
    spec.name = name;
    BOOST_TEST(make_solver(spec) != nullptr, name);
  }
  SolverSpec bad;
  bad.name = "newton";
  const std::string e = error_of([&] { make_solver(bad); });
  BOOST_TEST(contains(e, "unknown solver 'newton'"), e);
  for (const char* name : {"ceres", "ceres-ms", "nlopt:<ALGORITHM>"})
    BOOST_TEST(contains(e, name), e);
}

BOOST_AUTO_TEST_CASE(every_solver_refuses_the_same_bad_inputs) {
  const Vec box = Vec::Constant(1, 2.0);
  const ShootingProblem p(std::make_shared<GymPendulumDynamics>(), swingup(), nullptr, 5, -box,
                          box);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Trajectory warm;
  warm.u.assign(5, Vec::Constant(1, 0.5));
  warm.x.assign(6, Vec::Zero(2));
  for (std::string name : solver_names()) {
    if (name == "nlopt:<ALGORITHM>") name = "nlopt:LN_BOBYQA";
    SolverSpec spec;
    spec.name = name;
    const auto solver = make_solver(spec);
    BOOST_TEST(contains(error_of([&] { solver->solve(p, Vec::Zero(3), nullptr); }),
                        ": x0 has 3 entries, nx = 2"),
               name);
    BOOST_TEST(contains(error_of([&] {
                          solver->solve(p, Vec{{nan, 0.0}}, nullptr);
                        }),
                        ": x0 is not finite"),
               name);
    Trajectory short_warm = warm;
    short_warm.u.pop_back();
    BOOST_TEST(contains(error_of([&] { solver->solve(p, Vec::Zero(2), &short_warm); }),
                        ": warm start has 4 controls, the horizon is 5"),
               name);
    Trajectory bad_warm = warm;
    bad_warm.u[2](0) = nan;
    BOOST_TEST(contains(error_of([&] { solver->solve(p, Vec::Zero(2), &bad_warm); }),
                        ": a warm-start control is not finite"),
               name);
  }
  // The controls a solve starts from: the warm start's clamped into the box, or zeros.
  warm.u[0](0) = 7.0;
  const std::vector<Vec> u = p.start_controls(Vec::Zero(2), &warm, "test");
  BOOST_TEST(u[0](0) == 2.0);
  BOOST_TEST(u[1](0) == 0.5);
  BOOST_TEST(p.start_controls(Vec::Zero(2), nullptr, "test")[4](0) == 0.0);
}

BOOST_AUTO_TEST_SUITE_END()
