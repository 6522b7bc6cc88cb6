#pragma once
/// \file
/// MinMaxStats: the range of Q values seen in one tree, used by pUCT to put
/// the value term on the same [0, 1] scale as the prior term whatever the
/// environment's reward scale (MuZero, appendix B).

#include <algorithm>
#include <limits>

namespace lookahead::search {

class MinMaxStats {
 public:
  void reset() {
    min_ = std::numeric_limits<double>::infinity();
    max_ = -std::numeric_limits<double>::infinity();
  }
  void update(double q) {
    min_ = std::min(min_, q);
    max_ = std::max(max_, q);
  }
  /// The smallest denominator of normalize (>= 0; reset() keeps it). With
  /// 0 any spread is stretched to [0, 1]; with d > 0 values spread less than
  /// d apart stay less than 1 apart, so the search does not read a
  /// network's near-constant noise (a sparse reward before its first
  /// success) as a full preference (EfficientZero's value_delta_max).
  void set_min_range(double d) { min_range_ = d; }
  double min_range() const { return min_range_; }
  /// (q - min) / max(max - min, min_range), clamped to [0, 1]. Before the
  /// tree has a range (no value, or all values equal) every q maps to 0: no
  /// value is preferred over another, and none over an unvisited child
  /// worth 0.
  double normalize(double q) const {
    if (!(max_ - min_ > kMinRange)) return 0.0;
    return std::clamp((q - min_) / std::max(max_ - min_, min_range_), 0.0, 1.0);
  }
  double min() const { return min_; }
  double max() const { return max_; }
  bool has_range() const { return max_ - min_ > kMinRange; }

 private:
  // Below this spread the values are equal up to rounding; dividing by it
  // would turn rounding noise into a full [0, 1] swing.
  static constexpr double kMinRange = 1e-12;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
  double min_range_ = 0.0;
};

}  // namespace lookahead::search
