#include <lookahead/solvers/value_function.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include <Eigen/Eigenvalues>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/solvers/least_squares.hpp>

namespace lookahead {

namespace {

constexpr const char* kMagic = "lookahead-value-function";
constexpr int kFormatVersion = 1;

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

void ValueBasis::validate() const {
  if (fourier_order < 0 || fourier_order > 50)
    throw make_error("ValueBasis: fourier_order = ", fourier_order, " must be in [0, 50]");
  if (poly_degree < 0 || poly_degree > 50)
    throw make_error("ValueBasis: poly_degree = ", poly_degree, " must be in [0, 50]");
  if (!(speed_scale > 0) || !std::isfinite(speed_scale))
    throw make_error("ValueBasis: speed_scale = ", speed_scale, " must be > 0");
}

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
                                           Vec& ddp, bool& clamped) const {
  if (x.size() != 2)
    throw make_error("PeriodicValueFunction: state has ", x.size(),
                     " entries, expected 2 (theta, thetadot)");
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

void PeriodicValueFunction::features(const Vec& x, Vec& phi) const {
  Vec f, df, ddf, p, dp, ddp;
  bool clamped = false;
  evaluate_basis(x, f, df, ddf, p, dp, ddp, clamped);
  phi.resize(basis_.size());
  const int K1 = basis_.poly_degree + 1;
  for (Eigen::Index j = 0; j < f.size(); ++j)
    for (int k = 0; k < K1; ++k) phi(j * K1 + k) = f(j) * p(k);
}

double PeriodicValueFunction::value(const Vec& x) const {
  Vec phi;
  features(x, phi);
  return w_.dot(phi);
}

void PeriodicValueFunction::derivatives(const Vec& x, TerminalDerivatives& d) const {
  Vec f, df, ddf, p, dp, ddp;
  bool clamped = false;
  evaluate_basis(x, f, df, ddf, p, dp, ddp, clamped);
  const int K1 = basis_.poly_degree + 1;
  const double inv = clamped ? 0.0 : 1.0 / basis_.speed_scale;
  double v = 0, vt = 0, vw = 0, vtt = 0, vtw = 0, vww = 0;
  for (Eigen::Index j = 0; j < f.size(); ++j)
    for (int k = 0; k < K1; ++k) {
      const double w = w_(j * K1 + k);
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

void PeriodicValueFunction::save(const std::string& path) const {
  std::ostringstream body;
  body << kMagic << " " << kFormatVersion << "\n"
       << "dynamics " << tag_ << "\n"
       << "basis fourier-legendre " << basis_.fourier_order << " " << basis_.poly_degree << " "
       << format_number(basis_.speed_scale) << "\n"
       << "weights " << w_.size() << "\n";
  for (Eigen::Index i = 0; i < w_.size(); ++i) body << format_number(w_(i)) << "\n";
  const std::string text = body.str();
  write_file_atomic(path, text + "checksum " + std::to_string(fnv1a(text)) + "\n");
}

PeriodicValueFunction PeriodicValueFunction::load(const std::string& path,
                                                  const std::string& expected_tag) {
  const std::string text = read_text_file(path);
  const auto fail = [&path](const std::string& why) {
    return make_error("value file '", path, "': ", why);
  };
  const auto at = text.rfind("checksum ");
  if (at == std::string::npos) throw fail("truncated (no checksum line)");
  const std::string body = text.substr(0, at);
  std::uint64_t stored = 0;
  try {
    stored = std::stoull(text.substr(at + 9));
  } catch (const std::exception&) {
    throw fail("damaged checksum line");
  }
  if (stored != fnv1a(body)) throw fail("checksum mismatch (the file is damaged)");
  std::istringstream in(body);
  std::string magic, word, tag_line;
  int version = 0;
  if (!(in >> magic >> version) || magic != kMagic) throw fail("not a lookahead value file");
  if (version != kFormatVersion)
    throw fail("format version " + std::to_string(version) + ", this build reads " +
               std::to_string(kFormatVersion));
  in >> word;
  std::getline(in, tag_line);
  if (word != "dynamics") throw fail("missing the dynamics line");
  const std::string tag = tag_line.empty() ? tag_line : tag_line.substr(1);
  if (!expected_tag.empty() && tag != expected_tag)
    throw fail("fitted for '" + tag + "', expected '" + expected_tag + "'");
  ValueBasis b;
  std::string kind, scale;
  if (!(in >> word >> kind >> b.fourier_order >> b.poly_degree >> scale) || word != "basis" ||
      kind != "fourier-legendre")
    throw fail("bad basis line");
  b.speed_scale = std::stod(scale);
  Eigen::Index n = 0;
  if (!(in >> word >> n) || word != "weights" || n != b.size())
    throw fail("weight count does not match the basis");
  Vec w(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::string v;
    if (!(in >> v)) throw fail("truncated weights");
    w(i) = std::stod(v);
  }
  return PeriodicValueFunction(b, w, tag);
}

PeriodicValueFunction fit_value_function(const std::vector<ValueSample>& samples,
                                         const ValueBasis& basis, const std::string& tag,
                                         double ridge, int folds, ValueFitReport* report) {
  basis.validate();
  if (!(ridge >= 0)) throw make_error("fit_value_function: ridge = ", ridge, " must be >= 0");
  const int n = static_cast<int>(samples.size()), nf = basis.size();
  if (n < nf) throw make_error("fit_value_function: ", n, " samples for ", nf, " basis functions");
  const PeriodicValueFunction shape(basis, Vec::Zero(nf), tag);
  Mat Phi(n, nf);
  Vec y(n);
  Vec phi;
  for (int i = 0; i < n; ++i) {
    shape.features(samples[i].x, phi);
    Phi.row(i) = phi.transpose();
    y(i) = samples[i].value;
  }
  // Weighted ridge least squares on the rows `use`, by Ceres.
  const auto solve = [&](const std::vector<int>& use, LeastSquaresResult* out) {
    const int m = static_cast<int>(use.size());
    const double sr = std::sqrt(ridge * m);
    LeastSquaresProblem p;
    p.num_parameters = nf;
    p.num_residuals = m + nf;
    p.evaluate = [&](const Vec& w, Vec& r, Mat* J) {
      r.resize(m + nf);
      if (J) J->setZero(m + nf, nf);
      for (int i = 0; i < m; ++i) {
        r(i) = Phi.row(use[i]).dot(w) - y(use[i]);
        if (J) J->row(i) = Phi.row(use[i]);
      }
      r.tail(nf) = sr * w;
      if (J) J->bottomRows(nf) = sr * Mat::Identity(nf, nf);
      return true;
    };
    *out = solve_least_squares(p, Vec::Zero(nf));
    return out->parameters;
  };
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  LeastSquaresResult fit;
  const Vec w = solve(all, &fit);
  if (report) {
    report->samples = n;
    report->converged = fit.converged;
    report->train_rmse = std::sqrt((Phi * w - y).squaredNorm() / n);
    report->folds = folds > 1 ? folds : 0;
    if (folds > 1) {
      double sq = 0.0;
      for (int f = 0; f < folds; ++f) {
        std::vector<int> train, test;
        for (int i = 0; i < n; ++i) (i % folds == f ? test : train).push_back(i);
        LeastSquaresResult r;
        const Vec wf = solve(train, &r);
        for (int i : test) sq += std::pow(Phi.row(i).dot(wf) - y(i), 2);
      }
      report->cv_rmse = std::sqrt(sq / n);
    }
  }
  return PeriodicValueFunction(basis, w, tag);
}

}  // namespace lookahead
