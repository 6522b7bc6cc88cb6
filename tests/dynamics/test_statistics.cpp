// Order statistics: linear interpolation between order statistics, NaNs
// left out, exact positions that read one value only.
#include <cmath>
#include <limits>

#include <boost/test/unit_test.hpp>

#include <lookahead/dynamics/statistics.hpp>

using namespace lookahead;

BOOST_AUTO_TEST_SUITE(statistics)

BOOST_AUTO_TEST_CASE(quantiles_interpolate_between_order_statistics) {
  const std::vector<double> v{4.0, 1.0, 3.0, 2.0};
  BOOST_TEST(quantile(v, 0.0) == 1.0);
  BOOST_TEST(quantile(v, 1.0) == 4.0);
  BOOST_TEST(median(v) == 2.5);
  BOOST_TEST(quantile(v, 0.25) == 1.75);  // position 0.75 between 1 and 2
  BOOST_TEST(median({5.0, 1.0, 3.0}) == 3.0);
}

BOOST_AUTO_TEST_CASE(nan_is_left_out_and_infinity_read_only_where_it_is) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  BOOST_TEST(median({nan, 1.0, 3.0}) == 2.0);
  BOOST_TEST(std::isnan(median({})));
  BOOST_TEST(std::isnan(median({nan})));
  // Position 1 of {1, 2, inf} reads 2 only; position 1.5 interpolates towards inf.
  BOOST_TEST(median({inf, 1.0, 2.0}) == 2.0);
  BOOST_TEST(std::isinf(quantile({inf, 1.0, 2.0}, 0.75)));
}

BOOST_AUTO_TEST_SUITE_END()
