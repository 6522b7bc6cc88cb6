// PeriodicValueFunction: derivatives, exact recovery of a function in the
// basis, the value file (round trip and every damage case).
#include <boost/test/unit_test.hpp>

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
             "kind = 'wavelet' (valid: fourier-legendre, bspline)");
  for (const ValueBasisKind k : {ValueBasisKind::FourierLegendre, ValueBasisKind::BSpline})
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

BOOST_AUTO_TEST_SUITE_END()
