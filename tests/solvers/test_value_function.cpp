// PeriodicValueFunction: derivatives, exact recovery of a function in the
// basis, the value file (round trip and every damage case).
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <Eigen/Eigenvalues>

#include <unistd.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/solvers/value_function.hpp>

#include "../test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;
namespace fs = std::filesystem;

namespace {

PeriodicValueFunction random_value(std::uint64_t seed,
                                   const std::string& kind = "fourier-legendre") {
  ValueBasis b;
  b.fourier_order = 3;
  b.poly_degree = 4;
  b.kind = parse_value_basis_kind(kind, "kind");
  if (b.kind == ValueBasisKind::BSpline) {
    b.theta_cells = 8;
    b.speed_cells = 5;
  }
  Rng rng(seed);
  Vec w(b.size());
  for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = rng.uniform(-1, 1);
  return PeriodicValueFunction(b, w, "test dynamics");
}

}  // namespace

BOOST_AUTO_TEST_SUITE(value_function)

BOOST_AUTO_TEST_CASE(gradient_matches_finite_differences_and_hessian_is_psd) {
  for (const std::string kind : {"fourier-legendre", "bspline"}) {
    const PeriodicValueFunction v = random_value(1, kind);
    // Points inside cells of the spline grid (8 x 5) and across the angle wrap.
    for (const Vec& x : {Vec{{0.3, 1.0}}, Vec{{-2.5, -6.0}}, Vec{{3.1, 7.5}}, Vec{{-3.1, 0.5}}}) {
      TerminalDerivatives d;
      v.derivatives(x, d);
      for (int i = 0; i < 2; ++i) {
        Vec xp = x, xm = x;
        xp(i) += 1e-6;
        xm(i) -= 1e-6;
        BOOST_TEST(std::abs(d.lx(i) - (v.value(xp) - v.value(xm)) / 2e-6) < 1e-6, kind);
      }
      // The PSD projection of the Hessian, against one from differences of
      // the gradient.
      Mat H(2, 2);
      for (int i = 0; i < 2; ++i) {
        Vec xp = x, xm = x;
        xp(i) += 1e-5;
        xm(i) -= 1e-5;
        TerminalDerivatives dp, dm;
        v.derivatives(xp, dp);
        v.derivatives(xm, dm);
        H.col(i) = (dp.lx - dm.lx) / 2e-5;
      }
      const Eigen::SelfAdjointEigenSolver<Mat> eig(0.5 * (H + H.transpose()));
      const Mat psd = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() *
                      eig.eigenvectors().transpose();
      BOOST_TEST((d.lxx - psd).cwiseAbs().maxCoeff() < 1e-4 * (1 + psd.cwiseAbs().maxCoeff()),
                 kind);
      BOOST_TEST(d.lxx.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff() >= -1e-12);
      BOOST_TEST(std::abs(d.value - v.value(x)) < 1e-12);
    }
    // Periodic in the angle.
    BOOST_TEST(std::abs(v.value(Vec{{0.4, 2.0}}) -
                        v.value(Vec{{0.4 + 2 * std::numbers::pi, 2.0}})) < 1e-12,
               kind);
  }
}

BOOST_AUTO_TEST_CASE(spline_partition_of_unity) {
  // Cubic B-splines sum to one: unit weights give V = 1 everywhere.
  ValueBasis b;
  b.kind = ValueBasisKind::BSpline;
  b.theta_cells = 6;
  b.speed_cells = 3;
  const PeriodicValueFunction one(b, Vec::Ones(b.size()), "t");
  for (const Vec& x : {Vec{{0.0, 0.0}}, Vec{{2.9, -7.9}}, Vec{{-1.0, 8.0}}, Vec{{5.0, 3.3}}})
    BOOST_TEST(std::abs(one.value(x) - 1.0) < 1e-12);
  b.theta_cells = 3;
  BOOST_TEST(contains(error_of([&] { b.validate(); }), "theta_cells = 3"));
  BOOST_TEST(error_of([] { parse_value_basis_kind("wavelet", "kind"); }) ==
             "kind = 'wavelet' (valid: fourier-legendre, bspline, grid)");
  for (const ValueBasisKind k :
       {ValueBasisKind::FourierLegendre, ValueBasisKind::BSpline, ValueBasisKind::Grid})
    BOOST_TEST((parse_value_basis_kind(to_string(k), "kind") == k), to_string(k));
}

