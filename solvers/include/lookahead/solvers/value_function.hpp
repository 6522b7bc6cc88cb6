#pragma once
/// \file
/// A smooth cost-to-go V(theta, thetadot) for pendulum-like states, periodic
/// in the angle, linear in its weights over one of two bases of the angle and
/// the scaled speed s = clamp(thetadot / speed_scale, -1, 1):
///
///  * "fourier-legendre": a Fourier series in theta times Legendre
///    polynomials in s, V = sum_jk w_jk f_j(theta) P_k(s) with
///    f = (1, cos theta, sin theta, ..., cos M theta, sin M theta) — global,
///    few weights, but it rounds off the cliffs of the true cost-to-go (where
///    a state stops being catchable without a swing);
///  * "bspline": uniform cubic B-splines, periodic in theta (theta_cells
///    cells over 2 pi) times clamped in s (speed_cells cells over [-1, 1]):
///    local support, C2, so it follows those cliffs; fitted with a
///    second-difference smoothness penalty instead of a ridge, which fills
///    cells without samples smoothly;
///  * "grid": node values on a regular grid (theta_cells angles over 2 pi,
///    periodic, times speed_cells + 1 speeds over [-speed_scale,
///    speed_scale]), Catmull-Rom cubic between them limited to the range of
///    the four surrounding nodes — the interpolant pendulum_dp_value's
///    backups use, so a grid DP of the cost-to-go is this value exactly, its
///    cliffs as sharp as its nodes (fit_pendulum_terminal_value). Not fitted:
///    the weights are the node values.
///
/// fitted by least squares least squares to cost-to-go samples, used as a
/// TerminalCost (value, gradient and a Hessian clipped to be positive
/// semidefinite, which iLQR needs), and saved in a versioned file that
/// records which dynamics it was fitted for.

#include <cstddef>
#include <string>
#include <vector>

#include <lookahead/solvers/cost.hpp>

namespace lookahead {

/// Which of the two bases above.
enum class ValueBasisKind {
  FourierLegendre,  ///< "fourier-legendre"
  BSpline,          ///< "bspline"
  Grid,             ///< "grid"
};
/// "fourier-legendre", "bspline" or "grid" (also the basis line of the value file).
std::string to_string(ValueBasisKind kind);
/// The names of to_string; otherwise throws Error "<field> = '<text>'
/// (valid: fourier-legendre, bspline, grid)".
ValueBasisKind parse_value_basis_kind(const std::string& text, const std::string& field);

struct ValueBasis {
  int fourier_order = 4;     ///< M (FourierLegendre)
  int poly_degree = 6;       ///< K (FourierLegendre)
  double speed_scale = 8.0;  ///< thetadot mapped to [-1, 1] by this
  ValueBasisKind kind = ValueBasisKind::FourierLegendre;
  /// BSpline: cells over 2 pi (4 to 512); Grid: angle nodes, node i at
  /// -pi + 2 pi i / theta_cells (4 to 4096).
  int theta_cells = 24;
  /// BSpline: cells over [-1, 1] (1 to 512); Grid: intervals between the
  /// speed nodes, node j at speed_scale (-1 + 2 j / speed_cells) (2 to 4096).
  int speed_cells = 16;
  /// The most weights of a Grid (a 2048 x 1025 grid; its file is about 50 MB).
  static constexpr int kMaxGridWeights = 2100000;
  int size() const {
    switch (kind) {
      case ValueBasisKind::BSpline:
        return theta_cells * (speed_cells + 3);
      case ValueBasisKind::Grid:
        return theta_cells * (speed_cells + 1);
      case ValueBasisKind::FourierLegendre:
        break;
    }
    return (2 * fourier_order + 1) * (poly_degree + 1);
  }
  void validate() const;  ///< throws Error naming the field
};

class PeriodicValueFunction final : public TerminalCost {
 public:
  /// `dynamics_tag` names what it was fitted for (e.g. "Pendulum-v1 dt=0.05");
  /// weights has basis.size() entries.
  PeriodicValueFunction(ValueBasis basis, Vec weights, std::string dynamics_tag);

