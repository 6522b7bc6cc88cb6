#include <lookahead/dynamics/experiment.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

std::string to_string(ExperimentProfile profile) {
  switch (profile) {
    case ExperimentProfile::Tiny:
      return "tiny";
    case ExperimentProfile::Quick:
      return "quick";
    case ExperimentProfile::Full:
      return "full";
  }
  return "full";
}

ExperimentProfile parse_experiment_profile(const std::string& text, const std::string& field) {
  if (text == "tiny") return ExperimentProfile::Tiny;
  if (text == "quick") return ExperimentProfile::Quick;
  if (text == "full") return ExperimentProfile::Full;
  throw make_error(field, ": '", text, "' is not a profile (valid: tiny, quick, full)");
}

void ExperimentSettings::validate() const {
  if (threads < 1) throw make_error("threads: ", threads, " must be at least 1");
  if (seeds < 0) throw make_error("seeds: ", seeds, " must be 0 (the profile's default) or more");
}

std::vector<double> ExperimentSettings::list(const std::string& key,
                                             std::vector<double> fallback) const {
  const auto it = params.find(key);
  return it == params.end() ? fallback : it->second;
}

std::vector<int> ExperimentSettings::int_list(const std::string& key,
                                              std::vector<int> fallback) const {
  const auto it = params.find(key);
  if (it == params.end()) return fallback;
  std::vector<int> out;
  for (double v : it->second) out.push_back(static_cast<int>(std::lround(v)));
  return out;
}

double ExperimentSettings::number(const std::string& key, double fallback) const {
  const auto it = params.find(key);
  return it == params.end() || it->second.empty() ? fallback : it->second.front();
}

std::vector<double> ExperimentSettings::sweep(const std::string& experiment, const std::string& key,
                                              std::vector<double> fallback,
                                              std::size_t min_size) const {
  std::vector<double> v = list(key, std::move(fallback));
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  if (v.size() < min_size)
    throw make_error(experiment, ".", key, ": needs at least ", min_size, " different values (got ",
                     v.size(), ")");
  return v;
}

std::vector<int> ExperimentSettings::int_sweep(const std::string& experiment,
                                               const std::string& key,
                                               const std::vector<int>& fallback,
                                               std::size_t min_size) const {
  std::vector<int> out;
  for (const double v : sweep(experiment, key, {fallback.begin(), fallback.end()}, min_size))
    out.push_back(static_cast<int>(std::lround(v)));
  return out;
}

void validate_params(const std::string& experiment,
                     const std::map<std::string, std::vector<double>>& params,
                     const std::vector<ExperimentParam>& spec) {
  for (const auto& [key, values] : params) {
    const auto it = std::find_if(spec.begin(), spec.end(),
                                 [&](const ExperimentParam& p) { return p.key == key; });
    const std::string name = experiment + "." + key;
    if (it == spec.end()) {
      std::vector<std::string> valid;
      for (const auto& p : spec) valid.push_back(p.key);
      throw make_error(name, ": unknown setting (valid: ", valid.empty() ? "none" : join(valid),
                       ")");
    }
    if (values.empty()) throw make_error(name, ": needs at least one value");
    if (!it->list && values.size() != 1)
      throw make_error(name, ": takes one number, not a list of ", values.size());
    for (double v : values) {
      if (!(v >= it->lo && v <= it->hi))
        throw make_error(name, " = ", v, " is out of range [", it->lo, ", ", it->hi, "]");
      if (it->integer && v != std::round(v))
        throw make_error(name, " = ", v, " must be a whole number");
    }
  }
}

std::string format_quoted(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const double a = std::fabs(v);
  if (v == std::round(v) && a < 1e7) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else if (a >= 1e-3 && a < 1e7) {
    // 4 significant digits in fixed notation.
    const int decimals = std::max(0, 3 - static_cast<int>(std::floor(std::log10(a))));
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  } else {
    std::snprintf(buf, sizeof buf, "%.3e", v);
  }
  return buf;
}

FindingBuilder& FindingBuilder::operator<<(const std::string& text) {
  finding_.text += text;
  return *this;
}

std::string FindingBuilder::num(const std::string& name, double value) {
  finding_.numbers.emplace_back(name, value);
  return format_quoted(value);
}

Finding FindingBuilder::done(std::string verdict, std::string claim) {
  if (!verdict.empty() && verdict != "confirms" && verdict != "refutes" && verdict != "partly")
    throw make_error("finding verdict: '", verdict,
                     "' (valid: confirms, refutes, partly, or empty)");
  finding_.verdict = std::move(verdict);
  finding_.claim = std::move(claim);
  Finding out = std::move(finding_);
  finding_ = {};
  return out;
}

}  // namespace lookahead