BOOST_AUTO_TEST_CASE(fit_recovers_a_function_of_the_basis) {
  const PeriodicValueFunction spline = random_value(5, "bspline");
  {
    std::vector<ValueSample> samples;
    Rng rng(6);
    for (int i = 0; i < 600; ++i) {
      const Vec x{{rng.uniform(-std::numbers::pi, std::numbers::pi), rng.uniform(-8, 8)}};
      samples.push_back({x, spline.value(x)});
    }
    ValueFitReport report;
    const PeriodicValueFunction fit =
        fit_value_function(samples, spline.basis(), "test dynamics", 0.0, 0, &report);
    BOOST_TEST(report.train_rmse < 1e-8);
    BOOST_TEST((fit.weights() - spline.weights()).cwiseAbs().maxCoeff() < 1e-6);
  }
  const PeriodicValueFunction truth = random_value(2);
  std::vector<ValueSample> samples;
  Rng rng(3);
  for (int i = 0; i < 400; ++i) {
    const Vec x{{rng.uniform(-std::numbers::pi, std::numbers::pi), rng.uniform(-8, 8)}};
    samples.push_back({x, truth.value(x)});
  }
  ValueFitReport report;
  const PeriodicValueFunction fit =
      fit_value_function(samples, truth.basis(), "test dynamics", 0.0, 4, &report);
  BOOST_TEST(report.train_rmse < 1e-9);
  BOOST_TEST(report.cv_rmse < 1e-8);
  BOOST_TEST((fit.weights() - truth.weights()).cwiseAbs().maxCoeff() < 1e-8);
  BOOST_CHECK_THROW(fit_value_function({samples.begin(), samples.begin() + 5}, truth.basis(), "t",
                                       0.0, 0, nullptr),
                    Error);
}

BOOST_AUTO_TEST_CASE(value_file_round_trip_and_damage) {
  const fs::path dir =
      fs::temp_directory_path() / ("lookahead_value_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "v.txt").string();
  const PeriodicValueFunction s = random_value(7, "bspline");
  s.save(path);
  const PeriodicValueFunction s_back = PeriodicValueFunction::load(path, "test dynamics");
  BOOST_TEST((s_back.basis().kind == ValueBasisKind::BSpline));
  BOOST_TEST(contains(read_text_file(path), "\nbasis bspline 8 5 "));
  BOOST_TEST(s_back.basis().theta_cells == 8);
  BOOST_TEST(s_back.value(Vec{{1.0, 2.0}}) == s.value(Vec{{1.0, 2.0}}));
  const PeriodicValueFunction v = random_value(4);
  v.save(path);
  const PeriodicValueFunction back = PeriodicValueFunction::load(path, "test dynamics");
  BOOST_TEST(back.weights() == v.weights());
  BOOST_TEST(back.value(Vec{{1.0, 2.0}}) == v.value(Vec{{1.0, 2.0}}));
  const std::string text = read_text_file(path);
  const auto damaged = [&](const std::string& content) {
    write_file_atomic(path, content);
    return error_of([&] { PeriodicValueFunction::load(path, "test dynamics"); });
  };
  BOOST_TEST(error_of([&] {
               PeriodicValueFunction::load(path, "Pendulum-v1");
             }).find("fitted for 'test dynamics'") != std::string::npos);
  std::string flipped = text;
  flipped[text.find("weights") + 12] ^= 1;
  BOOST_TEST(damaged(flipped).find("checksum mismatch") != std::string::npos);
  BOOST_TEST(damaged(text.substr(0, text.size() / 2)).find("truncated") != std::string::npos);
  BOOST_TEST(error_of([&] {
               PeriodicValueFunction::load((dir / "missing").string());
             }).find("missing") != std::string::npos);
  // A weight that is not a number, under a checksum that matches: an Error
  // naming the weight, not stod's exception.
  const auto checksummed = [](const std::string& body) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (const unsigned char c : body) h = (h ^ c) * 0x100000001b3ULL;
    return body + "checksum " + std::to_string(h) + "\n";
  };
  std::string body = text.substr(0, text.rfind("checksum "));
  const auto first = body.find('\n', body.find("weights")) + 1;
  std::string bad = body;
  bad.replace(first, bad.find('\n', first) - first, "abc");
  BOOST_TEST(damaged(checksummed(bad)).find("weight 1 'abc' is not a finite number") !=
             std::string::npos);
  bad = body;
  bad.replace(first, bad.find('\n', first) - first, "inf");
  BOOST_TEST(damaged(checksummed(bad)).find("weight 1 'inf'") != std::string::npos);
  BOOST_TEST(damaged(checksummed(body)).find("no error") != std::string::npos);  // intact
  BOOST_TEST(v.to_text() == text);
  BOOST_TEST(error_of([&] { PeriodicValueFunction::load(dir.string()); }).find("is a directory") !=
             std::string::npos);
  fs::remove_all(dir);
  BOOST_CHECK_THROW(PeriodicValueFunction(ValueBasis{}, Vec::Zero(3), "t"), Error);
  BOOST_CHECK_THROW(v.value(Vec::Zero(3)), Error);
}

