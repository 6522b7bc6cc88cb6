// The projected-Newton box QP against exhaustive enumeration of active sets.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/solvers/box_qp.hpp>

using namespace lookahead;

namespace {

double value(const Mat& H, const Vec& g, const Vec& x) {
  return g.dot(x) + 0.5 * x.dot(H * x);
}

// The exact minimiser by trying every assignment of each entry to {free, lo, hi}
// (3^n cases): the best feasible stationary point of each face.
Vec brute_force(const Mat& H, const Vec& g, const Vec& lo, const Vec& hi) {
  const int n = static_cast<int>(g.size());
  int cases = 1;
  for (int i = 0; i < n; ++i) cases *= 3;
  double best = std::numeric_limits<double>::infinity();
  Vec best_x;
  for (int c = 0; c < cases; ++c) {
    Vec x = Vec::Zero(n);
    std::vector<int> free;
    int code = c;
    for (int i = 0; i < n; ++i, code /= 3) {
      if (code % 3 == 0)
        free.push_back(i);
      else
        x(i) = code % 3 == 1 ? lo(i) : hi(i);
    }
    if (!free.empty()) {
      const int m = static_cast<int>(free.size());
      Mat Hf(m, m);
      Vec rhs(m);
      for (int a = 0; a < m; ++a) {
        rhs(a) = -g(free[a]);
        for (int j = 0; j < n; ++j)
          if (std::find(free.begin(), free.end(), j) == free.end()) rhs(a) -= H(free[a], j) * x(j);
        for (int b = 0; b < m; ++b) Hf(a, b) = H(free[a], free[b]);
      }
      const Vec xf = Hf.ldlt().solve(rhs);
      for (int a = 0; a < m; ++a) x(free[a]) = xf(a);
    }
    if (((x.array() >= lo.array() - 1e-12) && (x.array() <= hi.array() + 1e-12)).all()) {
      const double v = value(H, g, x);
      if (v < best) {
        best = v;
        best_x = x;
      }
    }
  }
  return best_x;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(box_qp)

BOOST_AUTO_TEST_CASE(matches_exhaustive_search_on_random_problems) {
  Rng rng(11);
  int with_active_bounds = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng.below(4));
    Mat M(n, n);
    for (int i = 0; i < n * n; ++i) M(i) = rng.uniform(-1, 1);
    const Mat H = M * M.transpose() + 0.05 * Mat::Identity(n, n);
    Vec g(n), lo(n), hi(n), x0(n);
    for (int i = 0; i < n; ++i) {
      g(i) = rng.uniform(-3, 3);
      lo(i) = rng.uniform(-1.5, 0);
      hi(i) = lo(i) + rng.uniform(0.1, 2);
      x0(i) = rng.uniform(-2, 2);
    }
    const BoxQpResult r = solve_box_qp(H, g, lo, hi, x0);
    const Vec exact = brute_force(H, g, lo, hi);
    BOOST_TEST_CONTEXT("trial " << trial) {
      BOOST_TEST(r.ok());
      BOOST_TEST((r.x - exact).cwiseAbs().maxCoeff() < 1e-7);
      BOOST_TEST(((r.x.array() >= lo.array()) && (r.x.array() <= hi.array())).all());
      // The free flags mark exactly the entries strictly inside the box.
      for (int i = 0; i < n; ++i)
        if (exact(i) > lo(i) + 1e-6 && exact(i) < hi(i) - 1e-6) BOOST_TEST(r.free(i));
    }
    with_active_bounds += (r.free == false).any() ? 1 : 0;
  }
  BOOST_TEST_MESSAGE(with_active_bounds << " of 300 problems had active bounds");
  BOOST_TEST(with_active_bounds > 100);
}

BOOST_AUTO_TEST_CASE(unbounded_is_the_newton_step_and_all_clamped_is_detected) {
  Mat H(2, 2);
  H << 2, 0.5, 0.5, 1;
  const Vec g{{1.0, -2.0}};
  const double inf = std::numeric_limits<double>::infinity();
  const Vec lo = Vec::Constant(2, -inf), hi = Vec::Constant(2, inf);
  const BoxQpResult r = solve_box_qp(H, g, lo, hi, Vec::Zero(2));
  BOOST_TEST((r.x - (-H.ldlt().solve(g))).norm() < 1e-12);
  BOOST_TEST(r.free.all());
  // Gradient pushes out of the box in every entry at the corner.
  const BoxQpResult c = solve_box_qp(Mat::Identity(2, 2), Vec{{10.0, -10.0}}, Vec::Constant(2, -1),
                                     Vec::Constant(2, 1), Vec::Zero(2));
  BOOST_TEST(c.x(0) == -1.0);
  BOOST_TEST(c.x(1) == 1.0);
  BOOST_TEST(c.free.any() == false);
  BOOST_TEST(c.ok());
}

BOOST_AUTO_TEST_CASE(indefinite_and_bad_input) {
  Mat H(2, 2);
  H << 1, 0, 0, -1;
  const BoxQpResult r = solve_box_qp(H, Vec::Zero(2), Vec::Constant(2, -1), Vec::Constant(2, 1),
                                     Vec::Constant(2, 0.5));
  BOOST_TEST((r.status == BoxQpStatus::NotPositiveDefinite));
  BOOST_TEST(!r.ok());
  BOOST_CHECK_THROW(
      solve_box_qp(Mat::Identity(2, 2), Vec::Zero(3), Vec::Zero(2), Vec::Zero(2), Vec::Zero(2)),
      Error);
  BOOST_CHECK_THROW(solve_box_qp(Mat::Identity(1, 1), Vec::Zero(1), Vec::Constant(1, 1),
                                 Vec::Constant(1, 0), Vec::Zero(1)),
                    Error);
  BoxQpOptions bad;
  bad.step_decrease = 1.5;
  BOOST_CHECK_THROW(bad.validate(), Error);
}

BOOST_AUTO_TEST_SUITE_END()
