// CvodeDynamics: CVODES integration of the continuous pendulums against SciPy DOP853
// references, sensitivities against finite differences and the linearised solution, error
// reporting, and concurrent use.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <lookahead/dynamics/continuous_dynamics.hpp>
#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/discrete_dynamics.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/types.hpp>

namespace {

using lookahead::CvodeDynamics;
using lookahead::CvodeOptions;
using lookahead::GymPendulumOde;
using lookahead::GymPendulumOdeParams;
using lookahead::IntegrationError;
using lookahead::IntegrationResult;
using lookahead::Mat;
using lookahead::PendulumOde;
using lookahead::PendulumOdeParams;
using lookahead::Vec;

// --- reference CSV files -------------------------------------------------------------------

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  std::size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("no column " + name);
    return static_cast<std::size_t>(it - header.begin());
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

Table read_csv(const std::string& file) {
  const std::string path = std::string(LOOKAHEAD_REFERENCE_DIR) + "/" + file;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Table t;
  std::string line;
  std::getline(in, line);
  t.header = split(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    for (const std::string& cell : split(line))
      row.push_back(cell == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(cell));
    if (row.size() != t.header.size()) throw std::runtime_error("ragged row in " + path);
    t.rows.push_back(std::move(row));
  }
  return t;
}

// "0p5" -> 0.5
double parse_tag(std::string tag) {
  std::replace(tag.begin(), tag.end(), 'p', '.');
  return std::stod(tag);
}

struct ReferenceCase {
  std::string file;
  std::shared_ptr<const lookahead::ContinuousDynamics> model;
  std::function<double(const Vec&)> energy;
  double theta0 = 0.0;
  double u = 0.0;
};

std::vector<ReferenceCase> reference_cases() {
  std::vector<ReferenceCase> cases;
  for (const char* th : {"0p1", "1"})
    for (const char* b : {"0", "0p1"})
      for (const char* u : {"0", "0p5"}) {
        const std::string file = std::string("ode_pendulum_th") + th + "_b" + b + "_u" + u + ".csv";
        PendulumOdeParams p;  // g = 9.81, m = l = 1, as in the reference README
        p.b = parse_tag(b);
        auto model = std::make_shared<const PendulumOde>(p);
        cases.push_back({file, model, [model](const Vec& x) { return model->energy(x); },
                         parse_tag(th), parse_tag(u)});
      }
  auto gym = std::make_shared<const GymPendulumOde>();  // g = 10, m = l = 1
  cases.push_back({"ode_gympendulum_th_pi_minus_0p1_u0.csv", gym,
                   [gym](const Vec& x) { return gym->energy(x); }, std::numbers::pi - 0.1, 0.0});
  return cases;
}

struct ReplayStats {
  double max_state_error = 0.0;
  double max_energy_error = 0.0;
  long max_steps = 0;
  double mean_steps = 0.0;
};

// One CVODE interval per reference row, starting from row 0.
ReplayStats replay(const ReferenceCase& c, const CvodeOptions& options) {
  const Table t = read_csv(c.file);
  const std::size_t ith = t.column("theta");
  const std::size_t ithd = t.column("thetadot");
  const std::size_t ie = t.column("energy");
  BOOST_TEST_REQUIRE(t.rows.size() > 1u);
  BOOST_TEST_REQUIRE(t.rows[0][ith] == c.theta0);
  BOOST_TEST_REQUIRE(t.rows[0][ithd] == 0.0);

  const CvodeDynamics f(c.model, 0.01, options);
  Vec x(2);
  x << t.rows[0][ith], t.rows[0][ithd];
  const Vec u = Vec::Constant(1, c.u);
  ReplayStats s;
  long total_steps = 0;
  for (std::size_t k = 1; k < t.rows.size(); ++k) {
    const IntegrationResult r = f.integrate(x, u, false);
    BOOST_TEST_REQUIRE(r.ok, "row " << k << ": " << r.flag_name << " " << r.message);
    x = r.x;
    s.max_state_error = std::max(
        {s.max_state_error, std::abs(x(0) - t.rows[k][ith]), std::abs(x(1) - t.rows[k][ithd])});
    s.max_energy_error = std::max(s.max_energy_error, std::abs(c.energy(x) - t.rows[k][ie]));
    s.max_steps = std::max(s.max_steps, r.steps);
    total_steps += r.steps;
  }
  s.mean_steps = static_cast<double>(total_steps) / static_cast<double>(t.rows.size() - 1);
  return s;
}

CvodeOptions tolerances(CvodeOptions::Method method, double rtol, double atol) {
  CvodeOptions o;
  o.method = method;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

Vec vec2(double a, double b) {
  Vec v(2);
  v << a, b;
  return v;
}

Vec vec1(double a) {
  return Vec::Constant(1, a);
}

// exp(M) by its Taylor series; fine for the ||M|| ~ 1 matrices used here.
Mat expm_taylor(const Mat& m) {
  Mat sum = Mat::Identity(m.rows(), m.cols());
  Mat term = sum;
  for (int k = 1; k <= 60; ++k) {
    term = term * m / static_cast<double>(k);
    sum += term;
  }
  return sum;
}

// Central differences of the CVODE step itself.
void fd_of_step(const CvodeDynamics& f, const Vec& x, const Vec& u, double h, Mat& Fx, Mat& Fu) {
  Fx.resize(f.nx(), f.nx());
  Fu.resize(f.nx(), f.nu());
  for (int j = 0; j < f.nx(); ++j) {
    Vec xp = x;
    Vec xm = x;
    xp(j) += h;
    xm(j) -= h;
    Fx.col(j) = (f.step(xp, u) - f.step(xm, u)) / (xp(j) - xm(j));
  }
  for (int j = 0; j < f.nu(); ++j) {
    Vec up = u;
    Vec um = u;
    up(j) += h;
    um(j) -= h;
    Fu.col(j) = (f.step(x, up) - f.step(x, um)) / (up(j) - um(j));
  }
}

double max_scaled_diff(const Mat& a, const Mat& b) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    worst = std::max(worst, std::abs(a(i) - b(i)) / std::max(1.0, std::abs(b(i))));
  return worst;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

template <typename F>
std::string error_text(F&& f) {
  try {
    f();
  } catch (const lookahead::Error& e) {
    return e.what();
  }
  return "<no lookahead::Error thrown>";
}

// --- models that misbehave -----------------------------------------------------------------

class NanRhs final : public lookahead::ContinuousDynamics {
 public:
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void rhs(double, Eigen::Ref<const Vec>, Eigen::Ref<const Vec>,
           Eigen::Ref<Vec> xdot) const override {
    xdot.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  std::string name() const override { return "nan-rhs"; }
};

// Finite for x0 < 1, NaN beyond: CVODE reaches the bad region only after some steps.
class NanBeyondOne final : public lookahead::ContinuousDynamics {
 public:
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void rhs(double, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec>,
           Eigen::Ref<Vec> xdot) const override {
    const double v = x(0) < 1.0 ? 1.0 : std::numeric_limits<double>::quiet_NaN();
    xdot << v, 0.0;
  }
  std::string name() const override { return "nan-beyond-one"; }
};

class ThrowingRhs final : public lookahead::ContinuousDynamics {
 public:
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void rhs(double, Eigen::Ref<const Vec>, Eigen::Ref<const Vec>, Eigen::Ref<Vec>) const override {
    throw std::runtime_error("model exploded");
  }
  std::string name() const override { return "throwing-rhs"; }
};

// Exercises the default finite-difference rhs_jacobians.
class PendulumWithoutJacobian final : public lookahead::ContinuousDynamics {
 public:
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void rhs(double t, Eigen::Ref<const Vec> x, Eigen::Ref<const Vec> u,
           Eigen::Ref<Vec> xdot) const override {
    inner_.rhs(t, x, u, xdot);
  }
  std::string name() const override { return "pendulum-fd-jacobian"; }

 private:
  PendulumOde inner_{PendulumOdeParams{9.81, 1.3, 0.7, 0.2}};
};

}  // namespace

BOOST_AUTO_TEST_SUITE(cvode)

// --- models --------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(pendulum_rhs_and_energy) {
  const PendulumOde p(PendulumOdeParams{9.81, 2.0, 0.5, 0.3});
  Vec xdot(2);
  p.rhs(0.0, vec2(0.7, -1.2), vec1(0.4), xdot);
  const double inertia = 2.0 * 0.25;
  BOOST_TEST(xdot(0) == -1.2);
  BOOST_TEST(xdot(1) == -(9.81 / 0.5) * std::sin(0.7) - 0.3 / inertia * -1.2 + 0.4 / inertia,
             boost::test_tools::tolerance(1e-15));
  BOOST_TEST(p.energy(vec2(0.0, 0.0)) == 0.0);
  BOOST_TEST(
      p.energy(vec2(0.7, -1.2)) == 0.5 * inertia * 1.44 + 2.0 * 9.81 * 0.5 * (1.0 - std::cos(0.7)),
      boost::test_tools::tolerance(1e-15));

  const GymPendulumOde g;
  g.rhs(0.0, vec2(0.7, -1.2), vec1(0.4), xdot);
  BOOST_TEST(xdot(1) == 15.0 * std::sin(0.7) + 3.0 * 0.4, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(g.energy(vec2(0.0, 0.0)) == 5.0);  // upright, at rest: m g l / 2
  BOOST_CHECK_THROW(p.energy(Vec::Zero(3)), lookahead::Error);
}

BOOST_AUTO_TEST_CASE(analytic_rhs_jacobians_match_finite_differences) {
  const PendulumOde p(PendulumOdeParams{9.81, 1.3, 0.7, 0.2});
  const GymPendulumOde g(GymPendulumOdeParams{9.0, 0.8, 1.1});
  for (const lookahead::ContinuousDynamics* m :
       std::initializer_list<const lookahead::ContinuousDynamics*>{&p, &g}) {
    for (const Vec& x : {vec2(0.3, -0.4), vec2(2.9, 1.5), vec2(-7.0, 4.0)}) {
      Mat A(2, 2), B(2, 1), An(2, 2), Bn(2, 1);
      m->rhs_jacobians(0.0, x, vec1(0.6), A, B);
      // The base-class default is the finite-difference reference.
      m->ContinuousDynamics::rhs_jacobians(0.0, x, vec1(0.6), An, Bn);
      BOOST_TEST_CONTEXT(m->name() << " at x = " << x.transpose()) {
        BOOST_TEST(max_scaled_diff(A, An) < 1e-8);
        BOOST_TEST(max_scaled_diff(B, Bn) < 1e-8);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(params_validation_names_the_field) {
  PendulumOdeParams p;
  p.m = -1.0;
  const std::string msg = error_text([&] { PendulumOde{p}; });
  BOOST_TEST(contains(msg, "PendulumOdeParams"), msg);
  BOOST_TEST(contains(msg, "m = -1"), msg);
  p = {};
  p.l = 0.0;
  BOOST_TEST(contains(error_text([&] { PendulumOde{p}; }), "l = 0"));
  p = {};
  p.b = -0.5;
  BOOST_TEST(contains(error_text([&] { PendulumOde{p}; }), "b = -0.5"));
  p = {};
  p.g = std::numeric_limits<double>::quiet_NaN();
  BOOST_TEST(contains(error_text([&] { PendulumOde{p}; }), "g = nan"));
  GymPendulumOdeParams q;
  q.l = -2.0;
  const std::string gmsg = error_text([&] { GymPendulumOde{q}; });
  BOOST_TEST(contains(gmsg, "GymPendulumOdeParams"), gmsg);
  BOOST_TEST(contains(gmsg, "l = -2"), gmsg);
}

// --- accuracy against the DOP853 references ------------------------------------------------

// rtol = atol = 1e-13 for both methods. Every 0.01 s interval restarts CVODE at order 1, so
// the global error after 1000 restarts is about 4e3 (Adams) to 1e4 (BDF) times the tolerance.
// Measured max |state error| / |energy error| over the 9 files, and the internal steps per
// interval (mean / max):
//   Adams 1e-11: 4.3e-8 / 6.2e-8, ~13 / 16    BDF 1e-11: 5.2e-8 / 7.4e-8, ~31 / 34
//   Adams 1e-12: 4.5e-9 / 6.1e-9, ~15 / 18    BDF 1e-12: 7.1e-9 / 1.0e-8, ~37 / 42
//   Adams 1e-13: 4.7e-10 / 6.5e-10, ~17 / 19  BDF 1e-13: 1.2e-9 / 9.7e-10, ~44 / 56
//   Adams 1e-14: 5.2e-11 / 7.5e-11, ~19 / 23  BDF 1e-14: 9.1e-11 / 2.2e-10, ~53 / 65
// 1e-12 is too close to the 1e-8 bound; 1e-13 leaves a margin of 8x (BDF) to 15x (Adams).
// The test prints the measured values.
constexpr double kAdamsTol = 1e-13;
constexpr double kBdfTol = 1e-13;
constexpr double kReferenceBound = 1e-8;

BOOST_AUTO_TEST_CASE(matches_reference_adams) {
  const CvodeOptions o = tolerances(CvodeOptions::Method::Adams, kAdamsTol, kAdamsTol);
  for (const ReferenceCase& c : reference_cases()) {
    BOOST_TEST_CONTEXT(c.file) {
      const ReplayStats s = replay(c, o);
      BOOST_TEST_MESSAGE("adams rtol=atol="
                         << kAdamsTol << " " << c.file << ": max |dx| = " << s.max_state_error
                         << ", max |dE| = " << s.max_energy_error << ", steps/interval mean "
                         << s.mean_steps << " max " << s.max_steps);
      BOOST_TEST(s.max_state_error <= kReferenceBound);
      BOOST_TEST(s.max_energy_error <= kReferenceBound);
    }
  }
}

BOOST_AUTO_TEST_CASE(matches_reference_bdf) {
  const CvodeOptions o = tolerances(CvodeOptions::Method::Bdf, kBdfTol, kBdfTol);
  for (const ReferenceCase& c : reference_cases()) {
    BOOST_TEST_CONTEXT(c.file) {
      const ReplayStats s = replay(c, o);
      BOOST_TEST_MESSAGE("bdf rtol=atol=" << kBdfTol << " " << c.file
                                          << ": max |dx| = " << s.max_state_error << ", max |dE| = "
                                          << s.max_energy_error << ", steps/interval mean "
                                          << s.mean_steps << " max " << s.max_steps);
      BOOST_TEST(s.max_state_error <= kReferenceBound);
      BOOST_TEST(s.max_energy_error <= kReferenceBound);
    }
  }
}

BOOST_AUTO_TEST_CASE(energy_drift_of_undamped_pendulum) {
  for (const CvodeOptions::Method method :
       {CvodeOptions::Method::Adams, CvodeOptions::Method::Bdf}) {
    const double tol = method == CvodeOptions::Method::Adams ? kAdamsTol : kBdfTol;
    auto model = std::make_shared<const PendulumOde>();
    const CvodeDynamics f(model, 0.01, tolerances(method, tol, tol));
    for (const double theta0 : {0.1, 1.0, 2.5}) {
      Vec x = vec2(theta0, 0.0);
      const double e0 = model->energy(x);
      double drift = 0.0;
      for (int k = 0; k < 1000; ++k) {  // 10 s
        x = f.step(x, vec1(0.0));
        drift = std::max(drift, std::abs(model->energy(x) - e0) / e0);
      }
      BOOST_TEST_MESSAGE((method == CvodeOptions::Method::Adams ? "adams" : "bdf")
                         << " theta0 = " << theta0
                         << ": max relative energy drift over 10 s = " << drift);
      BOOST_TEST(drift <= 1e-8);
    }
  }
}

// --- sensitivities -------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(sensitivities_match_finite_differences_of_the_step) {
  const CvodeOptions o = tolerances(CvodeOptions::Method::Adams, 1e-12, 1e-12);
  const std::vector<std::shared_ptr<const lookahead::ContinuousDynamics>> models = {
      std::make_shared<const PendulumOde>(PendulumOdeParams{9.81, 1.0, 1.0, 0.1}),
      std::make_shared<const GymPendulumOde>(), std::make_shared<const PendulumWithoutJacobian>()};
  const std::vector<Vec> states = {vec2(0.1, 0.0), vec2(1.0, -0.5), vec2(2.5, 1.0),
                                   vec2(3.1, 0.0), vec2(-2.0, 3.0), vec2(7.0, -6.0)};
  const std::vector<double> controls = {0.0, 0.5, -1.5};
  double worst = 0.0;
  for (const auto& model : models)
    for (const double dt : {0.01, 0.1}) {
      const CvodeDynamics f(model, dt, o);
      for (const Vec& x : states)
        for (const double uu : controls) {
          const Vec u = vec1(uu);
          Mat Fx, Fu, Fx_fd, Fu_fd;
          const Vec next = f.step_with_jacobians(x, u, Fx, Fu);
          fd_of_step(f, x, u, 1e-5, Fx_fd, Fu_fd);
          const double err = std::max(max_scaled_diff(Fx, Fx_fd), max_scaled_diff(Fu, Fu_fd));
          worst = std::max(worst, err);
          BOOST_TEST_CONTEXT(f.name() << " x = " << x.transpose() << " u = " << uu) {
            BOOST_TEST(err <= 1e-6);
            // With sensitivities in the error test the step sizes differ, not the answer.
            BOOST_TEST((next - f.step(x, u)).cwiseAbs().maxCoeff() <= 1e-9);
          }
        }
    }
  BOOST_TEST_MESSAGE("max scaled |CVODES sensitivity - FD of step| = " << worst);
}

BOOST_AUTO_TEST_CASE(check_jacobians_accepts_cvode_dynamics) {
  const CvodeDynamics f(std::make_shared<const PendulumOde>(), 0.05,
                        tolerances(CvodeOptions::Method::Bdf, 1e-12, 1e-12));
  for (const Vec& x : {vec2(0.2, 0.1), vec2(2.8, -1.0)}) {
    const lookahead::JacobianCheck c = lookahead::check_jacobians(f, x, vec1(0.3), 1e-5);
    BOOST_TEST_MESSAGE("check_jacobians at " << x.transpose()
                                             << ": max scaled error = " << c.max_scaled_error);
    BOOST_TEST(c.ok(1e-6));
    BOOST_TEST(c.fx.rows() == 2);
    BOOST_TEST(c.fu.cols() == 1);
  }
}

BOOST_AUTO_TEST_CASE(sensitivities_match_linearised_solution) {
  // Near hanging down the pendulum is x' = A x + B u, so Fx = exp(A dt) and
  // Fu = int_0^dt exp(A s) ds B (the top-right block of exp([[A, B], [0, 0]] dt)).
  const PendulumOdeParams p{9.81, 1.2, 0.8, 0.3};
  const double inertia = p.m * p.l * p.l;
  Mat M = Mat::Zero(3, 3);
  M(0, 1) = 1.0;
  M(1, 0) = -p.g / p.l;
  M(1, 1) = -p.b / inertia;
  M(1, 2) = 1.0 / inertia;
  for (const double dt : {0.01, 0.1, 0.5}) {
    const CvodeDynamics f(std::make_shared<const PendulumOde>(p), dt,
                          tolerances(CvodeOptions::Method::Adams, 1e-12, 1e-12));
    const Mat E = expm_taylor(M * dt);
    Mat Fx, Fu;
    f.step_with_jacobians(vec2(1e-6, 0.0), vec1(0.0), Fx, Fu);
    const double ex = (Fx - E.topLeftCorner(2, 2)).cwiseAbs().maxCoeff();
    const double eu = (Fu - E.topRightCorner(2, 1)).cwiseAbs().maxCoeff();
    BOOST_TEST_MESSAGE("dt = " << dt << ": |Fx - expm| = " << ex << ", |Fu - integral| = " << eu);
    BOOST_TEST(ex <= 1e-6);
    BOOST_TEST(eu <= 1e-6);
  }
}

// --- construction and input errors ---------------------------------------------------------

BOOST_AUTO_TEST_CASE(constructor_validates_dt_options_and_model) {
  auto model = std::make_shared<const PendulumOde>();
  for (const double dt : {0.0, -0.01, std::numeric_limits<double>::quiet_NaN(),
                          std::numeric_limits<double>::infinity()}) {
    const std::string msg = error_text([&] { CvodeDynamics{model, dt}; });
    BOOST_TEST(contains(msg, "dt"), msg);
  }
  CvodeOptions o;
  o.rtol = -1.0;
  std::string msg = error_text([&] { CvodeDynamics{model, 0.01, o}; });
  BOOST_TEST(contains(msg, "rtol = -1"), msg);
  o = {};
  o.atol = std::numeric_limits<double>::quiet_NaN();
  msg = error_text([&] { CvodeDynamics{model, 0.01, o}; });
  BOOST_TEST(contains(msg, "atol"), msg);
  o = {};
  o.rtol = 0.0;
  o.atol = 0.0;
  msg = error_text([&] { CvodeDynamics{model, 0.01, o}; });
  BOOST_TEST(contains(msg, "rtol"), msg);
  o = {};
  o.max_steps = 0;
  msg = error_text([&] { CvodeDynamics{model, 0.01, o}; });
  BOOST_TEST(contains(msg, "max_steps"), msg);
  msg = error_text([&] { CvodeDynamics{nullptr, 0.01}; });
  BOOST_TEST(contains(msg, "model"), msg);

  const CvodeDynamics f(model, 0.01);
  BOOST_TEST(f.name() == "cvode(pendulum-ode, dt=0.01)");
  BOOST_TEST(f.nx() == 2);
  BOOST_TEST(f.nu() == 1);
}

BOOST_AUTO_TEST_CASE(bad_inputs_throw_error_naming_the_model) {
  const CvodeDynamics f(std::make_shared<const PendulumOde>(), 0.01);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Mat Fx, Fu;
  const std::vector<std::pair<Vec, Vec>> bad = {{Vec::Zero(3), vec1(0.0)},
                                                {vec2(0.0, 0.0), Vec::Zero(2)},
                                                {vec2(nan, 0.0), vec1(0.0)},
                                                {vec2(0.0, 0.0), vec1(nan)}};
  for (const auto& [x, u] : bad) {
    const std::string msg = error_text([&] { f.integrate(x, u, false); });
    BOOST_TEST(contains(msg, "pendulum-ode"), msg);
    BOOST_CHECK_THROW(f.step(x, u), lookahead::Error);
    BOOST_CHECK_THROW(f.jacobians(x, u, Fx, Fu), lookahead::Error);
  }
}

// --- CVODE failures are statuses -----------------------------------------------------------

BOOST_AUTO_TEST_CASE(absurd_tolerances_report_a_cvode_flag) {
  const CvodeDynamics f(std::make_shared<const PendulumOde>(), 0.01,
                        tolerances(CvodeOptions::Method::Adams, 1e-300, 1e-300));
  const IntegrationResult r = f.integrate(vec2(1.0, 0.5), vec1(0.0), false);
  BOOST_TEST_MESSAGE("rtol = atol = 1e-300: " << r.flag_name << " (" << r.message << ")");
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.flag < 0);
  BOOST_TEST(r.flag_name.rfind("CV_", 0) == 0u, r.flag_name);
  BOOST_TEST(!r.message.empty());
}

BOOST_AUTO_TEST_CASE(max_steps_exhausted_is_too_much_work) {
  CvodeOptions o;
  o.max_steps = 1;
  const CvodeDynamics f(std::make_shared<const PendulumOde>(), 10.0, o);
  const IntegrationResult r = f.integrate(vec2(1.0, 0.0), vec1(0.0), false);
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.flag_name == "CV_TOO_MUCH_WORK");
  BOOST_TEST(!r.message.empty());
  BOOST_TEST(r.steps == 1);
  try {
    f.step(vec2(1.0, 0.0), vec1(0.0));
    BOOST_FAIL("step did not throw");
  } catch (const IntegrationError& e) {
    BOOST_TEST(e.flag_name() == "CV_TOO_MUCH_WORK");
    BOOST_TEST(e.flag() == r.flag);
    BOOST_TEST(contains(e.what(), "CV_TOO_MUCH_WORK"), e.what());
    BOOST_TEST(contains(e.what(), "pendulum-ode"), e.what());
  }
}

BOOST_AUTO_TEST_CASE(nan_rhs_is_a_failure_not_a_nan_state) {
  const CvodeDynamics f(std::make_shared<const NanRhs>(), 0.01);
  for (const bool sens : {false, true}) {
    const IntegrationResult r = f.integrate(vec2(0.1, 0.0), vec1(0.0), sens);
    BOOST_TEST_MESSAGE("nan rhs: " << r.flag_name << " (" << r.message << ")");
    BOOST_TEST(!r.ok);
    BOOST_TEST(r.flag_name.rfind("CV_", 0) == 0u, r.flag_name);
  }
  try {
    f.step(vec2(0.1, 0.0), vec1(0.0));
    BOOST_FAIL("step did not throw");
  } catch (const IntegrationError& e) {
    BOOST_TEST(e.flag_name().rfind("CV_", 0) == 0u);
    BOOST_TEST(contains(e.what(), e.flag_name()), e.what());
  }
  Mat Fx, Fu;
  BOOST_CHECK_THROW(f.jacobians(vec2(0.1, 0.0), vec1(0.0), Fx, Fu), IntegrationError);

  // NaN only after CVODE has taken good steps: the recoverable return makes it shrink the step
  // until it gives up, instead of integrating into the NaN region.
  const CvodeDynamics g(std::make_shared<const NanBeyondOne>(), 1.0);
  const IntegrationResult r = g.integrate(vec2(0.5, 0.0), vec1(0.0), false);
  BOOST_TEST_MESSAGE("nan beyond x0 = 1: " << r.flag_name << " after " << r.steps << " steps ("
                                           << r.message << ")");
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.flag_name.rfind("CV_", 0) == 0u, r.flag_name);
  // Inside the good region it integrates x0' = 1 exactly.
  const IntegrationResult fine = g.integrate(vec2(-0.5, 0.0), vec1(0.0), false);
  BOOST_TEST_REQUIRE(fine.ok);
  BOOST_TEST(fine.x(0) == 0.5, boost::test_tools::tolerance(1e-9));
}

// A torque of 1e300 makes the first step size underflow to 0; CVODE then
// reports success at t = 0 with the state untouched. That must be a failure.
BOOST_AUTO_TEST_CASE(an_interval_cvode_does_not_cross_is_a_failure) {
  const CvodeDynamics f(std::make_shared<const PendulumOde>(), 0.01);
  const IntegrationResult r = f.integrate(vec2(0.0, 0.0), vec1(1e300), false);
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.flag_name == "CV_TOO_CLOSE");
  BOOST_TEST(contains(r.message, "stopped at t = 0"), r.message);
  BOOST_CHECK_THROW(f.step(vec2(0.0, 0.0), vec1(1e300)), IntegrationError);
  BOOST_TEST(f.integrate(vec2(0.0, 0.0), vec1(1e100), false).ok);  // huge but integrable
}

BOOST_AUTO_TEST_CASE(throwing_rhs_is_reported_with_its_message) {
  const CvodeDynamics f(std::make_shared<const ThrowingRhs>(), 0.01);
  const IntegrationResult r = f.integrate(vec2(0.1, 0.0), vec1(0.0), false);
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.flag_name.rfind("CV_", 0) == 0u, r.flag_name);
  BOOST_TEST(contains(r.message, "model exploded"), r.message);
}

