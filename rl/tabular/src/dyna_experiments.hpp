#pragma once
// The experiments of run_dyna_experiment (internal: the public face is
// run_dyna_experiment in dyna_runner.hpp), and what they share.

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/experiment.hpp>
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

/// The value for the settings' profile.
template <typename T>
T by_profile(const ExperimentSettings& s, T tiny, T quick, T full) {
  switch (s.profile) {
    case ExperimentProfile::Tiny:
      return tiny;
    case ExperimentProfile::Quick:
      return quick;
    case ExperimentProfile::Full:
      return full;
  }
  return full;
}

/// The seed count: settings.seeds when > 0, else the profile's.
inline int seeds_for(const ExperimentSettings& s, int tiny, int quick, int full) {
  return s.seeds > 0 ? s.seeds : by_profile(s, tiny, quick, full);
}

ExperimentResult dyna_planning_experiment(const ExperimentSettings& s);
ExperimentResult dyna_maze_experiment(const ExperimentSettings& s);
ExperimentResult dyna_ps_maze_experiment(const ExperimentSettings& s);
ExperimentResult dyna_slippery_experiment(const ExperimentSettings& s);
ExperimentResult dyna_improvements_experiment(const ExperimentSettings& s);
ExperimentResult dyna_changing_maze_experiment(const ExperimentSettings& s);

}  // namespace lookahead::rl::detail