BOOST_AUTO_TEST_CASE(a_grid_interpolates_its_nodes_and_differences_its_derivatives) {
  // Node values of a smooth periodic function: the grid passes through every
  // node, is periodic, stays within the four surrounding nodes, and its
  // differenced gradient is the function's to the differences' accuracy.
  ValueBasis b;
  b.kind = ValueBasisKind::Grid;
  b.theta_cells = 64;
  b.speed_cells = 40;  // 41 speeds over [-8, 8]
  BOOST_TEST(b.size() == 64 * 41);
  const auto smooth = [](double th, double w) { return 3 * std::cos(th) + 0.05 * w * w + w; };
  Vec w(b.size());
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j <= 40; ++j)
      w(i * 41 + j) = smooth(-std::numbers::pi + 2 * std::numbers::pi * i / 64, -8.0 + 0.4 * j);
  const PeriodicValueFunction v(b, w, "test dynamics");
  for (int i = 0; i < 64; i += 5)
    for (int j = 0; j <= 40; j += 4) {
      const Vec node{{-std::numbers::pi + 2 * std::numbers::pi * i / 64, -8.0 + 0.4 * j}};
      BOOST_TEST(std::abs(v.value(node) - w(i * 41 + j)) < 1e-12);
    }
  for (const Vec& x : {Vec{{0.3, 1.1}}, Vec{{-2.5, -6.3}}, Vec{{3.1, 6.5}}, Vec{{-3.13, 0.5}}}) {
    BOOST_TEST(std::abs(v.value(x) - smooth(x(0), x(1))) < 1e-3);
    BOOST_TEST(std::abs(v.value(x) - v.value(Vec{{x(0) + 2 * std::numbers::pi, x(1)}})) < 1e-9);
    TerminalDerivatives d;
    v.derivatives(x, d);
    BOOST_TEST(d.value == v.value(x));
    BOOST_TEST(std::abs(d.lx(0) - (-3 * std::sin(x(0)))) < 0.05);
    BOOST_TEST(std::abs(d.lx(1) - (0.1 * x(1) + 1)) < 0.02);
    BOOST_TEST(d.lxx.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff() >= -1e-9);
  }
  // Convex in the speed, so the projected Hessian keeps 0.1 there where
  // cos is concave (theta near 0) and drops the angle's negative curvature.
  TerminalDerivatives d;
  v.derivatives(Vec{{0.05, 0.3}}, d);
  BOOST_TEST(std::abs(d.lxx(1, 1) - 0.1) < 0.01);
  BOOST_TEST(std::abs(d.lxx(0, 0)) < 1e-6);
  // A step between two angle rows: the limit keeps the cubic's overshoot out.
  Vec step = Vec::Zero(b.size());
  for (int i = 32; i < 64; ++i) step.segment(i * 41, 41).setConstant(100.0);
  const PeriodicValueFunction cliff(b, step, "t");
  const double h = 2 * std::numbers::pi / 64;
  for (double t : {0.1, 0.5, 0.9}) {
    const double below = cliff.value(Vec{{-h * (1 - t), 0.0}}),
                 above = cliff.value(Vec{{h * t, 0.0}});
    BOOST_TEST(below >= 0.0);
    BOOST_TEST(below <= 100.0);
    BOOST_TEST(above >= 0.0);
    BOOST_TEST(above <= 100.0);
  }
  BOOST_TEST(cliff.value(Vec{{-1.5 * h, 0.0}}) == 0.0);  // the cubic alone would dip below 0
  // Not fitted, no features, and a round trip through the file.
  Vec phi;
  BOOST_TEST(contains(error_of([&] { v.features(Vec::Zero(2), phi); }), "no features"));
  BOOST_TEST(contains(error_of([&] {
                        fit_value_function({{Vec::Zero(2), 1.0}}, b, "t", 0.0, 0, nullptr);
                      }),
                      "a grid basis is not fitted"));
  const fs::path dir = fs::temp_directory_path() / ("lookahead_grid_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "g.txt").string();
  v.save(path);
  BOOST_TEST(contains(read_text_file(path), "\nbasis grid 64 40 8\n"));
  const PeriodicValueFunction back = PeriodicValueFunction::load(path, "test dynamics");
  BOOST_TEST((back.basis().kind == ValueBasisKind::Grid));
  BOOST_TEST(back.weights() == v.weights());
  BOOST_TEST(back.value(Vec{{1.0, 2.0}}) == v.value(Vec{{1.0, 2.0}}));
  fs::remove_all(dir);
  BOOST_TEST(contains(error_of([&] { v.value(Vec::Zero(3)); }), "state has 3 entries"));
  b.speed_cells = 1;
  BOOST_TEST(contains(error_of([&] { b.validate(); }), "speed_cells = 1"));
  b.theta_cells = 4096;
  b.speed_cells = 4096;
  BOOST_TEST(contains(error_of([&] { b.validate(); }), "more than 2100000 weights"));
}

