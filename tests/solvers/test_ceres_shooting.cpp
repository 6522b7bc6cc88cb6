// Ceres single and multiple shooting against exact solutions: the Riccati
// optimum of an unconstrained linear-quadratic problem, BoxIlqr on a bounded
// one and on the Pendulum-v1 swing-up, and Ceres' own gradient checker on the
// analytic Jacobians (including one that must fail).
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/linear_dynamics.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/ceres_shooting.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/lqr.hpp>

using namespace lookahead;

namespace {

struct DoubleIntegrator {
  Mat A = (Mat(2, 2) << 1.0, 0.1, 0.0, 1.0).finished();
  Mat B = (Mat(2, 1) << 0.005, 0.1).finished();
  Mat Q = (Mat(2, 2) << 1.0, 0.0, 0.0, 0.1).finished();
  Mat R = Mat::Constant(1, 1, 0.01);
  std::shared_ptr<const LinearDynamics> f = std::make_shared<LinearDynamics>(A, B);
  std::shared_ptr<const QuadraticCost> cost = std::make_shared<QuadraticCost>(Vec::Zero(2), Q, R);
};

// The number after "max defect " in a multiple-shooting message.
double max_defect(const std::string& message) {
  const std::string key = "max defect ";
  const auto at = message.find(key);
  BOOST_REQUIRE_MESSAGE(at != std::string::npos, message);
  return std::stod(message.substr(at + key.size()));
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

SolveResult timed_solve(TrajectorySolver& s, const ShootingProblem& p, const Vec& x0,
                        const Trajectory* warm, double& seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  SolveResult r = s.solve(p, x0, warm);
  seconds = seconds_since(t0);
  return r;
}

// The energy-pumping swing-up of test_box_ilqr.cpp: pump energy towards the
// upright level, switch to a PD law near the top.
Trajectory energy_pumping(const DiscreteDynamics& f, const Vec& x0, int N) {
  Trajectory init;
  Vec x = x0;
  init.x.push_back(x);
  for (int k = 0; k < N; ++k) {
    const double th = angle_normalize(x(0)), w = x(1);
    const double energy = w * w / 6.0 + 5.0 * std::cos(th);  // m = l = 1, g = 10
    double u = std::abs(th) < 0.6 ? -(12.0 * th + 2.5 * w)
                                  : (std::abs(w) < 1e-6 ? 2.0 : 4.0 * (5.0 - energy) * w);
    u = std::clamp(u, -2.0, 2.0);
    init.u.push_back(Vec::Constant(1, u));
    x = f.step(x, init.u.back());
    init.x.push_back(x);
  }
  return init;
}

// Linear dynamics whose Fu is deliberately 10% off: the gradient checker must catch it.
class WrongJacobianDynamics final : public DiscreteDynamics {
 public:
  explicit WrongJacobianDynamics(const LinearDynamics& f) : f_(f) {}
  int nx() const override { return f_.nx(); }
  int nu() const override { return f_.nu(); }
  Vec step(const Vec& x, const Vec& u) const override { return f_.step(x, u); }
  void jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const override {
    f_.jacobians(x, u, Fx, Fu);
    Fu *= 1.1;
  }
  std::string name() const override { return "wrong-jacobian"; }

 private:
  LinearDynamics f_;
};

// A smooth cost that is not a QuadraticCost.
class QuarticCost final : public StageCost, public TerminalCost {
 public:
  double value(int, const Vec& x, const Vec& u) const override {
    return x.squaredNorm() * x.squaredNorm() + u.squaredNorm();
  }
  double value(const Vec& x) const override { return x.squaredNorm(); }
};

}  // namespace

BOOST_AUTO_TEST_SUITE(ceres_shooting)

BOOST_AUTO_TEST_CASE(unconstrained_lq_reaches_the_riccati_optimum) {
  const DoubleIntegrator di;
  const int N = 30;
  const Vec x0{{1.0, -0.5}};
  const ShootingProblem p(di.f, di.cost, di.cost, N);
  const LqrSolution exact = solve_lqr(di.A, di.B, di.Q, di.R, di.Q, N, x0);

  double t_single = 0.0, t_multiple = 0.0;
  CeresSingleShooting single;
  const SolveResult s = timed_solve(single, p, x0, nullptr, t_single);
  BOOST_TEST_MESSAGE("single shooting: " << s.cost << " vs J* " << exact.cost << " (rel "
                                         << (s.cost - exact.cost) / exact.cost << "), "
                                         << s.iterations << " iterations, " << t_single << " s");
  BOOST_TEST(s.converged(), s.message);
  BOOST_TEST(std::abs(s.cost - exact.cost) <= 1e-8 * exact.cost);
  for (int k = 0; k < N; ++k) BOOST_TEST((s.trajectory.u[k] - exact.trajectory.u[k]).norm() < 1e-6);
  // The log is Ceres' 1/2 |r|^2 doubled: for a QuadraticCost exactly the problem's cost.
  BOOST_REQUIRE(!s.log.empty());
  BOOST_TEST(std::abs(s.log.back().cost - s.cost) <= 1e-10 * s.cost);
  BOOST_TEST(s.iterations + 1 == static_cast<int>(s.log.size()));
  BOOST_TEST(single.name() == "ceres_single_shooting");

  CeresMultipleShooting multiple;
  const SolveResult m = timed_solve(multiple, p, x0, nullptr, t_multiple);
  const double defect = max_defect(m.message);
  BOOST_TEST_MESSAGE("multiple shooting: " << m.cost << " vs J* " << exact.cost << " (rel "
                                           << (m.cost - exact.cost) / exact.cost << "), max defect "
                                           << defect << ", " << m.iterations << " iterations, "
                                           << t_multiple << " s");
  BOOST_TEST(m.converged(), m.message);
  BOOST_TEST(m.cost >= exact.cost * (1.0 - 1e-12));  // re-simulated, so never below the optimum
  BOOST_TEST(std::abs(m.cost - exact.cost) <= 1e-4 * exact.cost);
  BOOST_TEST(defect < 1e-3);
  BOOST_TEST(defect > 0.0);  // a penalty method leaves a defect; the message must not hide it
  BOOST_TEST(multiple.name() == "ceres_multiple_shooting");
  // A larger weight shrinks the defect (like 1 / weight) and the cost gap.
  CeresShootingOptions heavy;
  heavy.defect_weight = 1e7;
  const SolveResult mh = CeresMultipleShooting(heavy).solve(p, x0, nullptr);
  BOOST_TEST_MESSAGE("multiple shooting, weight 1e7: rel " << (mh.cost - exact.cost) / exact.cost
                                                           << ", " << mh.message);
  BOOST_TEST(max_defect(mh.message) < 0.01 * defect);
  BOOST_TEST(std::abs(mh.cost - exact.cost) <= std::abs(m.cost - exact.cost) + 1e-12);
}

BOOST_AUTO_TEST_CASE(goal_reference_control_and_singular_weights) {
  // Nonzero goal and u_ref, a rank-one Q and a terminal Qf with a zero entry:
  // the square-root factorisation must reproduce the cost exactly. For LQ the
  // first BoxIlqr step is the exact optimum.
  const DoubleIntegrator di;
  const int N = 20;
  const Vec x0{{0.5, 0.2}};
  const Mat Q = (Mat(2, 2) << 1.0, 1.0, 1.0, 1.0).finished();
  const auto stage = std::make_shared<QuadraticCost>(Vec{{1.0, 0.0}}, Q, di.R, std::vector<int>{},
                                                     Vec::Constant(1, 0.3));
  const Mat Qf = (Mat(2, 2) << 10.0, 0.0, 0.0, 0.0).finished();
  const auto terminal = std::make_shared<QuadraticCost>(Vec{{1.0, 0.0}}, Qf, di.R);
  const ShootingProblem p(di.f, stage, terminal, N);
  BoxIlqr ilqr;
  const SolveResult ref = ilqr.solve(p, x0, nullptr);
  BOOST_REQUIRE(ref.converged());
  CeresSingleShooting single;
  const SolveResult s = single.solve(p, x0, nullptr);
  BOOST_TEST_MESSAGE("singular weights: single " << s.cost << ", iLQR " << ref.cost);
  BOOST_TEST(s.converged(), s.message);
  BOOST_TEST(std::abs(s.cost - ref.cost) <= 1e-8 * ref.cost);
  BOOST_TEST(std::abs(s.log.back().cost - s.cost) <= 1e-10 * s.cost);
  CeresMultipleShooting multiple;
  const SolveResult m = multiple.solve(p, x0, nullptr);
  BOOST_TEST_MESSAGE("singular weights: multiple " << m.cost << ", " << m.message);
  BOOST_TEST(std::abs(m.cost - ref.cost) <= 1e-4 * ref.cost);
}

BOOST_AUTO_TEST_CASE(bounded_lq_matches_box_ilqr) {
  const DoubleIntegrator di;
  const int N = 25;
  const Vec x0{{1.0, 0.0}};
  const double bound = 0.8;
  const ShootingProblem p(di.f, di.cost, di.cost, N, Vec::Constant(1, -bound),
                          Vec::Constant(1, bound));
  BoxIlqr ilqr;
  const SolveResult ref = ilqr.solve(p, x0, nullptr);
  BOOST_REQUIRE(ref.converged());
  int active = 0;
  for (int k = 0; k < N; ++k) active += std::abs(ref.trajectory.u[k](0)) >= bound - 1e-9 ? 1 : 0;
  BOOST_TEST(active >= 3);  // the bound matters

  double t_single = 0.0, t_multiple = 0.0;
  CeresSingleShooting single;
  const SolveResult s = timed_solve(single, p, x0, nullptr, t_single);
  double du_single = 0.0;
  for (int k = 0; k < N; ++k) {
    du_single = std::max(du_single, std::abs(s.trajectory.u[k](0) - ref.trajectory.u[k](0)));
    BOOST_TEST(std::abs(s.trajectory.u[k](0)) <= bound);
  }
  BOOST_TEST_MESSAGE("bounded single: " << s.cost << " vs iLQR " << ref.cost << ", max |du| "
                                        << du_single << ", " << active << " active, "
                                        << s.iterations << " iterations, " << t_single << " s");
  BOOST_TEST(s.converged(), s.message);
  BOOST_TEST(du_single < 1e-5);
  BOOST_TEST(s.cost <= ref.cost * (1.0 + 1e-9));

  // The active set grows by about one control per round on this problem, and
  // each round costs a few Ceres iterations: the default cap of 100 is not enough.
  CeresShootingOptions mo;
  mo.max_iterations = 500;
  CeresMultipleShooting multiple(mo);
  const SolveResult m = timed_solve(multiple, p, x0, nullptr, t_multiple);
  double du_multiple = 0.0;
  for (int k = 0; k < N; ++k) {
    du_multiple = std::max(du_multiple, std::abs(m.trajectory.u[k](0) - ref.trajectory.u[k](0)));
    BOOST_TEST(std::abs(m.trajectory.u[k](0)) <= bound);
  }
  BOOST_TEST_MESSAGE("bounded multiple: " << m.cost << " vs iLQR " << ref.cost << ", max |du| "
                                          << du_multiple << ", " << m.message << ", " << t_multiple
                                          << " s");
  BOOST_TEST(m.converged(), m.message);
  // With active bounds the penalty's O(1 / defect_weight) control error costs
  // at first order (the bounds' multipliers), so the gap is larger than in
  // the unconstrained case: measured 1.2e-4.
  BOOST_TEST(std::abs(m.cost - ref.cost) <= 1e-3 * ref.cost);
  BOOST_TEST(max_defect(m.message) < 2e-3);
}

BOOST_AUTO_TEST_CASE(pendulum_swingup_improves_the_warm_start_like_ilqr) {
  const auto f = std::make_shared<GymPendulumDynamics>();
  const auto cost = std::make_shared<QuadraticCost>(pendulum_swingup_cost());
  const int N = 100;
  const ShootingProblem p(f, cost, nullptr, N, Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
  const Vec x0{{std::numbers::pi, 0.0}};
  const Trajectory init = energy_pumping(*f, x0, N);
  Trajectory t;
  const double init_cost = p.rollout(x0, init.u, t);

  double t_ilqr = 0.0, t_single = 0.0, t_multiple = 0.0;
  BoxIlqr ilqr;
  const SolveResult ref = timed_solve(ilqr, p, x0, &init, t_ilqr);
  CeresSingleShooting single;
  const SolveResult s = timed_solve(single, p, x0, &init, t_single);
  // Re-simulating the penalty solution's controls amplifies its defects by the
  // open-loop instability near upright (about exp(3.9 t)): with the default
  // weight (defects ~1e-3) the re-simulated pendulum falls over. A heavy
  // weight keeps the defects small enough to survive re-simulation.
  CeresShootingOptions mo;
  mo.defect_weight = 1e8;
  mo.max_iterations = 500;
  CeresMultipleShooting multiple(mo);
  const SolveResult m = timed_solve(multiple, p, x0, &init, t_multiple);
  BOOST_TEST_MESSAGE("pendulum N=100: warm start "
                     << init_cost << "; iLQR " << ref.cost << " (" << ref.iterations << " it, "
                     << t_ilqr << " s); single " << s.cost << " (" << s.iterations << " it, "
                     << t_single << " s, " << to_string(s.status) << "); multiple " << m.cost
                     << " (" << m.iterations << " it, " << t_multiple << " s, "
                     << to_string(m.status) << ")");
  BOOST_TEST_MESSAGE("single: " << s.message);
  BOOST_TEST_MESSAGE("multiple: " << m.message);
  for (const SolveResult* r : {&s, &m}) {
    BOOST_TEST((r->status != SolveStatus::NumericalFailure), r->message);
    BOOST_TEST(r->cost < init_cost);
    BOOST_TEST(r->cost <= 1.05 * ref.cost);
    for (int k = 0; k < N; ++k) BOOST_TEST(std::abs(r->trajectory.u[k](0)) <= 2.0);
    // Ceres' trust region never accepts an uphill step.
    for (std::size_t i = 1; i < r->log.size(); ++i)
      BOOST_TEST(r->log[i].cost <= r->log[i - 1].cost * (1.0 + 1e-12));
  }
  BOOST_TEST(max_defect(m.message) < 1e-2);
}

BOOST_AUTO_TEST_CASE(analytic_jacobians_pass_ceres_gradient_check) {
  // Ceres compares every residual block's Jacobian with Ridders' numeric
  // differences at every evaluation and fails the solve on a mismatch. The
  // pendulum's torque limit is raised and the box removed so no control sits
  // on a clip, where the one-sided Jacobian and a central difference differ.
  PendulumParams params;
  params.max_torque = 100.0;
  const auto f = std::make_shared<GymPendulumDynamics>(params);
  const auto cost = std::make_shared<QuadraticCost>(pendulum_swingup_cost());
  const ShootingProblem p(f, cost, cost, 12);
  const Vec x0{{0.9, -0.4}};
  CeresShootingOptions o;
  o.check_gradients = true;
  o.max_iterations = 5;
  o.defect_weight = 100.0;
  // Warm start: a PD law towards upright, so no angle crosses pi (where the
  // wrapped residual jumps and no derivative exists) and no control is zero
  // (where Ceres' relative difference step vanishes).
  Trajectory warm;
  Vec x = x0;
  for (int k = 0; k < 12; ++k) {
    warm.u.push_back(Vec::Constant(1, -(12.0 * x(0) + 2.5 * x(1))));
    x = f->step(x, warm.u.back());
  }
  const SolveResult s = CeresSingleShooting(o).solve(p, x0, &warm);
  const SolveResult m = CeresMultipleShooting(o).solve(p, x0, &warm);
  BOOST_TEST_MESSAGE("gradient check single: " << s.message);
  BOOST_TEST_MESSAGE("gradient check multiple: " << m.message);
  BOOST_TEST((s.status != SolveStatus::NumericalFailure), s.message);
  BOOST_TEST((m.status != SolveStatus::NumericalFailure), m.message);
  BOOST_TEST(s.iterations >= 1);
  BOOST_TEST(m.iterations >= 1);

  // The same check on a model whose Fu is 10% off must fail the solve.
  const DoubleIntegrator di;
  const auto wrong = std::make_shared<WrongJacobianDynamics>(*di.f);
  const ShootingProblem pw(wrong, di.cost, di.cost, 8);
  const SolveResult sw = CeresSingleShooting(o).solve(pw, Vec{{1.0, -0.5}}, nullptr);
  const SolveResult mw = CeresMultipleShooting(o).solve(pw, Vec{{1.0, -0.5}}, nullptr);
  BOOST_TEST_MESSAGE("wrong Jacobian single: " << to_string(sw.status) << ", " << sw.message);
  BOOST_TEST((sw.status == SolveStatus::NumericalFailure));
  BOOST_TEST((mw.status == SolveStatus::NumericalFailure));
}

BOOST_AUTO_TEST_CASE(general_costs_warm_starts_and_options_are_checked) {
  const DoubleIntegrator di;
  const auto quartic = std::make_shared<QuarticCost>();
  const Vec x0{{1.0, -0.5}};
  const auto expect_quadratic_error = [&](TrajectorySolver& solver, const ShootingProblem& p) {
    try {
      solver.solve(p, x0, nullptr);
      BOOST_ERROR("a non-quadratic cost was accepted");
    } catch (const Error& e) {
      BOOST_TEST(std::string(e.what()).find("QuadraticCost") != std::string::npos, e.what());
    }
  };
  CeresSingleShooting single;
  CeresMultipleShooting multiple;
  for (TrajectorySolver* solver :
       {static_cast<TrajectorySolver*>(&single), static_cast<TrajectorySolver*>(&multiple)}) {
    expect_quadratic_error(*solver, ShootingProblem(di.f, quartic, nullptr, 10));
    expect_quadratic_error(*solver, ShootingProblem(di.f, di.cost, quartic, 10));
    Trajectory short_warm;
    short_warm.u.assign(5, Vec::Zero(1));
    BOOST_CHECK_THROW(solver->solve(ShootingProblem(di.f, di.cost, di.cost, 10), x0, &short_warm),
                      Error);
    BOOST_CHECK_THROW(
        solver->solve(ShootingProblem(di.f, di.cost, di.cost, 10), Vec::Zero(3), nullptr), Error);
  }
  // A negative-definite weight cannot be a sum of squares.
  const auto concave = std::make_shared<QuadraticCost>(Vec::Zero(2), -di.Q, di.R);
  BOOST_CHECK_THROW(single.solve(ShootingProblem(di.f, concave, nullptr, 10), x0, nullptr), Error);

  const auto expect_field = [](CeresShootingOptions o, const std::string& field) {
    try {
      CeresSingleShooting{o};
      BOOST_ERROR("invalid " << field << " was accepted");
    } catch (const Error& e) {
      BOOST_TEST(std::string(e.what()).find(field) != std::string::npos, e.what());
    }
    BOOST_CHECK_THROW(CeresMultipleShooting{o}, Error);
  };
  CeresShootingOptions o;
  o.max_iterations = 0;
  expect_field(o, "max_iterations");
  o = {};
  o.function_tolerance = -1.0;
  expect_field(o, "function_tolerance");
  o = {};
  o.gradient_tolerance = std::nan("");
  expect_field(o, "gradient_tolerance");
  o = {};
  o.parameter_tolerance = -1e-3;
  expect_field(o, "parameter_tolerance");
  o = {};
  o.defect_weight = 0.0;
  expect_field(o, "defect_weight");
  o = {};
  o.gradient_check_relative_precision = 0.0;
  expect_field(o, "gradient_check_relative_precision");
  BOOST_CHECK_THROW(single.set_max_iterations(0), Error);

  // An iteration cap is reported as MaxIterations with Ceres' count.
  const auto f = std::make_shared<GymPendulumDynamics>();
  const auto cost = std::make_shared<QuadraticCost>(pendulum_swingup_cost());
  const ShootingProblem p(f, cost, nullptr, 50, Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
  single.set_max_iterations(2);
  // Not from (pi, 0): hanging still with zero torque is a stationary point
  // (zero gradient), where any first-order method stops at once.
  const SolveResult r = single.solve(p, Vec{{3.0, 0.0}}, nullptr);
  BOOST_TEST(r.iterations == 2);
  BOOST_TEST((r.status == SolveStatus::MaxIterations), r.message);
  BOOST_TEST(r.message.find("Ceres Solver Report") != std::string::npos, r.message);
}

BOOST_AUTO_TEST_SUITE_END()
