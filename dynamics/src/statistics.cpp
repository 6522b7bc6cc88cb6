#include <lookahead/dynamics/statistics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace lookahead {

double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = static_cast<std::size_t>(std::ceil(pos));
  if (lo == hi) return v[lo];
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double median(std::vector<double> values) {
  return quantile(std::move(values), 0.5);
}

std::optional<double> quantile_or_never(std::vector<std::optional<double>> values, double q) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v;
  v.reserve(values.size());
  for (const auto& x : values) v.push_back(x.value_or(inf));
  // An infinite quantile, or a NaN from interpolating towards one, is "never".
  const double r = quantile(std::move(v), q);
  if (!std::isfinite(r)) return std::nullopt;
  return r;
}

std::optional<double> median_or_never(std::vector<std::optional<double>> values) {
  return quantile_or_never(std::move(values), 0.5);
}

}  // namespace lookahead
