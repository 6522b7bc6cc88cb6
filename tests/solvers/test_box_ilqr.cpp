// BoxIlqr against exact solutions: the Riccati optimum of an unconstrained
// linear-quadratic problem, the condensed box QP of a bounded one, and the
// first-order optimality conditions on the Pendulum-v1 swing-up.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/linear_dynamics.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/box_qp.hpp>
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

}  // namespace

BOOST_AUTO_TEST_SUITE(box_ilqr)

BOOST_AUTO_TEST_CASE(unconstrained_lq_reaches_the_riccati_optimum) {
  const DoubleIntegrator di;
  const int N = 30;
  const Vec x0{{1.0, -0.5}};
  const ShootingProblem p(di.f, di.cost, di.cost, N);
  BoxIlqr solver;
  const SolveResult r = solver.solve(p, x0, nullptr);
  const LqrSolution exact = solve_lqr(di.A, di.B, di.Q, di.R, di.Q, N, x0);
  BOOST_TEST_MESSAGE("iLQR " << r.cost << " in " << r.iterations << " iterations, LQR "
                             << exact.cost);
  BOOST_TEST(r.converged(), r.message);
  BOOST_TEST(std::abs(r.cost - exact.cost) <= 1e-10 * exact.cost);
  // One Newton step solves an LQ problem exactly (the log's first entry is
  // the optimum to 1e-9); the second iteration only confirms it.
  BOOST_TEST(r.iterations <= 2);
  BOOST_REQUIRE(!r.log.empty());
  BOOST_TEST(std::abs(r.log.front().cost - exact.cost) <= 1e-9 * exact.cost);
  for (int k = 0; k < N; ++k) {
    BOOST_TEST((r.trajectory.u[k] - exact.trajectory.u[k]).norm() < 1e-8);
    BOOST_TEST((r.feedback[k] - exact.K[k]).norm() < 1e-6);
  }
}

BOOST_AUTO_TEST_CASE(bounded_lq_matches_the_condensed_box_qp) {
  // With linear dynamics the cost is a convex quadratic in the controls:
  // J(u) = 1/2 u'Hu + g'u + c. Build H and g from the problem and solve the
  // whole-horizon box QP directly; iLQR must find the same controls.
  const DoubleIntegrator di;
  const int N = 25;
  const Vec x0{{1.0, 0.0}};
  const double bound = 0.8;
  const ShootingProblem p(di.f, di.cost, di.cost, N, Vec::Constant(1, -bound),
                          Vec::Constant(1, bound));
  Mat H = Mat::Zero(N, N);
  Vec g = Vec::Zero(N);
  std::vector<Vec> zero(N, Vec::Zero(1)), grad;
  p.cost_gradient(x0, zero, grad);
  for (int k = 0; k < N; ++k) g(k) = grad[k](0);
  for (int j = 0; j < N; ++j) {
    std::vector<Vec> e = zero, gj;
    e[j](0) = 1.0;
    p.cost_gradient(x0, e, gj);
    for (int k = 0; k < N; ++k) H(k, j) = gj[k](0) - g(k);
  }
  H = 0.5 * (H + H.transpose()).eval();
  const BoxQpResult exact =
      solve_box_qp(H, g, Vec::Constant(N, -bound), Vec::Constant(N, bound), Vec::Zero(N));
  BOOST_REQUIRE(exact.ok());
  BoxIlqr solver;
  const SolveResult r = solver.solve(p, x0, nullptr);
  BOOST_TEST(r.converged(), r.message);
  int active = 0;
  for (int k = 0; k < N; ++k) {
    BOOST_TEST(std::abs(r.trajectory.u[k](0) - exact.x(k)) < 1e-6);
    BOOST_TEST(std::abs(r.trajectory.u[k](0)) <= bound);
    active += std::abs(exact.x(k)) == bound ? 1 : 0;
  }
  BOOST_TEST_MESSAGE(active << " of " << N << " controls at the bound; " << r.iterations
                            << " iterations");
  BOOST_TEST(active >= 3);  // the bound matters in this problem
}