BOOST_AUTO_TEST_CASE(weights_count_as_repeats_and_a_low_expectile_fits_from_below) {
  // A kinked target, the minimum of two smooth branches, as the cost-to-go is.
  ValueBasis b;
  b.kind = ValueBasisKind::BSpline;
  b.theta_cells = 8;
  b.speed_cells = 4;
  const auto target = [](const Vec& x) {
    return std::min(10 + 8 * std::cos(x(0)), 12 - 6 * std::cos(x(0) - 1.0)) + 0.5 * x(1);
  };
  std::vector<ValueSample> samples, doubled;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 9; ++j) {
      const Vec x{{-std::numbers::pi + 2 * std::numbers::pi * i / 40, -8.0 + 2.0 * j}};
      samples.push_back({x, target(x), i % 3 == 0 ? 2.0 : 1.0});
      doubled.push_back({x, target(x), 1.0});
      if (i % 3 == 0) doubled.push_back({x, target(x), 1.0});
    }
  const PeriodicValueFunction w = fit_value_function(samples, b, "t", 1e-4, 0, nullptr);
  const PeriodicValueFunction d = fit_value_function(doubled, b, "t", 0.0, 0, nullptr);
  // The penalty counts weight as samples too, so only the ridge-free fits compare exactly.
  const PeriodicValueFunction w0 = fit_value_function(samples, b, "t", 0.0, 0, nullptr);
  BOOST_TEST((w0.weights() - d.weights()).norm() < 1e-8 * (1 + d.weights().norm()));
  BOOST_TEST((w.weights() - w0.weights()).norm() > 0.0);
  ValueFitOptions o;
  o.ridge = 1e-4;
  const PeriodicValueFunction ls = fit_value_function(samples, b, "t", o, nullptr);
  o.expectile = 0.1;
  ValueFitReport report;
  const PeriodicValueFunction low = fit_value_function(samples, b, "t", o, &report);
  double above_ls = 0, above_low = 0;
  for (const ValueSample& s : samples) {
    above_ls += std::max(0.0, ls.value(s.x) - s.value);
    above_low += std::max(0.0, low.value(s.x) - s.value);
  }
  BOOST_TEST_MESSAGE("overshoot: least squares " << above_ls << ", expectile 0.1 " << above_low);
  BOOST_TEST(above_low < 0.5 * above_ls);
  BOOST_TEST(report.train_rmse > 0.0);
  samples.front().weight = 0.0;
  BOOST_TEST(contains(error_of([&] { fit_value_function(samples, b, "t", o, nullptr); }),
                      "sample 0 has weight 0"));
  samples.front().weight = 1.0;
  o.expectile = 0.75;
  {
    const std::string m = error_of([&] { fit_value_function(samples, b, "t", o, nullptr); });
    BOOST_TEST(contains(m, "expectile = 0.75"), m);
  }
  o.expectile = 0.2;
  o.ridge = -1;
  BOOST_TEST(
      contains(error_of([&] { fit_value_function(samples, b, "t", o, nullptr); }), "ridge = -1"));
}

