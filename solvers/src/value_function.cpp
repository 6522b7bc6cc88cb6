#include <lookahead/solvers/value_function.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/hash.hpp>

namespace lookahead {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

constexpr const char* kMagic = "lookahead-value-function";
// 2 added the basis-version line; a version-1 file's basis is version 1.
constexpr int kFormatVersion = 2;

// The version of each basis' definition (knots, ranges, function order): a
// file's weights mean something only for the definition they were fitted on.
constexpr int kBasisVersion = 1;

std::string basis_definition(ValueBasisKind kind) {
  switch (kind) {
    case ValueBasisKind::BSpline:
      return "uniform cubic B-splines, periodic over 2 pi in theta, over [-1, 1] in "
             "thetadot / speed_scale";
    case ValueBasisKind::Grid:
      return "node values from theta = -pi and thetadot = -speed_scale, Catmull-Rom cubic "
             "between them";
    case ValueBasisKind::FourierLegendre:
      break;
  }
  return "Fourier series in theta times Legendre polynomials in thetadot / speed_scale";
}

// The whole text as a finite decimal number (the %.17g the file is written in).
bool parse_finite(const std::string& text, double& v) {
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, ec] = std::from_chars(first, last, v, std::chars_format::general);
  return first != last && ec == std::errc() && end == last && std::isfinite(v);
}

}  // namespace

std::string to_string(ValueBasisKind kind) {
  switch (kind) {
    case ValueBasisKind::FourierLegendre:
      return "fourier-legendre";
    case ValueBasisKind::BSpline:
      return "bspline";
    case ValueBasisKind::Grid:
      return "grid";
  }
  return "unknown";
}

ValueBasisKind parse_value_basis_kind(const std::string& text, const std::string& field) {
  if (text == "fourier-legendre") return ValueBasisKind::FourierLegendre;
  if (text == "bspline") return ValueBasisKind::BSpline;
  if (text == "grid") return ValueBasisKind::Grid;
  throw make_error(field, " = '", text, "' (valid: fourier-legendre, bspline, grid)");
}

void ValueBasis::validate() const {
  if (fourier_order < 0 || fourier_order > 50)
    throw make_error("ValueBasis: fourier_order = ", fourier_order, " must be in [0, 50]");
  if (poly_degree < 0 || poly_degree > 50)
    throw make_error("ValueBasis: poly_degree = ", poly_degree, " must be in [0, 50]");
  if (!(speed_scale > 0) || !std::isfinite(speed_scale))
    throw make_error("ValueBasis: speed_scale = ", speed_scale, " must be > 0");
  if (kind == ValueBasisKind::Grid) {
    if (theta_cells < 4 || theta_cells > 4096)
      throw make_error("ValueBasis: theta_cells = ", theta_cells, " must be in [4, 4096] (grid)");
    if (speed_cells < 2 || speed_cells > 4096)
      throw make_error("ValueBasis: speed_cells = ", speed_cells, " must be in [2, 4096] (grid)");
    if (static_cast<long long>(theta_cells) * (speed_cells + 1) > kMaxGridWeights)
      throw make_error("ValueBasis: a grid of ", theta_cells, " x ", speed_cells + 1,
                       " nodes is more than ", kMaxGridWeights, " weights");
    return;
  }
  if (theta_cells < 4 || theta_cells > 512)
    throw make_error("ValueBasis: theta_cells = ", theta_cells, " must be in [4, 512]");
  if (speed_cells < 1 || speed_cells > 512)
    throw make_error("ValueBasis: speed_cells = ", speed_cells, " must be in [1, 512]");
}