// --- workspaces and threads ----------------------------------------------------------------

BOOST_AUTO_TEST_CASE(results_do_not_depend_on_workspace_history) {
  const CvodeDynamics f(std::make_shared<const GymPendulumOde>(), 0.05);
  const Vec x = vec2(0.4, -1.0);
  const Vec u = vec1(1.2);
  const Vec first = f.step(x, u);
  Mat Fx1, Fu1;
  f.step_with_jacobians(x, u, Fx1, Fu1);
  f.step(vec2(3.0, 5.0), vec1(-2.0));
  Mat Fx2, Fu2;
  f.step_with_jacobians(vec2(-1.0, 2.0), vec1(0.7), Fx2, Fu2);
  BOOST_TEST((f.step(x, u) == first));
  f.step_with_jacobians(x, u, Fx2, Fu2);
  BOOST_TEST((Fx2 == Fx1));
  BOOST_TEST((Fu2 == Fu1));
}

BOOST_AUTO_TEST_CASE(concurrent_steps_match_serial_bit_for_bit) {
  auto model = std::make_shared<const PendulumOde>(PendulumOdeParams{9.81, 1.0, 1.0, 0.1});
  const CvodeOptions o = tolerances(CvodeOptions::Method::Bdf, 1e-10, 1e-10);
  std::vector<Vec> xs;
  std::vector<Vec> us;
  for (int i = 0; i < 120; ++i) {
    xs.push_back(vec2(-3.0 + 0.05 * i, std::sin(0.3 * i)));
    us.push_back(vec1(std::cos(0.7 * i)));
  }
  struct Out {
    std::vector<Vec> x;
    std::vector<Mat> fx;
  };
  // Even indices: plain steps; odd: with sensitivities.
  auto run = [&](const CvodeDynamics& f, bool reverse, Out& out) {
    out.x.assign(xs.size(), Vec());
    out.fx.assign(xs.size(), Mat());
    for (std::size_t n = 0; n < xs.size(); ++n) {
      const std::size_t i = reverse ? xs.size() - 1 - n : n;
      if (i % 2 == 0) {
        out.x[i] = f.step(xs[i], us[i]);
      } else {
        Mat Fu;
        out.x[i] = f.step_with_jacobians(xs[i], us[i], out.fx[i], Fu);
      }
    }
  };
  Out serial;
  run(CvodeDynamics(model, 0.05, o), false, serial);

  const CvodeDynamics shared(model, 0.05, o);
  Out a, b;
  std::exception_ptr ea, eb;
  std::thread ta([&] {
    try {
      run(shared, false, a);
    } catch (...) {
      ea = std::current_exception();
    }
  });
  std::thread tb([&] {
    try {
      run(shared, true, b);
    } catch (...) {
      eb = std::current_exception();
    }
  });
  ta.join();
  tb.join();
  BOOST_TEST_REQUIRE(!ea);
  BOOST_TEST_REQUIRE(!eb);
  int mismatches = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (a.x[i] != serial.x[i] || b.x[i] != serial.x[i]) ++mismatches;
    if (a.fx[i] != serial.fx[i] || b.fx[i] != serial.fx[i]) ++mismatches;
  }
  BOOST_TEST(mismatches == 0);
}

BOOST_AUTO_TEST_SUITE_END()