BOOST_AUTO_TEST_CASE(a_file_of_another_basis_version_is_refused_naming_both) {
  const fs::path dir =
      fs::temp_directory_path() / ("lookahead_value_bv_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "v.txt").string();
  const PeriodicValueFunction v = random_value(3, "bspline");
  const std::string text = v.to_text();
  BOOST_TEST(contains(text, "lookahead-value-function 2\n"));
  BOOST_TEST(contains(text, "\nbasis-version 1\n"));
  const auto checksummed = [](const std::string& body) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (const unsigned char c : body) h = (h ^ c) * 0x100000001b3ULL;
    return body + "checksum " + std::to_string(h) + "\n";
  };
  const std::string body = text.substr(0, text.rfind("checksum "));
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string b = body;
    b.replace(b.find(from), from.size(), to);
    return checksummed(b);
  };
  write_file_atomic(path, replaced("basis-version 1", "basis-version 2"));
  const std::string e = error_of([&] { PeriodicValueFunction::load(path); });
  BOOST_TEST(contains(e, path), e);
  BOOST_TEST(contains(e, "bspline basis version 2, this build evaluates version 1"), e);
  BOOST_TEST(contains(e, "uniform cubic B-splines"), e);
  // A version-1 file (before the basis-version line) holds version-1 weights.
  std::string old = replaced("lookahead-value-function 2", "lookahead-value-function 1");
  old = checksummed([&] {
    std::string b = old.substr(0, old.rfind("checksum "));
    b.erase(b.find("basis-version 1\n"), std::string("basis-version 1\n").size());
    return b;
  }());
  write_file_atomic(path, old);
  BOOST_TEST(PeriodicValueFunction::load(path).weights() == v.weights());
  write_file_atomic(path, replaced("lookahead-value-function 2", "lookahead-value-function 3"));
  BOOST_TEST(contains(error_of([&] { PeriodicValueFunction::load(path); }),
                      "format version 3, this build reads 1 to 2"));
  write_file_atomic(path, replaced("basis-version 1\n", ""));
  BOOST_TEST(contains(error_of([&] { PeriodicValueFunction::load(path); }),
                      "missing the basis-version line"));
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_SUITE_END()
