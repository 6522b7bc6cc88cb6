#pragma once
/// \file
/// Order statistics of a sample, shared by every module that summarises
/// runs (solve times, returns over seeds, episodes to a goal).

#include <optional>
#include <vector>

namespace lookahead {

/// The q-quantile (q in [0, 1]) by linear interpolation between the order
/// statistics at floor and ceil of q (n - 1): an exact position reads one
/// value only. NaNs are left out; NaN when no value remains. An infinite
/// value yields an infinite (or NaN) quantile where it is read.
double quantile(std::vector<double> values, double q);

/// quantile(values, 0.5).
double median(std::vector<double> values);

/// The q-quantile of values where nullopt means "never" (a seed that never
/// reached the goal) and counts as +infinity; nullopt when the quantile
/// falls on or interpolates towards one.
std::optional<double> quantile_or_never(std::vector<std::optional<double>> values, double q);
/// quantile_or_never(values, 0.5).
std::optional<double> median_or_never(std::vector<std::optional<double>> values);

}  // namespace lookahead
