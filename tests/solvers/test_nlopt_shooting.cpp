// NloptShooting: every supported algorithm by name against exact optima.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <memory>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/linear_dynamics.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/lqr.hpp>
#include <lookahead/solvers/nlopt_shooting.hpp>

using namespace lookahead;

namespace {

// A double integrator with the horizon and bound given; the optimum of the
// bounded case comes from BoxIlqr (checked against the condensed QP in its suite).
struct Problem {
  Mat A = (Mat(2, 2) << 1.0, 0.1, 0.0, 1.0).finished();
  Mat B = (Mat(2, 1) << 0.005, 0.1).finished();
  Mat Q = (Mat(2, 2) << 1.0, 0.0, 0.0, 0.1).finished();
  Mat R = Mat::Constant(1, 1, 0.01);
  std::shared_ptr<const QuadraticCost> cost = std::make_shared<QuadraticCost>(Vec::Zero(2), Q, R);
  ShootingProblem make(int N, double bound) const {
    auto f = std::make_shared<LinearDynamics>(A, B);
    if (bound <= 0) return ShootingProblem(f, cost, cost, N);
    return ShootingProblem(f, cost, cost, N, Vec::Constant(1, -bound), Vec::Constant(1, bound));
  }
};

double optimum(const ShootingProblem& p, const Vec& x0) {
  BoxIlqr ilqr;
  const SolveResult r = ilqr.solve(p, x0, nullptr);
  BOOST_REQUIRE(r.converged());
  return r.cost;
}

SolveResult run(const std::string& algorithm, const ShootingProblem& p, const Vec& x0,
                int evaluations) {
  NloptShootingOptions o;
  o.algorithm = algorithm;
  o.max_evaluations = evaluations;
  NloptShooting solver(o);
  return solver.solve(p, x0, nullptr);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(nlopt_shooting)

BOOST_AUTO_TEST_CASE(lbfgs_reaches_the_riccati_optimum_with_the_adjoint_gradient) {
  const Problem pr;
  const Vec x0{{1.0, -0.5}};
  const ShootingProblem p = pr.make(30, 0.0);
  const LqrSolution exact = solve_lqr(pr.A, pr.B, pr.Q, pr.R, pr.Q, 30, x0);
  const SolveResult r = run("LD_LBFGS", p, x0, 500);
  BOOST_TEST_MESSAGE("LD_LBFGS " << r.cost << " vs " << exact.cost << " (" << r.message << ")");
  BOOST_TEST(std::abs(r.cost - exact.cost) <= 1e-8 * exact.cost);
  BOOST_TEST(r.converged(), r.message);
}

BOOST_AUTO_TEST_CASE(gradient_methods_match_the_bounded_optimum) {
  const Problem pr;
  const Vec x0{{1.0, 0.0}};
  const ShootingProblem p = pr.make(25, 0.8);
  const double best = optimum(p, x0);
  for (const char* a : {"LD_LBFGS", "LD_SLSQP", "LD_MMA", "LD_CCSAQ"}) {
    const SolveResult r = run(a, p, x0, 3000);
    BOOST_TEST_MESSAGE(a << ": " << r.cost << " vs " << best << " in " << r.iterations
                         << " evaluations");
    BOOST_TEST(r.cost <= best * (1 + 1e-5), a);
    for (const Vec& u : r.trajectory.u) BOOST_TEST(std::abs(u(0)) <= 0.8);
  }
}

BOOST_AUTO_TEST_CASE(derivative_free_methods_come_close) {
  // Few controls, so the derivative-free methods can search the space.
  const Problem pr;
  const Vec x0{{1.0, 0.0}};
  const ShootingProblem p = pr.make(6, 1.5);
  const double best = optimum(p, x0);
  Trajectory zero;
  const double zero_cost = p.rollout(x0, p.constant_controls(Vec::Zero(1)), zero);
  for (const char* a : {"LN_BOBYQA", "LN_COBYLA", "LN_SBPLX", "LN_NELDERMEAD", "LN_NEWUOA_BOUND"}) {
    const SolveResult r = run(a, p, x0, 4000);
    BOOST_TEST_MESSAGE(a << ": " << r.cost << " vs " << best << " (zero controls " << zero_cost
                         << ")");
    BOOST_TEST(r.cost <= best * 1.001, a);
  }
  for (const char* a : {"GN_CRS2_LM", "GN_ISRES", "GN_ESCH", "GN_DIRECT_L"}) {
    const SolveResult r = run(a, p, x0, 20000);
    BOOST_TEST_MESSAGE(a << ": " << r.cost << " vs " << best);
    BOOST_TEST(r.cost <= best * 1.10, a);
    BOOST_TEST(r.cost < zero_cost, a);
  }
}

BOOST_AUTO_TEST_CASE(stochastic_global_methods_are_seeded) {
  const Problem pr;
  const ShootingProblem p = pr.make(4, 1.0);
  const Vec x0{{1.0, 0.0}};
  NloptShootingOptions o;
  o.algorithm = "GN_ISRES";
  o.max_evaluations = 500;
  o.seed = 3;
  const SolveResult a = NloptShooting(o).solve(p, x0, nullptr);
  const SolveResult b = NloptShooting(o).solve(p, x0, nullptr);
  o.seed = 4;
  const SolveResult c = NloptShooting(o).solve(p, x0, nullptr);
  BOOST_TEST(a.cost == b.cost);
  BOOST_TEST(a.cost != c.cost);
}

BOOST_AUTO_TEST_CASE(names_and_bad_input) {
  BOOST_TEST(nlopt_algorithm_names().size() >= 10u);
  BOOST_TEST(nlopt_uses_gradient("LD_MMA"));
  BOOST_TEST(!nlopt_uses_gradient("LN_BOBYQA"));
  NloptShootingOptions o;
  o.algorithm = "LN_MAGIC";
  try {
    NloptShooting bad(o);
    BOOST_FAIL("unknown algorithm accepted");
  } catch (const Error& e) {
    const std::string m = e.what();
    BOOST_TEST(m.find("'LN_MAGIC'") != std::string::npos, m);
    BOOST_TEST(m.find("LN_BOBYQA") != std::string::npos, m);
  }
  o.algorithm = "GN_ESCH";
  const Problem pr;
  BOOST_CHECK_THROW(NloptShooting(o).solve(pr.make(5, 0.0), Vec::Zero(2), nullptr), Error);
  o.algorithm = "LD_LBFGS";
  o.max_evaluations = 0;
  BOOST_CHECK_THROW(NloptShooting{o}, Error);
  BOOST_TEST(NloptShooting().name() == "nlopt_ld_lbfgs");
}

BOOST_AUTO_TEST_SUITE_END()
