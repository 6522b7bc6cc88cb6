// The random draws of the searches (seeded, statistical): normal, Gamma and
// Dirichlet moments, noise mixing, temperature-controlled move selection,
// and the min-max normalisation range.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/min_max_stats.hpp>
#include <lookahead/rl/search/sampling.hpp>

using namespace lookahead;
using namespace lookahead::search;

BOOST_AUTO_TEST_SUITE(rl_search_sampling)

BOOST_AUTO_TEST_CASE(gamma_mean_and_variance_equal_the_shape) {
  for (const double shape : {0.03, 0.3, 1.0, 2.5, 10.0}) {
    Rng rng(5);
    const int n = 200000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      const double x = sample_gamma(shape, rng);
      BOOST_REQUIRE(x >= 0.0);
      sum += x;
      sum2 += x * x;
    }
    const double mean = sum / n;
    const double var = sum2 / n - mean * mean;
    BOOST_TEST_MESSAGE("Gamma(" << shape << "): mean " << mean << " var " << var);
    // 5 standard errors of the mean (sqrt(shape/n)) plus a relative margin for the variance.
    BOOST_TEST(std::fabs(mean - shape) < 5.0 * std::sqrt(shape / n));
    BOOST_TEST(std::fabs(var - shape) < 0.05 * shape);
  }
  Rng rng(1);
  BOOST_CHECK_THROW(sample_gamma(0.0, rng), Error);
  BOOST_CHECK_THROW(sample_gamma(NAN, rng), Error);
}

BOOST_AUTO_TEST_CASE(dirichlet_sums_to_one_with_the_right_moments) {
  const std::size_t k = 4;
  for (const double alpha : {0.03, 0.25, 0.3, 2.0}) {
    Rng rng(17);
    const int n = 50000;
    std::vector<double> x(k), mean(k, 0.0), second(k, 0.0);
    for (int i = 0; i < n; ++i) {
      sample_dirichlet(alpha, x, rng);
      double s = 0;
      for (std::size_t j = 0; j < k; ++j) {
        BOOST_REQUIRE(x[j] >= 0.0);
        s += x[j];
        mean[j] += x[j] / n;
        second[j] += x[j] * x[j] / n;
      }
      BOOST_REQUIRE(std::fabs(s - 1.0) < 1e-12);
    }
    // Symmetric Dirichlet: E = 1/k, Var = (k - 1) / (k²(kα + 1)).
    const double var = (k - 1.0) / (k * k * (k * alpha + 1.0));
    for (std::size_t j = 0; j < k; ++j) {
      BOOST_TEST(std::fabs(mean[j] - 1.0 / k) < 5.0 * std::sqrt(var / n));
      BOOST_TEST(std::fabs(second[j] - mean[j] * mean[j] - var) < 0.05 * var);
    }
  }
}

BOOST_AUTO_TEST_CASE(noise_with_fraction_zero_leaves_the_prior_unchanged) {
  std::vector<double> prior{0.1, 0.2, 0.3, 0.4};
  const std::vector<double> before = prior;
  Rng rng(3);
  const Rng::State state = rng.state();
  add_dirichlet_noise(prior, 0.3, 0.0, rng);
  BOOST_TEST(prior == before);
  BOOST_TEST(rng.state().s[0] == state.s[0]);  // and draws nothing
  add_dirichlet_noise(prior, 0.3, 0.25, rng);
  double sum = 0;
  for (std::size_t a = 0; a < prior.size(); ++a) {
    BOOST_TEST(prior[a] >= 0.75 * before[a] - 1e-15);
    sum += prior[a];
  }
  BOOST_TEST(std::fabs(sum - 1.0) < 1e-12);
  BOOST_CHECK_THROW(add_dirichlet_noise(prior, 0.3, 1.5, rng), Error);
  BOOST_CHECK_THROW(add_dirichlet_noise(prior, -1.0, 0.25, rng), Error);
}

