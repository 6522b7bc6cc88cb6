#pragma once
// Helpers for the rl/nn suites: seeded random matrices, central finite
// differences and a matcher for Error messages.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/nn/layers.hpp>

namespace lookahead::nn::test {

inline Mat random_matrix(Eigen::Index rows, Eigen::Index cols, Rng& rng, double scale = 1.0) {
  Mat m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * rng.normal();
  return m;
}

/// ||a - b|| / max(||a||, ||b||): the norm-wise relative error used by every
/// gradient check (entry-wise ratios blow up where the true gradient is ~0).
inline double relative_error(const Eigen::Ref<const Vec>& a, const Eigen::Ref<const Vec>& b) {
  const double scale = std::max(a.norm(), b.norm());
  return scale == 0.0 ? 0.0 : (a - b).norm() / scale;
}

/// Central differences of `f` at `x` (perturbed in place, restored).
inline Vec numeric_gradient(const std::function<double()>& f, double* x, Eigen::Index n,
                            double h = 1e-5) {
  Vec g(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double saved = x[i];
    x[i] = saved + h;
    const double fp = f();
    x[i] = saved - h;
    const double fm = f();
    x[i] = saved;
    g(i) = (fp - fm) / (2.0 * h);
  }
  return g;
}

/// A predicate for BOOST_CHECK_EXCEPTION: the Error's message contains `part`.
struct MessageHas {
  std::string part;
  bool operator()(const Error& e) const {
    const bool ok = std::string(e.what()).find(part) != std::string::npos;
    if (!ok) BOOST_TEST_MESSAGE("message '" << e.what() << "' lacks '" << part << "'");
    return ok;
  }
};

}  // namespace lookahead::nn::test