namespace {

// The four uniform cubic B-spline pieces at t in [0, 1).
void cubic_values(double t, double b[4]) {
  const double t2 = t * t, t3 = t2 * t, u = 1.0 - t;
  b[0] = u * u * u / 6;
  b[1] = (3 * t3 - 6 * t2 + 4) / 6;
  b[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6;
  b[3] = t3 / 6;
}

// The same pieces and their first two derivatives in t.
void cubic_pieces(double t, Vec& b, Vec& db, Vec& ddb) {
  const double t2 = t * t, u = 1.0 - t;
  b.resize(4);
  db.resize(4);
  ddb.resize(4);
  cubic_values(t, b.data());
  db << -u * u / 2, 1.5 * t2 - 2 * t, -1.5 * t2 + t + 0.5, t2 / 2;
  ddb << u, 3 * t - 2, -3 * t + 1, t;
}

// The four Catmull-Rom weights of nodes i - 1 .. i + 2 at t in [0, 1) past
// node i (they interpolate: t = 0 gives node i alone).
void catmull_rom_values(double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
}

// Where x falls in a Grid: the node i below in angle (wrapped) and j below
// in speed (clamped to the grid), the fractions past them, and whether the
// speed was clamped.
struct GridCell {
  int i, j;
  double ta, ts;
  bool clamped;
};
GridCell grid_cell(const ValueBasis& b, double theta, double speed) {
  const int nt = b.theta_cells, ns = b.speed_cells;
  double a = std::fmod((theta + kTwoPi / 2) / kTwoPi * nt, nt);
  if (a < 0) a += nt;
  const int i = std::min(static_cast<int>(std::floor(a)), nt - 1);
  const double raw = speed / b.speed_scale;
  const double sa = (std::clamp(raw, -1.0, 1.0) + 1.0) / 2.0 * ns;
  const int j = std::min(static_cast<int>(std::floor(sa)), ns - 1);
  return {i, j, a - i, sa - j, raw < -1.0 || raw > 1.0};
}

}  // namespace

PeriodicValueFunction::PeriodicValueFunction(ValueBasis basis, Vec weights, std::string tag)
    : basis_(basis), w_(std::move(weights)), tag_(std::move(tag)) {
  basis_.validate();
  if (w_.size() != basis_.size())
    throw make_error("PeriodicValueFunction: ", w_.size(), " weights, the basis has ",
                     basis_.size());
  if (!w_.allFinite()) throw Error("PeriodicValueFunction: weights must be finite");
  if (tag_.find('\n') != std::string::npos)
    throw Error("PeriodicValueFunction: the dynamics tag must be one line");
}

void PeriodicValueFunction::evaluate_basis(const Vec& x, Vec& f, Vec& df, Vec& ddf, Vec& p, Vec& dp,
                                           Vec& ddp, bool& clamped, int* f_index,
                                           int* p_index) const {
  if (x.size() != 2)
    throw make_error("PeriodicValueFunction: state has ", x.size(),
                     " entries, expected 2 (theta, thetadot)");
  if (basis_.kind == ValueBasisKind::BSpline) {
    const int nt = basis_.theta_cells, ns = basis_.speed_cells;
    double a = std::fmod(x(0) / kTwoPi * nt, nt);
    if (a < 0) a += nt;
    const int i = std::min(static_cast<int>(std::floor(a)), nt - 1);
    cubic_pieces(a - i, f, df, ddf);
    df *= nt / kTwoPi;
    ddf *= (nt / kTwoPi) * (nt / kTwoPi);
    const double raw = x(1) / basis_.speed_scale;
    clamped = raw < -1.0 || raw > 1.0;
    const double sa = (std::clamp(raw, -1.0, 1.0) + 1.0) / 2.0 * ns;
    const int j = std::min(static_cast<int>(std::floor(sa)), ns - 1);
    cubic_pieces(sa - j, p, dp, ddp);
    dp *= ns / 2.0;  // per unit of s
    ddp *= (ns / 2.0) * (ns / 2.0);
    for (int q = 0; q < 4; ++q) {
      f_index[q] = ((i - 1 + q) % nt + nt) % nt;
      p_index[q] = j + q;
    }
    return;
  }
  const int M = basis_.fourier_order, K = basis_.poly_degree;
  f.resize(2 * M + 1);
  df.resize(2 * M + 1);
  ddf.resize(2 * M + 1);
  f(0) = 1.0;
  df(0) = ddf(0) = 0.0;
  for (int m = 1; m <= M; ++m) {
    const double c = std::cos(m * x(0)), s = std::sin(m * x(0));
    f(2 * m - 1) = c;
    df(2 * m - 1) = -m * s;
    ddf(2 * m - 1) = -m * m * c;
    f(2 * m) = s;
    df(2 * m) = m * c;
    ddf(2 * m) = -m * m * s;
  }
  const double raw = x(1) / basis_.speed_scale;
  clamped = raw < -1.0 || raw > 1.0;
  const double s = std::clamp(raw, -1.0, 1.0);
  p.resize(K + 1);
  dp.resize(K + 1);
  ddp.resize(K + 1);
  // Legendre recurrences for P_k and its derivatives.
  p(0) = 1.0;
  dp(0) = ddp(0) = 0.0;
  if (K >= 1) {
    p(1) = s;
    dp(1) = 1.0;
    ddp(1) = 0.0;
  }
  for (int n = 1; n < K; ++n) {
    p(n + 1) = ((2 * n + 1) * s * p(n) - n * p(n - 1)) / (n + 1);
    dp(n + 1) = dp(n - 1) + (2 * n + 1) * p(n);
    ddp(n + 1) = ddp(n - 1) + (2 * n + 1) * dp(n);
  }
}

namespace {

// Weight index of (angle function j, speed function k) for either basis.
struct BasisIndex {
  int columns;  // speed functions per angle function
  const int* f_index;
  const int* p_index;
  int operator()(int j, int k) const {
    return (f_index ? f_index[j] : j) * columns + (p_index ? p_index[k] : k);
  }
};

// Speed functions per angle function: the stride of the weights.
int columns(const ValueBasis& b) {
  switch (b.kind) {
    case ValueBasisKind::BSpline:
      return b.speed_cells + 3;
    case ValueBasisKind::Grid:
      return b.speed_cells + 1;
    case ValueBasisKind::FourierLegendre:
      break;
  }
  return b.poly_degree + 1;
}

}  // namespace

void PeriodicValueFunction::features(const Vec& x, Vec& phi) const {
  if (basis_.kind == ValueBasisKind::Grid)
    throw Error(
        "PeriodicValueFunction: a grid value has no features (its weights are node values, "
        "limited between neighbours, not a linear fit)");
  Vec f, df, ddf, p, dp, ddp;
  bool clamped = false;
  int fi[4], pi[4];
  const bool local = basis_.kind != ValueBasisKind::FourierLegendre;
  evaluate_basis(x, f, df, ddf, p, dp, ddp, clamped, fi, pi);
  phi.setZero(basis_.size());
  const BasisIndex at{columns(basis_), local ? fi : nullptr, local ? pi : nullptr};
  for (Eigen::Index j = 0; j < f.size(); ++j)
    for (Eigen::Index k = 0; k < p.size(); ++k)
      phi(at(static_cast<int>(j), static_cast<int>(k))) += f(j) * p(k);
}

double PeriodicValueFunction::value(const Vec& x) const {
  if (basis_.kind == ValueBasisKind::BSpline && x.size() == 2) {
    // 16 active weights, no allocation: searches call this at every leaf.
    const int nt = basis_.theta_cells, ns = basis_.speed_cells, nc = ns + 3;
    double a = std::fmod(x(0) / kTwoPi * nt, nt);
    if (a < 0) a += nt;
    const int i = std::min(static_cast<int>(std::floor(a)), nt - 1);
    const double sa = (std::clamp(x(1) / basis_.speed_scale, -1.0, 1.0) + 1.0) / 2.0 * ns;
    const int j = std::min(static_cast<int>(std::floor(sa)), ns - 1);
    double f[4], p[4];
    cubic_values(a - i, f);
    cubic_values(sa - j, p);
    double v = 0.0;
    for (int q = 0; q < 4; ++q) {
      const int row = ((i - 1 + q) % nt + nt) % nt;
      for (int r = 0; r < 4; ++r) v += f[q] * p[r] * w_(row * nc + j + r);
    }
    return v;
  }
  if (basis_.kind == ValueBasisKind::Grid) {
    if (x.size() != 2)
      throw make_error("PeriodicValueFunction: state has ", x.size(),
                       " entries, expected 2 (theta, thetadot)");
    return grid_value(x(0), x(1));
  }
  Vec phi;
  features(x, phi);
  return w_.dot(phi);
}

void PeriodicValueFunction::derivatives(const Vec& x, TerminalDerivatives& d) const {
  if (basis_.kind == ValueBasisKind::Grid) {
    grid_derivatives(x, d);
    return;
  }
  Vec f, df, ddf, p, dp, ddp;
  bool clamped = false;
  int fi[4], pi[4];
  const bool local = basis_.kind != ValueBasisKind::FourierLegendre;
  evaluate_basis(x, f, df, ddf, p, dp, ddp, clamped, fi, pi);
  const BasisIndex at{columns(basis_), local ? fi : nullptr, local ? pi : nullptr};
  const double inv = clamped ? 0.0 : 1.0 / basis_.speed_scale;
  double v = 0, vt = 0, vw = 0, vtt = 0, vtw = 0, vww = 0;
  for (Eigen::Index j = 0; j < f.size(); ++j)
    for (Eigen::Index k = 0; k < p.size(); ++k) {
      const double w = w_(at(static_cast<int>(j), static_cast<int>(k)));
      v += w * f(j) * p(k);
      vt += w * df(j) * p(k);
      vw += w * f(j) * dp(k) * inv;
      vtt += w * ddf(j) * p(k);
      vtw += w * df(j) * dp(k) * inv;
      vww += w * f(j) * ddp(k) * inv * inv;
    }
  d.value = v;
  d.lx = Vec{{vt, vw}};
  Mat H(2, 2);
  H << vtt, vtw, vtw, vww;
  // A fitted V is not convex everywhere; iLQR's backward pass wants a PSD
  // terminal Hessian, so negative curvature is dropped (Gauss-Newton style).
  const Eigen::SelfAdjointEigenSolver<Mat> eig(H);
  const Vec lambda = eig.eigenvalues().cwiseMax(0.0);
  d.lxx = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
}

double PeriodicValueFunction::grid_value(double theta, double speed) const {
  // 16 nodes, no allocation: MPC evaluates it nine times per derivative.
  const int nt = basis_.theta_cells, ns = basis_.speed_cells, nc = ns + 1;
  const GridCell c = grid_cell(basis_, theta, speed);
  double f[4], p[4];
  catmull_rom_values(c.ta, f);
  catmull_rom_values(c.ts, p);
  double v = 0.0;
  for (int q = 0; q < 4; ++q) {
    const int row = ((c.i - 1 + q) % nt + nt) % nt;
    double along = 0.0;
    for (int r = 0; r < 4; ++r) along += p[r] * w_(row * nc + std::clamp(c.j - 1 + r, 0, ns));
    v += f[q] * along;
  }
  // Limited to the four surrounding nodes, as the DP's backups were: an
  // overshoot below them at a cliff would be a dip no state has.
  const int i1 = (c.i + 1) % nt, j1 = std::min(c.j + 1, ns);
  const double c00 = w_(c.i * nc + c.j), c01 = w_(c.i * nc + j1), c10 = w_(i1 * nc + c.j),
               c11 = w_(i1 * nc + j1);
  return std::clamp(v, std::min({c00, c01, c10, c11}), std::max({c00, c01, c10, c11}));
}

void PeriodicValueFunction::grid_derivatives(const Vec& x, TerminalDerivatives& d) const {
  if (x.size() != 2)
    throw make_error("PeriodicValueFunction: state has ", x.size(),
                     " entries, expected 2 (theta, thetadot)");
  // Central differences over kGridDerivativeNodes node spacings: the limited
  // interpolant is only piecewise smooth, and iLQR's quadratic model of V
  // should hold over its steps, not within one cell.
  const double h[2] = {kGridDerivativeNodes * kTwoPi / basis_.theta_cells,
                       kGridDerivativeNodes * 2.0 * basis_.speed_scale / basis_.speed_cells};
  if (!x.allFinite()) throw Error("PeriodicValueFunction: state is not finite");
  const auto at = [&](double a, double b) { return grid_value(x(0) + a, x(1) + b); };
  const double v = at(0, 0);
  const double tp = at(h[0], 0), tm = at(-h[0], 0), sp = at(0, h[1]), sm = at(0, -h[1]);
  d.value = v;
  d.lx = Vec{{(tp - tm) / (2 * h[0]), (sp - sm) / (2 * h[1])}};
  const double a = (tp - 2 * v + tm) / (h[0] * h[0]), c = (sp - 2 * v + sm) / (h[1] * h[1]);
  const double b =
      (at(h[0], h[1]) - at(h[0], -h[1]) - at(-h[0], h[1]) + at(-h[0], -h[1])) / (4 * h[0] * h[1]);
  // The PSD projection of [a b; b c] in closed form: keep the larger
  // eigenvalue's part when the smaller is negative.
  const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
  const double l1 = mean + radius, l2 = mean - radius;
  d.lxx.resize(2, 2);
  if (l2 >= 0) {
    d.lxx << a, b, b, c;
  } else if (l1 <= 0) {
    d.lxx.setZero();
  } else {
    // Eigenvector of l1: (b, l1 - a) or (l1 - c, b), whichever is longer.
    double e0 = b, e1 = l1 - a;
    if (std::hypot(e0, e1) < std::hypot(l1 - c, b)) e0 = l1 - c, e1 = b;
    const double n2 = e0 * e0 + e1 * e1;
    const double s = n2 > 0 ? l1 / n2 : 0.0;
    d.lxx << s * e0 * e0, s * e0 * e1, s * e0 * e1, s * e1 * e1;
  }
}

std::string PeriodicValueFunction::to_text() const {
  const bool spline = basis_.kind != ValueBasisKind::FourierLegendre;
  std::ostringstream body;
  body << kMagic << " " << kFormatVersion << "\n"
       << "dynamics " << tag_ << "\n"
       << "basis " << to_string(basis_.kind) << " "
       << (spline ? basis_.theta_cells : basis_.fourier_order) << " "
       << (spline ? basis_.speed_cells : basis_.poly_degree) << " "
       << format_number(basis_.speed_scale) << "\n"
       << "basis-version " << kBasisVersion << "\n"
       << "weights " << w_.size() << "\n";
  for (Eigen::Index i = 0; i < w_.size(); ++i) body << format_number(w_(i)) << "\n";
  const std::string text = body.str();
  return text + "checksum " + std::to_string(fnv1a64(text)) + "\n";
}

void PeriodicValueFunction::save(const std::string& path) const {
  write_file_atomic(path, to_text());
}

PeriodicValueFunction PeriodicValueFunction::load(const std::string& path,
                                                  const std::string& expected_tag) {
  const auto fail = [&path](const std::string& why) {
    return make_error("value file '", path, "': ", why);
  };
  std::string text;
  try {
    text = read_text_file(path, kMaxValueFileBytes);
  } catch (const Error& e) {
    throw fail(e.what());
  }
  const auto at = text.rfind("checksum ");
  if (at == std::string::npos) throw fail("truncated (no checksum line)");
  const std::string body = text.substr(0, at);
  std::uint64_t stored = 0;
  try {
    stored = std::stoull(text.substr(at + 9));
  } catch (const std::exception&) {
    throw fail("damaged checksum line");
  }
  if (stored != fnv1a64(body)) throw fail("checksum mismatch (the file is damaged)");
  std::istringstream in(body);
  std::string magic, word, tag_line;
  int version = 0;
  if (!(in >> magic >> version) || magic != kMagic) throw fail("not a lookahead value file");
  if (version < 1 || version > kFormatVersion)
    throw fail("format version " + std::to_string(version) + ", this build reads 1 to " +
               std::to_string(kFormatVersion));
  in >> word;
  std::getline(in, tag_line);
  if (word != "dynamics") throw fail("missing the dynamics line");
  const std::string tag = tag_line.empty() ? tag_line : tag_line.substr(1);
  if (!expected_tag.empty() && tag != expected_tag)
    throw fail("fitted for '" + tag + "', expected '" + expected_tag + "'");
  ValueBasis b;
  std::string kind, scale;
  int n1 = 0, n2 = 0;
  if (!(in >> word >> kind >> n1 >> n2 >> scale) || word != "basis") throw fail("bad basis line");
  try {
    b.kind = parse_value_basis_kind(kind, "basis");
  } catch (const Error&) {
    throw fail("bad basis line");
  }
  const bool spline = b.kind != ValueBasisKind::FourierLegendre;
  (spline ? b.theta_cells : b.fourier_order) = n1;
  (spline ? b.speed_cells : b.poly_degree) = n2;
  if (!parse_finite(scale, b.speed_scale))
    throw fail("bad basis line: speed scale '" + scale + "' is not a finite number");
  try {
    b.validate();
  } catch (const Error& e) {
    throw fail(e.what());
  }
  int basis_version = 1;
  if (version >= 2 && (!(in >> word >> basis_version) || word != "basis-version"))
    throw fail("missing the basis-version line");
  if (basis_version != kBasisVersion)
    throw fail(to_string(b.kind) + " basis version " + std::to_string(basis_version) +
               ", this build evaluates version " + std::to_string(kBasisVersion) + " (" +
               basis_definition(b.kind) + "); fit the value again with this build");
  Eigen::Index n = 0;
  if (!(in >> word >> n) || word != "weights" || n != b.size())
    throw fail("weight count does not match the basis");
  Vec w(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::string v;
    if (!(in >> v)) throw fail("truncated weights");
    if (!parse_finite(v, w(i)))
      throw fail("weight " + std::to_string(i + 1) + " '" + v + "' is not a finite number");
  }
  return PeriodicValueFunction(b, w, tag);
}

namespace {

// The penalty's rows: the identity (ridge) or, for B-splines, second
// differences along the angle (periodic) and along the speed.
Eigen::SparseMatrix<double> penalty_rows(const ValueBasis& basis) {
  std::vector<Eigen::Triplet<double>> t;
  int row = 0;
  if (basis.kind != ValueBasisKind::FourierLegendre) {
    const int nt = basis.theta_cells, nc = columns(basis);
    for (int i = 0; i < nt; ++i)
      for (int j = 0; j < nc; ++j, ++row) {
        t.emplace_back(row, ((i + nt - 1) % nt) * nc + j, 1.0);
        t.emplace_back(row, i * nc + j, -2.0);
        t.emplace_back(row, ((i + 1) % nt) * nc + j, 1.0);
      }
    for (int i = 0; i < nt; ++i)
      for (int j = 1; j + 1 < nc; ++j, ++row) {
        t.emplace_back(row, i * nc + j - 1, 1.0);
        t.emplace_back(row, i * nc + j, -2.0);
        t.emplace_back(row, i * nc + j + 1, 1.0);
      }
  } else {
    for (; row < basis.size(); ++row) t.emplace_back(row, row, 1.0);
  }
  Eigen::SparseMatrix<double> D(row, basis.size());
  D.setFromTriplets(t.begin(), t.end());  // sums duplicates (few angle cells)
  return D;
}

}  // namespace

void ValueFitOptions::validate() const {
  if (!(ridge >= 0) || !std::isfinite(ridge))
    throw make_error("ValueFitOptions: ridge = ", ridge, " must be >= 0");
  if (folds < 0 || folds > 1000)
    throw make_error("ValueFitOptions: folds = ", folds, " must be in [0, 1000]");
  if (!(expectile > 0) || expectile > 0.5)
    throw make_error("ValueFitOptions: expectile = ", expectile, " must be in (0, 0.5]");
  if (expectile_rounds < 0 || expectile_rounds > 100)
    throw make_error("ValueFitOptions: expectile_rounds = ", expectile_rounds,
                     " must be in [0, 100]");
}

PeriodicValueFunction fit_value_function(const std::vector<ValueSample>& samples,
                                         const ValueBasis& basis, const std::string& tag,
                                         double ridge, int folds, ValueFitReport* report) {
  ValueFitOptions o;
  o.ridge = ridge;
  o.folds = folds;
  return fit_value_function(samples, basis, tag, o, report);
}

PeriodicValueFunction fit_value_function(const std::vector<ValueSample>& samples,
                                         const ValueBasis& basis, const std::string& tag,
                                         const ValueFitOptions& options, ValueFitReport* report) {
  basis.validate();
  options.validate();
  if (basis.kind == ValueBasisKind::Grid)
    throw Error(
        "fit_value_function: a grid basis is not fitted (its weights are the node values, e.g. "
        "a grid DP's; see fit_pendulum_terminal_value)");
  const double ridge = options.ridge;
  const int folds = options.folds;
  const bool asymmetric = options.expectile < 0.5 && options.expectile_rounds > 0;
  const int n = static_cast<int>(samples.size()), nf = basis.size();
  if (n < nf) throw make_error("fit_value_function: ", n, " samples for ", nf, " basis functions");
  for (int i = 0; i < n; ++i) {
    const ValueSample& s = samples[static_cast<std::size_t>(i)];
    if (!std::isfinite(s.value))
      throw make_error("fit_value_function: sample ", i, " has value ", s.value,
                       " (must be finite)");
    if (!(s.weight > 0) || !std::isfinite(s.weight))
      throw make_error("fit_value_function: sample ", i, " has weight ", s.weight,
                       " (must be finite and > 0)");
  }
  const PeriodicValueFunction shape(basis, Vec::Zero(nf), tag);
  // The features, sparse: a B-spline row has 16 non-zeros whatever the basis
  // size, so the fit scales to fine grids (DP targets, thousands of weights).
  std::vector<Eigen::Triplet<double>> entries;
  Vec y(n);
  Vec phi;
  for (int i = 0; i < n; ++i) {
    shape.features(samples[static_cast<std::size_t>(i)].x, phi);
    for (int k = 0; k < nf; ++k)
      if (phi(k) != 0.0) entries.emplace_back(i, k, phi(k));
    y(i) = samples[static_cast<std::size_t>(i)].value;
  }
  Eigen::SparseMatrix<double> Phi(n, nf);
  Phi.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SparseMatrix<double> D = penalty_rows(basis);
  const Eigen::SparseMatrix<double> DtD = Eigen::SparseMatrix<double>(D.transpose()) * D;
  // The fit is linear: min |Phi_use w - y_use|^2 + ridge m |D w|^2, solved by
  // sparse Cholesky (LDL^T) of its normal equations.
  // The expectile's factor per sample (1 for least squares).
  std::vector<double> side(static_cast<std::size_t>(n), 1.0);
  const auto solve = [&](const std::vector<int>& use, bool* ok) {
    const int m = static_cast<int>(use.size());
    // Rows `use`, each scaled by the square root of its sample's weight.
    Eigen::SparseMatrix<double> select(m, n);
    std::vector<Eigen::Triplet<double>> sel;
    double total_weight = 0.0;
    for (int i = 0; i < m; ++i) {
      const auto k = static_cast<std::size_t>(use[static_cast<std::size_t>(i)]);
      const double wi = samples[k].weight * side[k];
      sel.emplace_back(i, use[static_cast<std::size_t>(i)], std::sqrt(wi));
      total_weight += wi;
    }
    select.setFromTriplets(sel.begin(), sel.end());
    const Eigen::SparseMatrix<double> A = select * Phi;
    const Eigen::SparseMatrix<double> At = A.transpose();
    Eigen::SparseMatrix<double> N = At * A;
    if (ridge > 0) N += (ridge * total_weight) * DtD;
    const Vec b = At * (select * y);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(N);
    Vec w = ldlt.info() == Eigen::Success ? Vec(ldlt.solve(b)) : Vec::Zero(nf);
    *ok = ldlt.info() == Eigen::Success && w.allFinite();
    if (!*ok) w.setZero();
    return w;
  };
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  // An expectile by reweighting: each round weighs every sample by the side
  // of the previous fit it lies on.
  const auto fit = [&](const std::vector<int>& use, bool* ok) {
    std::fill(side.begin(), side.end(), 1.0);
    Vec w = solve(use, ok);
    for (int r = 0; asymmetric && *ok && r < options.expectile_rounds; ++r) {
      const Vec predicted = Phi * w;
      for (int i : use)
        side[static_cast<std::size_t>(i)] =
            predicted(i) > y(i) ? 1.0 - options.expectile : options.expectile;
      w = solve(use, ok);
    }
    return w;
  };
  bool ok = false;
  const Vec w = fit(all, &ok);
  if (!ok)
    throw make_error("fit_value_function: the least-squares problem is singular (", n,
                     " samples for ", nf, " weights, ridge ", ridge,
                     "): samples leave weights undetermined; use a ridge > 0 or more samples");
  if (report) {
    report->samples = n;
    report->converged = ok;
    report->train_rmse = std::sqrt((Phi * w - y).squaredNorm() / n);
    report->folds = folds > 1 ? folds : 0;
    if (folds > 1) {
      double sq = 0.0;
      for (int f = 0; f < folds; ++f) {
        std::vector<int> train, test;
        for (int i = 0; i < n; ++i) (i % folds == f ? test : train).push_back(i);
        bool fold_ok = false;
        const Vec wf = fit(train, &fold_ok);
        const Vec predicted = Phi * wf;
        for (int i : test) sq += std::pow(predicted(i) - y(i), 2);
      }
      report->cv_rmse = std::sqrt(sq / n);
    }
  }
  return PeriodicValueFunction(basis, w, tag);
}

}  // namespace lookahead