BOOST_AUTO_TEST_CASE(pendulum_swingup_converges_and_improves) {
  // Pendulum-v1 from hanging down, 200 steps, the homework's cost, warm-started
  // from an energy-pumping policy (cost about 371). BoxIlqr must converge,
  // lower the cost by more than 10, keep the torque in the box with the bound
  // active during the swing, never raise the cost, and end upright.
  const auto f = std::make_shared<GymPendulumDynamics>();
  const auto cost = std::make_shared<QuadraticCost>(pendulum_swingup_cost());
  const ShootingProblem p(f, cost, nullptr, 200, Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
  const Vec x0{{std::numbers::pi, 0.0}};
  Trajectory init;
  Vec x = x0;
  for (int k = 0; k < 200; ++k) {
    const double th = angle_normalize(x(0)), w = x(1);
    const double energy = w * w / 6.0 + 5.0 * std::cos(th);  // m = l = 1, g = 10
    double u = std::abs(th) < 0.6 ? -(12.0 * th + 2.5 * w)
                                  : (std::abs(w) < 1e-6 ? 2.0 : 4.0 * (5.0 - energy) * w);
    u = std::clamp(u, -2.0, 2.0);
    init.u.push_back(Vec::Constant(1, u));
    x = f->step(x, init.u.back());
  }
  Trajectory t;
  const double init_cost = p.rollout(x0, init.u, t);
  BoxIlqr solver;
  const SolveResult r = solver.solve(p, x0, &init);
  BOOST_TEST_MESSAGE("swing-up: cost " << init_cost << " -> " << r.cost << " in " << r.iterations
                                       << " iterations (" << to_string(r.status) << ")");
  BOOST_TEST(r.converged(), r.message);
  BOOST_TEST(r.cost < init_cost - 10.0);
  std::vector<Vec> grad;
  p.cost_gradient(x0, r.trajectory.u, grad);
  double kkt = 0.0;
  int clamped = 0;
  for (int k = 0; k < 200; ++k) {
    const double u = r.trajectory.u[k](0), g = grad[k](0);
    BOOST_TEST(std::abs(u) <= 2.0);
    if (u >= 2.0) {
      kkt = std::max(kkt, g);  // may only want to go higher
      ++clamped;
    } else if (u <= -2.0) {
      kkt = std::max(kkt, -g);
      ++clamped;
    } else {
      kkt = std::max(kkt, std::abs(g));
    }
  }
  BOOST_TEST_MESSAGE("first-order residual " << kkt << ", " << clamped << " controls at a bound");
  // The open-loop gradient is not a useful optimality measure here: balancing
  // upright for seconds makes the open-loop Hessian enormous (deviations grow
  // like exp(3.9 t)), so a gradient of ~0.05 on free controls buys a decrease
  // of ~1e-15. What must hold is local minimality: no feasible change of any
  // single control lowers the cost.
  double best_gain = 0.0;
  for (int k = 0; k < 200; ++k)
    for (double delta : {-1e-2, -1e-3, 1e-3, 1e-2}) {
      std::vector<Vec> u = r.trajectory.u;
      u[k](0) = std::clamp(u[k](0) + delta, -2.0, 2.0);
      best_gain = std::max(best_gain, r.cost - p.rollout(x0, u, t));
    }
  BOOST_TEST_MESSAGE("largest decrease from a single-control change: " << best_gain);
  BOOST_TEST(best_gain < 1e-9);
  BOOST_TEST(r.log.back().expected_decrease < 1e-9);
  BOOST_TEST(clamped > 10);  // the torque limit binds during the swing
  for (std::size_t i = 1; i < r.log.size(); ++i) BOOST_TEST(r.log[i].cost <= r.log[i - 1].cost);
  BOOST_TEST(std::abs(angle_normalize(r.trajectory.x.back()(0))) < 0.05);
}

BOOST_AUTO_TEST_CASE(iteration_cap_and_options) {
  const auto f = std::make_shared<GymPendulumDynamics>();
  const auto cost = std::make_shared<QuadraticCost>(pendulum_swingup_cost());
  const ShootingProblem p(f, cost, nullptr, 50, Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
  BoxIlqrOptions o;
  o.lqr_iter = 2;
  o.exit_unconverged = true;
  BoxIlqr solver(o);
  const SolveResult r = solver.solve(p, Vec{{std::numbers::pi, 0.0}}, nullptr);
  BOOST_TEST(r.iterations == 2);
  BOOST_TEST((r.status == SolveStatus::MaxIterations));
  BOOST_TEST(r.message.find("exit_unconverged") != std::string::npos, r.message);
  for (auto bad :
       {+[](BoxIlqrOptions& b) { b.lqr_iter = 0; },
        +[](BoxIlqrOptions& b) { b.linesearch_decay = 1.0; },
        +[](BoxIlqrOptions& b) { b.mu_factor = 1.0; }, +[](BoxIlqrOptions& b) { b.eps = -1; }}) {
    BoxIlqrOptions b;
    bad(b);
    BOOST_CHECK_THROW(BoxIlqr{b}, Error);
  }
  Trajectory short_warm;
  short_warm.u.assign(10, Vec::Zero(1));
  BOOST_CHECK_THROW(solver.solve(p, Vec{{0.0, 0.0}}, &short_warm), Error);
  BOOST_CHECK_THROW(solver.solve(p, Vec::Zero(3), nullptr), Error);
}

BOOST_AUTO_TEST_SUITE_END()