  double value(const Vec& x) const override;
  /// Exact gradient; Hessian projected onto the positive semidefinite cone.
  /// Grid: gradient and Hessian by central differences over
  /// kGridDerivativeNodes node spacings (the interpolant is only piecewise
  /// smooth; iLQR's quadratic model should hold over its steps), projected
  /// the same way.
  void derivatives(const Vec& x, TerminalDerivatives& d) const override;
  /// The basis functions at x (basis.size() entries). Error for a Grid,
  /// whose limited interpolation is not linear in its weights.
  void features(const Vec& x, Vec& phi) const;
  /// Grid: derivatives are central differences over this many node
  /// spacings along each axis (see derivatives()).
  static constexpr double kGridDerivativeNodes = 2.0;

  const ValueBasis& basis() const { return basis_; }
  const Vec& weights() const { return w_; }
  const std::string& dynamics_tag() const { return tag_; }

  /// The largest value file load reads (the biggest grid, kMaxGridWeights
  /// nodes, is about 50 MB).
  static constexpr std::size_t kMaxValueFileBytes = std::size_t{64} << 20;
  /// The value file's text: versioned, %.17g numbers, FNV-1a checksum.
  std::string to_text() const;
  /// to_text() written atomically.
  void save(const std::string& path) const;
  /// Throws Error naming the file when it is missing, a directory, larger
  /// than kMaxValueFileBytes, damaged (checksum, truncation, a number that is
  /// not finite decimal text), of another format version, or fitted for
  /// other dynamics than `expected_tag` (empty: accept any).
  static PeriodicValueFunction load(const std::string& path, const std::string& expected_tag = "");

 private:
  // f_j and its first two derivatives in theta; P_k(s) and two derivatives in s.
  // For BSpline, f holds the 4 active periodic splines (their indices in
  // f_index) and p the 4 active speed splines (p_index), derivatives in the
  // raw theta and thetadot. Not for Grid (value and grid_derivatives).
  void evaluate_basis(const Vec& x, Vec& f, Vec& df, Vec& ddf, Vec& p, Vec& dp, Vec& ddp,
                      bool& clamped, int* f_index = nullptr, int* p_index = nullptr) const;

  double grid_value(double theta, double speed) const;
  void grid_derivatives(const Vec& x, TerminalDerivatives& d) const;

  ValueBasis basis_;
  Vec w_;
  std::string tag_;
};

struct ValueSample {
  Vec x;
  double value = 0.0;
  /// Its weight in the fit (> 0): exact costs along solved trajectories can
  /// outweigh grid values that smear the cliffs.
  double weight = 1.0;
};

struct ValueFitReport {
  double train_rmse = 0.0;
  double cv_rmse = 0.0;  ///< k-fold cross-validated
  int folds = 0;
  int samples = 0;
  bool converged = false;
};

/// How fit_value_function fits.
struct ValueFitOptions {
  /// Penalty per unit of sample weight: for "bspline" on the second
  /// differences of the weights along both axes, else on the weights.
  double ridge = 1e-6;
  int folds = 0;  ///< k-fold cross-validation of the same fit (0 or 1: none)
  /// 0.5: least squares. Below 0.5, an expectile: a fit above a sample
  /// weighs (1 - expectile), one below it `expectile` (iteratively
  /// reweighted, `expectile_rounds` refits). The cost-to-go is a minimum of
  /// smooth branches (swing one way, the other, once more); a smooth fit
  /// rounds each concave kink from above — exactly where optimal swing-ups
  /// ride — and a low expectile keeps it nearer the lower envelope.
  double expectile = 0.5;
  int expectile_rounds = 6;
  /// Throws Error naming the field.
  void validate() const;
};

/// Weights minimising the sum of each sample's weight times its squared
/// error plus the penalty, solved as sparse normal equations (a B-spline row
/// has 16 non-zeros whatever the basis size, so thousands of weights fit in
/// seconds); the RMSEs in `report` (may be null) are unweighted. Error for a
/// sample whose value or weight is not finite (or weight <= 0), fewer
/// samples than weights, and a singular fit.
PeriodicValueFunction fit_value_function(const std::vector<ValueSample>& samples,
                                         const ValueBasis& basis, const std::string& dynamics_tag,
                                         const ValueFitOptions& options, ValueFitReport* report);

/// The same with least squares: penalty `ridge`, `folds`-fold cross-validation.
PeriodicValueFunction fit_value_function(const std::vector<ValueSample>& samples,
                                         const ValueBasis& basis, const std::string& dynamics_tag,
                                         double ridge, int folds, ValueFitReport* report);

}  // namespace lookahead
