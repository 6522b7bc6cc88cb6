#include <lookahead/rl/search/sampling.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::search {

namespace {

// log of a Gamma(shape, 1) draw. Working in logs keeps the shape < 1 boost
// U^(1/shape) from underflowing to 0 when shape is small.
double sample_log_gamma(double shape, Rng& rng) {
  double log_boost = 0.0;
  if (shape < 1.0) {
    // 1 - uniform() lies in (0, 1], so the log is finite.
    log_boost = std::log(1.0 - rng.uniform()) / shape;
    shape += 1.0;
  }
  const double d = shape - 1.0 / 3.0;
  const double c = 1.0 / std::sqrt(9.0 * d);
  for (;;) {
    const double x = rng.normal();
    const double t = 1.0 + c * x;
    if (t <= 0.0) continue;
    const double v = t * t * t;
    const double u = 1.0 - rng.uniform();
    const double x2 = x * x;
    // The squeeze accepts most draws without a log.
    if (u < 1.0 - 0.0331 * x2 * x2 || std::log(u) < 0.5 * x2 + d * (1.0 - v + std::log(v)))
      return std::log(d) + std::log(v) + log_boost;
  }
}

void check_shape(const char* who, const char* field, double value) {
  if (!std::isfinite(value) || value <= 0)
    throw make_error(who, ": ", field, " = ", value, " must be > 0 and finite");
}

}  // namespace

double sample_gamma(double shape, Rng& rng) {
  check_shape("sample_gamma", "shape", shape);
  return std::exp(sample_log_gamma(shape, rng));
}

void sample_dirichlet(double alpha, std::span<double> out, Rng& rng) {
  check_shape("sample_dirichlet", "alpha", alpha);
  if (out.empty()) throw Error("sample_dirichlet: no components");
  double max_log = -std::numeric_limits<double>::infinity();
  for (double& x : out) {
    x = sample_log_gamma(alpha, rng);
    max_log = std::max(max_log, x);
  }
  double sum = 0.0;
  for (double& x : out) {
    x = std::exp(x - max_log);
    sum += x;
  }
  for (double& x : out) x /= sum;
}

void add_dirichlet_noise(std::span<double> prior, double alpha, double fraction, Rng& rng) {
  if (!std::isfinite(fraction) || fraction < 0 || fraction > 1)
    throw make_error("add_dirichlet_noise: fraction = ", fraction, " must be in [0, 1]");
  check_shape("add_dirichlet_noise", "alpha", alpha);
  if (fraction == 0.0) return;
  // One allocation per call, i.e. per search root, never per simulation.
  std::vector<double> noise(prior.size());
  sample_dirichlet(alpha, noise, rng);
  for (std::size_t a = 0; a < prior.size(); ++a)
    prior[a] = (1.0 - fraction) * prior[a] + fraction * noise[a];
}

std::vector<double> visit_distribution(std::span<const int> visits, double temperature) {
  if (!std::isfinite(temperature) || temperature < 0)
    throw make_error("visit_distribution: temperature = ", temperature, " must be >= 0");
  if (visits.empty()) throw Error("visit_distribution: no actions");
  int max_visits = 0;
  for (std::size_t a = 0; a < visits.size(); ++a) {
    if (visits[a] < 0)
      throw make_error("visit_distribution: visits[", a, "] = ", visits[a], " is negative");
    max_visits = std::max(max_visits, visits[a]);
  }
  if (max_visits == 0) throw Error("visit_distribution: every visit count is 0");
  std::vector<double> p(visits.size(), 0.0);
  double sum = 0.0;
  for (std::size_t a = 0; a < visits.size(); ++a) {
    if (temperature == 0.0)
      p[a] = visits[a] == max_visits ? 1.0 : 0.0;
    else if (temperature == 1.0)
      p[a] = visits[a];
    else
      p[a] = std::pow(static_cast<double>(visits[a]) / max_visits, 1.0 / temperature);
    sum += p[a];
  }
  for (double& x : p) x /= sum;
  return p;
}

double sample_gumbel(Rng& rng) {
  // uniform() is in [0, 1); 0 would give -log(0) = inf, so redraw (chance 2^-53).
  for (;;) {
    const double u = rng.uniform();
    if (u > 0.0) return -std::log(-std::log(u));
  }
}

std::vector<double> tempered_distribution(std::span<const double> probabilities,
                                          double temperature) {
  if (!std::isfinite(temperature) || temperature < 0)
    throw make_error("tempered_distribution: temperature = ", temperature, " must be >= 0");
  if (probabilities.empty()) throw Error("tempered_distribution: no actions");
  double max_p = 0.0;
  for (std::size_t a = 0; a < probabilities.size(); ++a) {
    const double p = probabilities[a];
    if (!std::isfinite(p) || p < 0)
      throw make_error("tempered_distribution: probabilities[", a, "] = ", p,
                       " is not a probability");
    max_p = std::max(max_p, p);
  }
  if (!(max_p > 0)) throw Error("tempered_distribution: every probability is 0");
  std::vector<double> out(probabilities.size(), 0.0);
  double sum = 0.0;
  for (std::size_t a = 0; a < probabilities.size(); ++a) {
    // Scaled by the maximum, as for visit counts, so small τ cannot overflow.
    if (temperature == 0.0)
      out[a] = probabilities[a] == max_p ? 1.0 : 0.0;
    else
      out[a] = std::pow(probabilities[a] / max_p, 1.0 / temperature);
    sum += out[a];
  }
  for (double& x : out) x /= sum;
  return out;
}

int sample_index(std::span<const double> probabilities, Rng& rng) {
  double sum = 0.0;
  for (std::size_t i = 0; i < probabilities.size(); ++i) {
    const double p = probabilities[i];
    if (!std::isfinite(p) || p < 0)
      throw make_error("sample_index: probabilities[", i, "] = ", p, " is not a probability");
    sum += p;
  }
  if (!(sum > 0)) throw make_error("sample_index: probabilities sum to ", sum);
  const double u = rng.uniform() * sum;
  double cumulative = 0.0;
  int last_positive = 0;
  for (std::size_t i = 0; i < probabilities.size(); ++i) {
    if (probabilities[i] <= 0) continue;
    last_positive = static_cast<int>(i);
    cumulative += probabilities[i];
    if (u < cumulative) return last_positive;
  }
  // Rounding can leave u just above the last partial sum.
  return last_positive;
}

int select_action(std::span<const int> visits, double temperature, Rng& rng) {
  const std::vector<double> p = visit_distribution(visits, temperature);
  return sample_index(p, rng);
}

}  // namespace lookahead::search
