#pragma once
/// \file
/// A smooth cost-to-go V(theta, thetadot) for pendulum-like states, periodic
/// in the angle: a Fourier series in theta times Legendre polynomials in the
/// scaled speed s = clamp(thetadot / speed_scale, -1, 1),
///
///   V(x) = sum_{j < 2M+1} sum_{k <= K} w_jk f_j(theta) P_k(s),
///   f = (1, cos theta, sin theta, ..., cos M theta, sin M theta),
///
/// fitted by Ceres least squares to cost-to-go samples, used as a
/// TerminalCost (value, gradient and a Hessian clipped to be positive
/// semidefinite, which iLQR needs), and saved in a versioned file that
/// records which dynamics it was fitted for.

#include <string>
#include <vector>

#include <lookahead/solvers/cost.hpp>

namespace lookahead {

struct ValueBasis {
  int fourier_order = 4;     ///< M
  int poly_degree = 6;       ///< K
  double speed_scale = 8.0;  ///< thetadot mapped to [-1, 1] by this
  int size() const { return (2 * fourier_order + 1) * (poly_degree + 1); }
  void validate() const;  ///< throws Error naming the field
};

class PeriodicValueFunction final : public TerminalCost {
 public:
  /// `dynamics_tag` names what it was fitted for (e.g. "Pendulum-v1 dt=0.05");
  /// weights has basis.size() entries.
  PeriodicValueFunction(ValueBasis basis, Vec weights, std::string dynamics_tag);

  double value(const Vec& x) const override;
  /// Exact gradient; Hessian projected onto the positive semidefinite cone.
  void derivatives(const Vec& x, TerminalDerivatives& d) const override;
  /// The basis functions at x (basis.size() entries).
  void features(const Vec& x, Vec& phi) const;

  const ValueBasis& basis() const { return basis_; }
  const Vec& weights() const { return w_; }
  const std::string& dynamics_tag() const { return tag_; }

  /// Versioned text file (%.17g numbers, FNV-1a checksum), written atomically.
  void save(const std::string& path) const;
  /// Throws Error naming the file when it is missing, damaged (checksum,
  /// truncation, bad numbers), of another format version, or fitted for
  /// other dynamics than `expected_tag` (empty: accept any).
  static PeriodicValueFunction load(const std::string& path, const std::string& expected_tag = "");

 private:
  // f_j and its first two derivatives in theta; P_k(s) and two derivatives in s.
  void evaluate_basis(const Vec& x, Vec& f, Vec& df, Vec& ddf, Vec& p, Vec& dp, Vec& ddp,
                      bool& clamped) const;

  ValueBasis basis_;
  Vec w_;
  std::string tag_;
};

struct ValueSample {
  Vec x;
  double value = 0.0;
};

struct ValueFitReport {
  double train_rmse = 0.0;
  double cv_rmse = 0.0;  ///< k-fold cross-validated
  int folds = 0;
  int samples = 0;
  bool converged = false;
};

/// Least-squares weights with ridge penalty `ridge` (per sample), plus
/// `folds`-fold cross-validation (0 or 1: none) of the same fit.
PeriodicValueFunction fit_value_function(const std::vector<ValueSample>& samples,
                                         const ValueBasis& basis, const std::string& dynamics_tag,
                                         double ridge, int folds, ValueFitReport* report);

}  // namespace lookahead
