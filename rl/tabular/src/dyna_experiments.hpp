#pragma once
// The experiments of run_dyna_experiment other than dyna-planning (internal:
// the public face is run_dyna_experiment in dyna_runner.hpp).

#include <limits>
#include <optional>

#include <lookahead/rl/tabular/dyna_runner.hpp>

namespace lookahead::rl::detail {

/// NaN stands for "never" in the numeric tables.
inline double nan_if_never(const std::optional<double>& v) {
  return v.value_or(std::numeric_limits<double>::quiet_NaN());
}

template <typename T>
std::optional<double> as_double(const std::optional<T>& v) {
  if (!v) return std::nullopt;
  return static_cast<double>(*v);
}

DynaExperiment dyna_maze_experiment(const DynaExperimentSettings& s);
DynaExperiment dyna_ps_maze_experiment(const DynaExperimentSettings& s);
DynaExperiment dyna_slippery_experiment(const DynaExperimentSettings& s);
DynaExperiment dyna_improvements_experiment(const DynaExperimentSettings& s);

}  // namespace lookahead::rl::detail
