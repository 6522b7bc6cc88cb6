// BoxIlqr's fixed-size kernel (nx = 2, nu = 1) against its dynamic-size
// kernel: the same solves to the last bit (to 1e-9 in an FMA build) — plans, costs, iteration logs,
// gains and statuses — over random starts, warm starts, horizons, bounded and
// unbounded problems, with and without a terminal cost, and on a linear
// model whose Jacobians are constant.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/linear_dynamics.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>

using namespace lookahead;

namespace {

std::shared_ptr<const QuadraticCost> swingup_cost() {
  return std::make_shared<QuadraticCost>(pendulum_swingup_cost());
}

ShootingProblem pendulum(int horizon, bool bounded, bool terminal) {
  const auto cost = swingup_cost();
  return ShootingProblem(std::make_shared<GymPendulumDynamics>(), cost, terminal ? cost : nullptr,
                         horizon, bounded ? Vec::Constant(1, -2.0) : Vec(),
                         bounded ? Vec::Constant(1, 2.0) : Vec());
}

BoxIlqrOptions options(bool fixed, int lqr_iter, double eps) {
  BoxIlqrOptions o;
  o.fixed_size = fixed;
  o.lqr_iter = lqr_iter;
  o.eps = eps;
  return o;
}

// The portable build runs both kernels' arithmetic alike, so they agree to
// the last bit. With FMA (LOOKAHEAD_NATIVE) Eigen's dynamic-size products
// fuse multiply-adds that the fixed-size kernel's 2 x 2 products (compiled
// with -ffp-contract=off) do not, so there the kernels agree to a relative
// tolerance (docs/mpc.md, "The fixed-size path").
#if defined(__FMA__)
constexpr double kKernelTolerance = 1e-9;
#else
constexpr double kKernelTolerance = 0.0;
#endif

int differ(double a, double b) {
  return std::fabs(a - b) > kKernelTolerance * std::max({1.0, std::fabs(a), std::fabs(b)});
}

int differ(const Eigen::Ref<const Mat>& a, const Eigen::Ref<const Mat>& b) {
  int n = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) n += differ(a.data()[i], b.data()[i]);
  return n;
}

