// Sampling planners (random shooting, CEM, MPPI) against the exact LQR optimum
// of a double integrator, on the Pendulum-v1 swing-up, and for their contract:
// box, determinism across seeds and threads, warm start, statuses, options.

#include <boost/test/unit_test.hpp>

#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/linear_dynamics.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/lqr.hpp>
#include <lookahead/solvers/sampling.hpp>
#include <lookahead/solvers/shooting_problem.hpp>

namespace {

using namespace lookahead;

constexpr double kDt = 0.1;
constexpr int kHorizon = 20;

Vec vec2(double a, double b) {
  return (Vec(2) << a, b).finished();
}

Mat di_A() {
  return (Mat(2, 2) << 1.0, kDt, 0.0, 1.0).finished();
}
Mat di_B() {
  return (Mat(2, 1) << 0.0, kDt).finished();
}
Mat di_Q() {
  return vec2(1.0, 0.1).asDiagonal().toDenseMatrix();
}
Mat di_R() {
  return Mat::Constant(1, 1, 0.01);
}
Vec di_x0() {
  return vec2(1.0, 0.0);
}

// The double integrator with Q = diag(1, 0.1), R = 0.01 and the same Q at the end.
ShootingProblem double_integrator(Vec u_min = Vec(), Vec u_max = Vec()) {
  const auto cost = std::make_shared<const QuadraticCost>(Vec::Zero(2), di_Q(), di_R());
  return ShootingProblem(std::make_shared<const LinearDynamics>(di_A(), di_B()), cost, cost,
                         kHorizon, std::move(u_min), std::move(u_max));
}

LqrSolution di_lqr() {
  return solve_lqr(di_A(), di_B(), di_Q(), di_R(), di_Q(), kHorizon, di_x0());
}

ShootingProblem pendulum_problem() {
  const auto cost = std::make_shared<const QuadraticCost>(pendulum_swingup_cost());
  return ShootingProblem(std::make_shared<const GymPendulumDynamics>(), cost, cost, 30,
                         Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
}

// A linear model that fails (throws Error, as a CVODE failure would) whenever
// |u| exceeds `limit`; limit < 0 fails on every call.
class FragileDynamics final : public DiscreteDynamics {
 public:
  explicit FragileDynamics(double limit) : inner_(di_A(), di_B()), limit_(limit) {}
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  Vec step(const Vec& x, const Vec& u) const override {
    if (limit_ < 0.0 || std::abs(u(0)) > limit_) throw make_error("FragileDynamics: u = ", u(0));
    return inner_.step(x, u);
  }
  std::string name() const override { return "fragile"; }

 private:
  LinearDynamics inner_;
  double limit_;
};

ShootingProblem fragile_problem(double limit) {
  const auto cost = std::make_shared<const QuadraticCost>(Vec::Zero(2), di_Q(), di_R());
  return ShootingProblem(std::make_shared<const FragileDynamics>(limit), cost, cost, kHorizon);
}

bool same_controls(const SolveResult& a, const SolveResult& b) {
  if (a.trajectory.u.size() != b.trajectory.u.size()) return false;
  for (std::size_t k = 0; k < a.trajectory.u.size(); ++k)
    if (a.trajectory.u[k] != b.trajectory.u[k]) return false;  // bit-identical, no tolerance
  return a.cost == b.cost;
}

double max_abs_control(const SolveResult& r) {
  double m = 0.0;
  for (const Vec& u : r.trajectory.u) m = std::max(m, u.cwiseAbs().maxCoeff());
  return m;
}

// The options the accuracy tests use; see the measured numbers there.
CemOptions cem_accurate() {
  CemOptions o;
  o.iterations = 10;
  o.samples = 1000;
  // LQR's first control is -7.6: the unbounded default std of 1 needs many
  // more iterations to get there (measured +5% after 10), 4 reaches it.
  o.init_std = 4.0;
  o.seed = 1;
  return o;
}

MppiOptions mppi_accurate() {
  MppiOptions o;
  o.iterations = 10;
  o.samples = 500;
  o.lambda = 0.1;  // small against the spread of sample costs (units)
  o.sigma = 1.0;
  o.seed = 2;
  return o;
}

template <typename Solver, typename Options>
void expect_error_naming(const Options& o, const std::string& field) {
  try {
    Solver s(o);
    BOOST_ERROR("no Error for bad " << field);
  } catch (const Error& e) {
    const std::string what = e.what();
    BOOST_TEST_MESSAGE("  " << what);
    BOOST_TEST(what.find(field + " = ") != std::string::npos, "message: " << what);
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(sampling)

BOOST_AUTO_TEST_CASE(names_and_status) {
  const ShootingProblem p = double_integrator();
  RandomShooting rs;
  Cem cem;
  Mppi mppi;
  BOOST_TEST(rs.name() == "random_shooting");
  BOOST_TEST(cem.name() == "cem");
  BOOST_TEST(mppi.name() == "mppi");
  for (TrajectorySolver* s : std::vector<TrajectorySolver*>{&rs, &cem, &mppi}) {
    const SolveResult r = s->solve(p, di_x0(), nullptr);
    BOOST_TEST_MESSAGE(s->name() << ": " << r.message);
    BOOST_TEST(to_string(r.status) == "max_iterations");
    BOOST_TEST(r.message.find("sampling planner: fixed budget of") != std::string::npos);
    BOOST_TEST(r.iterations == static_cast<int>(r.log.size()));
    BOOST_REQUIRE_NO_THROW(p.check_trajectory(r.trajectory, "test"));
    // The reported cost is the returned trajectory's.
    BOOST_TEST(r.cost == p.cost(r.trajectory));
  }
  const SolveResult r = cem.solve(p, di_x0(), nullptr);
  BOOST_TEST(r.iterations == 5);  // the default budget
  BOOST_TEST(r.message == "sampling planner: fixed budget of 5 iterations");
}

BOOST_AUTO_TEST_CASE(double_integrator_against_lqr) {
  const ShootingProblem p = double_integrator();
  const LqrSolution lqr = di_lqr();
  Trajectory check;
  BOOST_TEST(p.rollout(di_x0(), lqr.trajectory.u, check) == lqr.cost,
             boost::test_tools::tolerance(1e-10));
  const double j_star = lqr.cost;

  // Measured (seeds as set): J* = 6.5453; CEM 6.5832 (+0.58%), MPPI 6.5627
  // (+0.27%), random shooting (1000 samples) 8.509. Over seeds 0..7 the worst
  // were CEM +0.67% and MPPI +0.39%, so the 2% / 5% bounds hold with margin.
  RandomShootingOptions ro;
  ro.seed = 3;
  RandomShooting rs(ro);
  Cem cem(cem_accurate());
  Mppi mppi(mppi_accurate());
  const auto t0 = std::chrono::steady_clock::now();
  const SolveResult r_rs = rs.solve(p, di_x0(), nullptr);
  const auto t1 = std::chrono::steady_clock::now();
  const SolveResult r_cem = cem.solve(p, di_x0(), nullptr);
  const auto t2 = std::chrono::steady_clock::now();
  const SolveResult r_mppi = mppi.solve(p, di_x0(), nullptr);
  const auto t3 = std::chrono::steady_clock::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  BOOST_TEST_MESSAGE("J* (LQR)        = " << j_star);
  BOOST_TEST_MESSAGE("random shooting = " << r_rs.cost << " (" << ms(t0, t1) << " ms)");
  BOOST_TEST_MESSAGE("CEM             = " << r_cem.cost << " (+" << 100 * (r_cem.cost / j_star - 1)
                                          << "%, " << ms(t1, t2) << " ms)");
  BOOST_TEST_MESSAGE("MPPI            = " << r_mppi.cost << " (+"
                                          << 100 * (r_mppi.cost / j_star - 1) << "%, " << ms(t2, t3)
                                          << " ms)");
  BOOST_TEST(r_cem.cost >= j_star * (1 - 1e-12));  // nothing beats the optimum
  BOOST_TEST(r_mppi.cost >= j_star * (1 - 1e-12));
  BOOST_TEST(r_cem.cost <= 1.02 * j_star);
  BOOST_TEST(r_mppi.cost <= 1.05 * j_star);
  BOOST_TEST(r_rs.cost > r_cem.cost);
  BOOST_TEST(r_cem.log.size() == 10u);
  // The per-iteration log is the best elite of each round: it ends near J*.
  BOOST_TEST(r_cem.log.back().cost <= 1.05 * j_star);
  BOOST_TEST(r_cem.log.front().cost > r_cem.log.back().cost);
}

BOOST_AUTO_TEST_CASE(box_is_respected) {
  // The unconstrained optimum's first control is far outside [-0.5, 0.5], so
  // every solver must push against the bound.
  const ShootingProblem p = double_integrator(Vec::Constant(1, -0.5), Vec::Constant(1, 0.5));
  BOOST_TEST(std::abs(di_lqr().trajectory.u[0](0)) > 1.0);
  CemOptions co;
  co.samples = 200;
  MppiOptions mo;
  mo.samples = 200;
  mo.iterations = 3;
  mo.lambda = 0.1;
  RandomShootingOptions ro;
  ro.samples = 200;
  RandomShooting rs(ro);
  Cem cem(co);
  Mppi mppi(mo);
  // A warm start outside the box is clamped, not used as is.
  Trajectory wild = di_lqr().trajectory;
  for (TrajectorySolver* s : std::vector<TrajectorySolver*>{&rs, &cem, &mppi}) {
    for (const Trajectory* warm :
         {static_cast<const Trajectory*>(nullptr), static_cast<const Trajectory*>(&wild)}) {
      const SolveResult r = s->solve(p, di_x0(), warm);
      double lo = 1.0, hi = -1.0;
      for (const Vec& u : r.trajectory.u) {
        lo = std::min(lo, u(0));
        hi = std::max(hi, u(0));
      }
      BOOST_TEST_MESSAGE(s->name() << (warm ? " (warm)" : "") << ": u in [" << lo << ", " << hi
                                   << "], cost " << r.cost);
      BOOST_TEST(lo >= -0.5);
      BOOST_TEST(hi <= 0.5);
      BOOST_TEST(lo < -0.4);  // the bound is active
    }
  }
}

BOOST_AUTO_TEST_CASE(pendulum_swingup) {
  const ShootingProblem p = pendulum_problem();
  const Vec x0 = vec2(std::numbers::pi, 0.0);
  Trajectory t;
  const double zero_cost = p.rollout(x0, p.constant_controls(Vec::Zero(1)), t);
  CemOptions co;
  co.iterations = 10;
  co.seed = 4;
  MppiOptions mo;
  mo.seed = 5;
  mo.iterations = 5;
  Cem cem(co);
  Mppi mppi(mo);
  const SolveResult r_cem = cem.solve(p, x0, nullptr);
  const SolveResult r_mppi = mppi.solve(p, x0, nullptr);
  // Measured: zero control 305.96, CEM 228.0, MPPI 233.7; over seeds 0..9 the
  // worst were CEM 235.4 and MPPI 235.6 (the bound is 0.85 x 305.96 = 260.1).
  // A long CEM run (30 x 2000) finds 220: 1.5 s is too short to swing up.
  BOOST_TEST_MESSAGE("pendulum: zero control " << zero_cost << ", CEM " << r_cem.cost << ", MPPI "
                                               << r_mppi.cost);
  BOOST_TEST(r_cem.cost < 0.85 * zero_cost);
  BOOST_TEST(r_mppi.cost < 0.85 * zero_cost);
  BOOST_TEST(max_abs_control(r_cem) <= 2.0);
  BOOST_TEST(max_abs_control(r_mppi) <= 2.0);
}

BOOST_AUTO_TEST_CASE(determinism_seeds_and_threads) {
  const ShootingProblem p = pendulum_problem();
  const Vec x0 = vec2(std::numbers::pi, 0.0);
  auto run_cem = [&](std::uint64_t seed, int threads) {
    CemOptions o;
    o.samples = 200;
    o.iterations = 3;
    o.seed = seed;
    o.threads = threads;
    return Cem(o).solve(p, x0, nullptr);
  };
  auto run_mppi = [&](std::uint64_t seed, int threads) {
    MppiOptions o;
    o.samples = 200;
    o.iterations = 3;
    o.seed = seed;
    o.threads = threads;
    return Mppi(o).solve(p, x0, nullptr);
  };
  auto run_rs = [&](std::uint64_t seed, int threads) {
    RandomShootingOptions o;
    o.samples = 200;
    o.seed = seed;
    o.threads = threads;
    return RandomShooting(o).solve(p, x0, nullptr);
  };
  BOOST_TEST(same_controls(run_cem(7, 1), run_cem(7, 1)));
  BOOST_TEST(!same_controls(run_cem(7, 1), run_cem(8, 1)));
  BOOST_TEST(same_controls(run_cem(7, 1), run_cem(7, 2)));
  BOOST_TEST(same_controls(run_cem(7, 1), run_cem(7, 3)));  // uneven chunks
  BOOST_TEST(same_controls(run_mppi(7, 1), run_mppi(7, 1)));
  BOOST_TEST(!same_controls(run_mppi(7, 1), run_mppi(8, 1)));
  BOOST_TEST(same_controls(run_mppi(7, 1), run_mppi(7, 2)));
  BOOST_TEST(same_controls(run_rs(7, 1), run_rs(7, 1)));
  BOOST_TEST(same_controls(run_rs(7, 1), run_rs(7, 8)));
  BOOST_TEST(!same_controls(run_rs(7, 1), run_rs(8, 1)));

  // The generator advances across solves (fresh noise each MPC tick), and a
  // solver replays exactly when rebuilt with the same seed.
  CemOptions o;
  o.samples = 100;
  o.iterations = 2;
  Cem a(o), b(o);
  const SolveResult a1 = a.solve(p, x0, nullptr), a2 = a.solve(p, x0, nullptr);
  const SolveResult b1 = b.solve(p, x0, nullptr), b2 = b.solve(p, x0, nullptr);
  BOOST_TEST(!same_controls(a1, a2));
  BOOST_TEST(same_controls(a1, b1));
  BOOST_TEST(same_controls(a2, b2));
}

BOOST_AUTO_TEST_CASE(cem_warm_start_is_kept) {
  // LQR is the exact optimum, so every perturbation of it is worse: only the
  // best-ever bookkeeping (the mean is a candidate) can return its cost.
  const ShootingProblem p = double_integrator();
  const LqrSolution lqr = di_lqr();
  CemOptions o;
  o.samples = 50;
  o.iterations = 3;
  o.init_std = 1e-4;
  o.min_std = 1e-5;
  Cem cem(o);
  const SolveResult r = cem.solve(p, di_x0(), &lqr.trajectory);
  BOOST_TEST_MESSAGE("CEM from LQR: " << r.cost << " vs J* " << lqr.cost);
  BOOST_TEST(r.cost <= lqr.cost * (1 + 1e-12));
  BOOST_TEST(r.cost >= lqr.cost * (1 - 1e-12));
  // And the warm start was used, not ignored: a cold start with the same tiny
  // spread stays near zero control, far above J*.
  const SolveResult cold = Cem(o).solve(p, di_x0(), nullptr);
  BOOST_TEST(cold.cost > 2.0 * lqr.cost);
}

BOOST_AUTO_TEST_CASE(warm_start_helps_random_shooting_and_mppi) {
  const ShootingProblem p = double_integrator();
  const LqrSolution lqr = di_lqr();
  RandomShootingOptions ro;
  ro.samples = 100;
  const SolveResult rs = RandomShooting(ro).solve(p, di_x0(), &lqr.trajectory);
  BOOST_TEST(rs.cost == p.cost(rs.trajectory));
  BOOST_TEST(rs.cost <= lqr.cost * (1 + 1e-12));  // the warm start is a candidate

  MppiOptions mo;
  mo.sigma = 0.01;
  mo.lambda = 1e-3;
  const SolveResult m = Mppi(mo).solve(p, di_x0(), &lqr.trajectory);
  BOOST_TEST_MESSAGE("MPPI from LQR: " << m.cost << " vs J* " << lqr.cost);
  BOOST_TEST(m.cost <= 1.001 * lqr.cost);
}

BOOST_AUTO_TEST_CASE(cost_tolerance_stops_early) {
  const ShootingProblem p = double_integrator();
  CemOptions co;
  co.samples = 100;
  co.iterations = 10;
  co.cost_tolerance = 1e9;  // any second iteration qualifies
  const SolveResult c = Cem(co).solve(p, di_x0(), nullptr);
  BOOST_TEST(to_string(c.status) == "converged");
  BOOST_TEST(c.iterations == 2);
  BOOST_TEST(c.log.size() == 2u);
  MppiOptions mo;
  mo.samples = 100;
  mo.iterations = 10;
  mo.cost_tolerance = 1e9;
  const SolveResult m = Mppi(mo).solve(p, di_x0(), nullptr);
  BOOST_TEST(to_string(m.status) == "converged");
  BOOST_TEST(m.iterations == 2);
}

BOOST_AUTO_TEST_CASE(failing_rollouts) {
  // A model that fails for |u| > 1: those samples cost +inf, the rest plan on.
  const ShootingProblem partial = fragile_problem(1.0);
  CemOptions co;
  co.samples = 200;
  co.init_std = 2.0;
  MppiOptions mo;
  mo.samples = 200;
  mo.sigma = 0.2;
  RandomShootingOptions ro;
  ro.samples = 200;
  ro.sigma_unbounded = 0.3;
  RandomShooting rs(ro);
  Cem cem(co);
  Mppi mppi(mo);
  for (TrajectorySolver* s : std::vector<TrajectorySolver*>{&rs, &cem, &mppi}) {
    const SolveResult r = s->solve(partial, di_x0(), nullptr);
    BOOST_TEST_MESSAGE(s->name() << " on a fragile model: " << r.cost << ", " << r.message);
    BOOST_TEST(to_string(r.status) == "max_iterations");
    BOOST_TEST(std::isfinite(r.cost));
    BOOST_TEST(max_abs_control(r) <= 1.0);
  }
  // A model that always fails: NumericalFailure, never an exception.
  const ShootingProblem broken = fragile_problem(-1.0);
  for (TrajectorySolver* s : std::vector<TrajectorySolver*>{&rs, &cem, &mppi}) {
    SolveResult r;
    BOOST_REQUIRE_NO_THROW(r = s->solve(broken, di_x0(), nullptr));
    BOOST_TEST_MESSAGE(s->name() << " on a broken model: " << r.message);
    BOOST_TEST(to_string(r.status) == "numerical_failure");
    BOOST_TEST(!std::isfinite(r.cost));
    BOOST_TEST(r.trajectory.horizon() == kHorizon);
  }
}

BOOST_AUTO_TEST_CASE(misuse_throws) {
  const ShootingProblem p = double_integrator();
  Cem cem;
  BOOST_CHECK_THROW(cem.solve(p, Vec::Zero(3), nullptr), Error);
  Trajectory short_warm;
  short_warm.u.assign(5, Vec::Zero(1));
  BOOST_CHECK_THROW(cem.solve(p, di_x0(), &short_warm), Error);
  Trajectory wide_warm;
  wide_warm.u.assign(kHorizon, Vec::Zero(2));
  BOOST_CHECK_THROW(Mppi().solve(p, di_x0(), &wide_warm), Error);
  BOOST_CHECK_THROW(RandomShooting().solve(p, di_x0(), &wide_warm), Error);
}

BOOST_AUTO_TEST_CASE(bad_options_name_the_field) {
  {
    RandomShootingOptions o;
    o.samples = 0;
    expect_error_naming<RandomShooting>(o, "samples");
    o = {};
    o.threads = 0;
    expect_error_naming<RandomShooting>(o, "threads");
    o = {};
    o.sigma_unbounded = 0.0;
    expect_error_naming<RandomShooting>(o, "sigma_unbounded");
  }
  {
    CemOptions o;
    o.samples = 0;
    expect_error_naming<Cem>(o, "samples");
    o = {};
    o.elite_fraction = 0.0;
    expect_error_naming<Cem>(o, "elite_fraction");
    o = {};
    o.elite_fraction = 1.5;
    expect_error_naming<Cem>(o, "elite_fraction");
    o = {};
    o.iterations = 0;
    expect_error_naming<Cem>(o, "iterations");
    o = {};
    o.smoothing = 1.0;
    expect_error_naming<Cem>(o, "smoothing");
    o = {};
    o.init_std = -1.0;
    expect_error_naming<Cem>(o, "init_std");
    o = {};
    o.min_std = std::nan("");
    expect_error_naming<Cem>(o, "min_std");
    o = {};
    o.threads = 0;
    expect_error_naming<Cem>(o, "threads");
  }
  {
    MppiOptions o;
    o.lambda = -1.0;
    expect_error_naming<Mppi>(o, "lambda");
    o = {};
    o.sigma = 0.0;
    expect_error_naming<Mppi>(o, "sigma");
    o = {};
    o.samples = 0;
    expect_error_naming<Mppi>(o, "samples");
    o = {};
    o.threads = 0;
    expect_error_naming<Mppi>(o, "threads");
    o = {};
    o.cost_tolerance = -1.0;
    expect_error_naming<Mppi>(o, "cost_tolerance");
  }
  // The message has the documented shape.
  CemOptions o;
  o.elite_fraction = 1.5;
  BOOST_CHECK_EXCEPTION(Cem{o}, Error, [](const Error& e) {
    return std::string(e.what()) == "CemOptions: elite_fraction = 1.5 must be in (0, 1]";
  });
}

BOOST_AUTO_TEST_SUITE_END()