BOOST_AUTO_TEST_CASE(temperature_zero_and_small_pick_the_argmax) {
  const std::vector<int> visits{3, 10, 5, 0};
  Rng rng(9);
  for (const double tau : {0.0, 1e-3, 0.05}) {
    for (int i = 0; i < 100; ++i) BOOST_TEST(select_action(visits, tau, rng) == 1);
    const std::vector<double> p = visit_distribution(visits, tau);
    BOOST_TEST(p[1] > 0.999);
  }
  // Ties at τ = 0 are split evenly.
  const std::vector<double> tie = visit_distribution(std::vector<int>{4, 4, 1}, 0.0);
  BOOST_TEST(tie[0] == 0.5);
  BOOST_TEST(tie[1] == 0.5);
  BOOST_TEST(tie[2] == 0.0);
}

BOOST_AUTO_TEST_CASE(temperature_one_samples_in_proportion_to_visits) {
  const std::vector<int> visits{1, 2, 7, 0};
  Rng rng(21);
  const int n = 100000;
  std::vector<int> counts(4, 0);
  for (int i = 0; i < n; ++i) ++counts[static_cast<std::size_t>(select_action(visits, 1.0, rng))];
  BOOST_TEST(counts[3] == 0);
  for (std::size_t a = 0; a < 3; ++a) {
    const double p = visits[a] / 10.0;
    const double se = std::sqrt(p * (1 - p) / n);
    BOOST_TEST(std::fabs(static_cast<double>(counts[a]) / n - p) < 5.0 * se);
  }
  // τ = 2 flattens: π ∝ sqrt(N).
  const std::vector<double> p2 = visit_distribution(visits, 2.0);
  const double z = 1.0 + std::sqrt(2.0) + std::sqrt(7.0);
  BOOST_TEST(std::fabs(p2[2] - std::sqrt(7.0) / z) < 1e-12);
}

BOOST_AUTO_TEST_CASE(bad_temperature_or_visits_are_errors) {
  const std::vector<int> visits{1, 2};
  BOOST_CHECK_THROW(visit_distribution(visits, -0.5), Error);
  BOOST_CHECK_THROW(visit_distribution(visits, INFINITY), Error);
  BOOST_CHECK_THROW(visit_distribution(std::vector<int>{0, 0}, 1.0), Error);
  BOOST_CHECK_THROW(visit_distribution(std::vector<int>{}, 1.0), Error);
  BOOST_CHECK_THROW(visit_distribution(std::vector<int>{1, -1}, 1.0), Error);
  try {
    visit_distribution(visits, -0.5);
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()).find("temperature = -0.5") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(min_max_normalisation_stays_in_the_unit_interval) {
  MinMaxStats stats;
  BOOST_TEST(stats.normalize(3.0) == 0.0);  // no range yet
  stats.update(2.0);
  BOOST_TEST(stats.normalize(2.0) == 0.0);  // one value is no range
  Rng rng(4);
  std::vector<double> seen;
  for (int i = 0; i < 1000; ++i) {
    const double q = rng.uniform(-50.0, 120.0);
    stats.update(q);
    seen.push_back(q);
    for (const double s : {seen.front(), seen.back(), q}) {
      const double qn = stats.normalize(s);
      BOOST_REQUIRE((qn >= 0.0 && qn <= 1.0));
    }
  }
  BOOST_TEST(stats.normalize(stats.min()) == 0.0);
  BOOST_TEST(stats.normalize(stats.max()) == 1.0);
  BOOST_TEST(stats.normalize(1e9) == 1.0);  // outside the range: clamped
  BOOST_TEST(std::fabs(stats.normalize(0.5 * (stats.min() + stats.max())) - 0.5) < 1e-12);
}

BOOST_AUTO_TEST_CASE(min_max_range_floor_keeps_small_spreads_small) {
  // Values 0.700 and 0.704: plain min-max stretches the 0.004 to a full
  // [0, 1] preference; with a floor of 0.1 it stays 0.004 / 0.1 = 0.04.
  MinMaxStats stats;
  stats.update(0.700);
  stats.update(0.704);
  BOOST_TEST(stats.normalize(0.704) == 1.0);
  stats.set_min_range(0.1);
  BOOST_TEST(std::fabs(stats.normalize(0.704) - 0.04) < 1e-12);
  BOOST_TEST(stats.normalize(0.700) == 0.0);
  stats.reset();  // the floor outlives reset
  BOOST_TEST(stats.min_range() == 0.1);
  stats.update(-3.0);
  stats.update(5.0);  // a spread above the floor is plain min-max
  BOOST_TEST(stats.normalize(1.0) == 0.5);
}

BOOST_AUTO_TEST_SUITE_END()