// Every number the two solves report (the wall times apart), equal in the
// portable build and within kKernelTolerance with FMA.
int count_differences(const SolveResult& a, const SolveResult& b) {
  int diff = 0;
  diff += differ(a.cost, b.cost);
  diff += a.iterations != b.iterations;
  diff += a.status != b.status;
  diff += a.message != b.message;
  if (a.trajectory.x.size() != b.trajectory.x.size() ||
      a.trajectory.u.size() != b.trajectory.u.size() || a.log.size() != b.log.size() ||
      a.feedback.size() != b.feedback.size())
    return diff + 1000;
  for (std::size_t k = 0; k < a.trajectory.x.size(); ++k)
    diff += differ(a.trajectory.x[k], b.trajectory.x[k]);
  for (std::size_t k = 0; k < a.trajectory.u.size(); ++k)
    diff += differ(a.trajectory.u[k], b.trajectory.u[k]);
  for (std::size_t k = 0; k < a.feedback.size(); ++k) {
    if (a.feedback[k].rows() != b.feedback[k].rows() ||
        a.feedback[k].cols() != b.feedback[k].cols())
      return diff + 1000;
    diff += differ(a.feedback[k], b.feedback[k]);
  }
  for (std::size_t k = 0; k < a.log.size(); ++k) {
    const IterationLog &p = a.log[k], &q = b.log[k];
    diff += p.iteration != q.iteration || differ(p.cost, q.cost) ||
            differ(p.expected_decrease, q.expected_decrease) || differ(p.step, q.step) ||
            differ(p.regularization, q.regularization) ||
            differ(p.control_change, q.control_change);
  }
  return diff;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(box_ilqr_fixed)

BOOST_AUTO_TEST_CASE(dispatches_on_the_problem_sizes) {
  BOOST_TEST(BoxIlqr::has_fixed_size_kernel(2, 1));
  BOOST_TEST(!BoxIlqr::has_fixed_size_kernel(4, 1));
  BOOST_TEST(!BoxIlqr::has_fixed_size_kernel(2, 2));
  BOOST_TEST(BoxIlqr().uses_fixed_size(pendulum(10, true, false)));
  BOOST_TEST(!BoxIlqr(options(false, 5, 1e-2)).uses_fixed_size(pendulum(10, true, false)));
  const ShootingProblem cartpole(
      std::make_shared<CartPoleDynamics>(),
      std::make_shared<QuadraticCost>(Vec::Zero(4), Mat::Identity(4, 4), Mat::Identity(1, 1)),
      nullptr, 10);
  BOOST_TEST(!BoxIlqr().uses_fixed_size(cartpole));
}

BOOST_AUTO_TEST_CASE(pendulum_solves_are_bit_identical) {
  Rng rng(7);
  int solves = 0, differences = 0;
  for (int horizon : {1, 5, 10, 30})
    for (int variant = 0; variant < 4; ++variant) {
      const bool bounded = variant != 1, terminal = variant == 2;
      const ShootingProblem p = pendulum(horizon, bounded, terminal);
      // One solver object per kernel for all starts: reused workspace must not leak.
      BoxIlqr fixed(options(true, variant == 3 ? 50 : 5, variant == 3 ? 1e-6 : 1e-2));
      BoxIlqr dynamic(options(false, variant == 3 ? 50 : 5, variant == 3 ? 1e-6 : 1e-2));
      BOOST_TEST_REQUIRE(fixed.uses_fixed_size(p));
      BOOST_TEST_REQUIRE(!dynamic.uses_fixed_size(p));
      SolveResult into;  // solve_into reusing one result, as MPC does
      for (int trial = 0; trial < 25; ++trial) {
        const Vec x0{{rng.uniform(-std::numbers::pi, std::numbers::pi), rng.uniform(-8.0, 8.0)}};
        Trajectory warm;
        for (int k = 0; k < horizon; ++k)
          warm.u.push_back(Vec::Constant(1, rng.uniform(-3.0, 3.0)));
        warm.x.assign(static_cast<std::size_t>(horizon) + 1, x0);
        const Trajectory* start = trial % 2 ? &warm : nullptr;
        const SolveResult a = fixed.solve(p, x0, start);
        const SolveResult b = dynamic.solve(p, x0, start);
        fixed.solve_into(p, x0, start, into);
        differences += count_differences(a, b) + count_differences(a, into);
        ++solves;
      }
    }
  BOOST_TEST_MESSAGE(solves << " solves, " << differences << " differing numbers");
  BOOST_TEST(differences == 0);
}

BOOST_AUTO_TEST_CASE(linear_model_solves_are_bit_identical) {
  // Constant Jacobians, a non-diagonal Q (the cost's general branch), unbounded
  // and bounded: the LQ case BoxIlqr's other tests check against Riccati.
  const Mat A = (Mat(2, 2) << 1.0, 0.1, 0.0, 1.0).finished();
  const Mat B = (Mat(2, 1) << 0.005, 0.1).finished();
  const Mat Q = (Mat(2, 2) << 1.0, 0.2, 0.2, 0.1).finished();
  const auto cost = std::make_shared<QuadraticCost>(Vec::Zero(2), Q, Mat::Constant(1, 1, 0.01));
  const auto f = std::make_shared<LinearDynamics>(A, B);
  for (bool bounded : {false, true}) {
    const ShootingProblem p(f, cost, cost, 25, bounded ? Vec::Constant(1, -0.5) : Vec(),
                            bounded ? Vec::Constant(1, 0.5) : Vec());
    BoxIlqr fixed(options(true, 50, 1e-8)), dynamic(options(false, 50, 1e-8));
    const Vec x0{{1.0, -0.5}};
    const SolveResult a = fixed.solve(p, x0, nullptr);
    BOOST_TEST(a.converged());
    BOOST_TEST(count_differences(a, dynamic.solve(p, x0, nullptr)) == 0);
  }
}

BOOST_AUTO_TEST_SUITE_END()
