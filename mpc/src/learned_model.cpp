#include <lookahead/mpc/learned_model.hpp>

#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>

namespace lookahead {

std::vector<Transition> collect_random_transitions(Environment& env, int episodes, int steps,
                                                   std::uint64_t seed) {
  if (episodes < 1 || steps < 1)
    throw make_error("collect_random_transitions: episodes = ", episodes, ", steps = ", steps,
                     " must both be >= 1");
  const ActionSpace space = env.action_space();
  if (space.is_discrete()) throw Error("collect_random_transitions: needs a Box action space");
  Rng rng(seed ^ 0x5eedULL);
  std::vector<Transition> out;
  out.reserve(static_cast<std::size_t>(episodes) * steps);
  for (int e = 0; e < episodes; ++e) {
    env.reset(seed + static_cast<std::uint64_t>(e));
    for (int k = 0; k < steps; ++k) {
      Vec u(space.dim());
      for (int i = 0; i < space.dim(); ++i) u(i) = rng.uniform(space.low(i), space.high(i));
      Transition t;
      t.x = env.state();
      t.u = u;
      t.episode = e;
      const Step s = env.step(u);
      t.next = env.state();
      out.push_back(std::move(t));
      if (s.terminated || s.truncated) break;
    }
  }
  return out;
}

PendulumFit fit_pendulum_parameters(const std::vector<Transition>& data,
                                    const PendulumParams& guess) {
  guess.validate();
  std::vector<const Transition*> used;
  for (const auto& t : data)
    if (std::abs(t.next(1)) < guess.max_speed) used.push_back(&t);
  if (used.size() < 2)
    throw make_error("fit_pendulum_parameters: ", used.size(),
                     " usable transitions (speed below the clip); need at least 2");
  LeastSquaresProblem p;
  p.num_parameters = 2;  // g, l
  p.num_residuals = static_cast<int>(used.size());
  p.lower = Vec{{0.0, 1e-3}};
  p.upper = Vec{{1e3, 1e3}};
  const double m = guess.m, dt = guess.dt;
  p.evaluate = [&used, m, dt](const Vec& q, Vec& r, Mat* J) {
    const double g = q(0), l = q(1);
    r.resize(static_cast<Eigen::Index>(used.size()));
    if (J) J->resize(r.size(), 2);
    for (std::size_t i = 0; i < used.size(); ++i) {
      const Transition& t = *used[i];
      const double s = std::sin(t.x(0)), u = std::clamp(t.u(0), -2.0, 2.0);
      const double pred = t.x(1) + (3.0 * g / (2.0 * l) * s + 3.0 / (m * l * l) * u) * dt;
      const auto row = static_cast<Eigen::Index>(i);
      r(row) = pred - t.next(1);
      if (J) {
        (*J)(row, 0) = 3.0 / (2.0 * l) * s * dt;
        (*J)(row, 1) = (-3.0 * g / (2.0 * l * l) * s - 6.0 / (m * l * l * l) * u) * dt;
      }
    }
    return true;
  };
  PendulumFit out;
  out.fit = solve_least_squares(p, Vec{{guess.g, guess.l}});
  out.params = guess;
  out.params.g = out.fit.parameters(0);
  out.params.l = out.fit.parameters(1);
  out.samples_used = static_cast<int>(used.size());
  return out;
}

FeatureDynamics::FeatureDynamics(Vec weights, double dt) : w_(std::move(weights)), dt_(dt) {
  if (w_.size() != kFeatures)
    throw make_error("FeatureDynamics: ", w_.size(), " weights, expected ", kFeatures);
  if (!(dt_ > 0) || !std::isfinite(dt_))
    throw make_error("FeatureDynamics: dt = ", dt_, " must be > 0");
  if (!w_.allFinite()) throw Error("FeatureDynamics: weights must be finite");
}

void FeatureDynamics::features(const Vec& x, const Vec& u, Vec& phi, Mat* d) {
  // Base variables z = (1, cos theta, sin theta, thetadot, u) and their
  // derivatives with respect to (theta, thetadot, u).
  const double c = std::cos(x(0)), s = std::sin(x(0));
  const double z[5] = {1.0, c, s, x(1), u(0)};
  const double dz[5][3] = {{0, 0, 0}, {-s, 0, 0}, {c, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  phi.resize(kFeatures);
  if (d) d->setZero(kFeatures, 3);
  int f = 0;
  for (int a = 0; a < 5; ++a)
    for (int b = a; b < 5; ++b, ++f) {  // z_a z_b with a <= b: 1, linear terms, quadratic terms
      phi(f) = z[a] * z[b];
      if (d)
        for (int j = 0; j < 3; ++j) (*d)(f, j) = dz[a][j] * z[b] + z[a] * dz[b][j];
    }
}

Vec FeatureDynamics::step(const Vec& x, const Vec& u) const {
  check_input(x, u);
  Vec phi;
  features(x, u, phi, nullptr);
  const double w = x(1) + dt_ * w_.dot(phi);
  return Vec{{x(0) + dt_ * w, w}};
}

void FeatureDynamics::jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const {
  check_input(x, u);
  Vec phi;
  Mat d;
  features(x, u, phi, &d);
  const Eigen::RowVector3d grad =
      dt_ * (w_.transpose() * d);  // d(accel * dt)/d(theta, thetadot, u)
  Fx.resize(2, 2);
  Fu.resize(2, 1);
  const double dw_dth = grad(0), dw_dw = 1.0 + grad(1), dw_du = grad(2);
  Fx << 1.0 + dt_ * dw_dth, dt_ * dw_dw, dw_dth, dw_dw;
  Fu << dt_ * dw_du, dw_du;
}

FeatureFit fit_feature_model(const std::vector<Transition>& data, double dt, double max_speed,
                             double ridge) {
  std::vector<const Transition*> used;
  for (const auto& t : data)
    if (std::abs(t.next(1)) < max_speed) used.push_back(&t);
  if (static_cast<int>(used.size()) < FeatureDynamics::kFeatures)
    throw make_error("fit_feature_model: ", used.size(), " usable transitions; need at least ",
                     FeatureDynamics::kFeatures);
  if (!(ridge >= 0)) throw make_error("fit_feature_model: ridge = ", ridge, " must be >= 0");
  const int n = static_cast<int>(used.size()), nf = FeatureDynamics::kFeatures;
  // Linear in the weights: precompute the features once.
  Mat Phi(n, nf);
  Vec target(n);
  Vec phi;
  for (int i = 0; i < n; ++i) {
    FeatureDynamics::features(used[i]->x, used[i]->u, phi, nullptr);
    Phi.row(i) = phi.transpose();
    target(i) = (used[i]->next(1) - used[i]->x(1)) / dt;  // observed acceleration
  }
  const double sqrt_ridge = std::sqrt(ridge * n);
  LeastSquaresProblem p;
  p.num_parameters = nf;
  p.num_residuals = n + nf;
  p.evaluate = [&Phi, &target, sqrt_ridge, n, nf](const Vec& w, Vec& r, Mat* J) {
    r.resize(n + nf);
    r.head(n) = Phi * w - target;
    r.tail(nf) = sqrt_ridge * w;
    if (J) {
      J->resize(n + nf, nf);
      J->topRows(n) = Phi;
      J->bottomRows(nf) = sqrt_ridge * Mat::Identity(nf, nf);
    }
    return true;
  };
  FeatureFit out;
  out.fit = solve_least_squares(p, Vec::Zero(nf));
  out.model = std::make_shared<FeatureDynamics>(out.fit.parameters, dt);
  out.samples_used = n;
  return out;
}

PredictionError prediction_error(const DiscreteDynamics& model, const std::vector<Transition>& test,
                                 int horizon) {
  if (horizon < 1) throw make_error("prediction_error: horizon = ", horizon, " must be >= 1");
  if (test.empty()) throw Error("prediction_error: no test transitions");
  auto sq_error = [](const Vec& a, const Vec& b) {
    const double dth = angle_normalize(a(0) - b(0)), dw = a(1) - b(1);
    return dth * dth + dw * dw;
  };
  PredictionError e;
  e.horizon = horizon;
  double one = 0.0, multi = 0.0;
  // A model whose prediction leaves the finite numbers (a learned model far
  // outside its data) counts as an infinite error, not as an exception.
  const auto predict = [&model](const Vec& x, const Vec& u, Vec& out) {
    try {
      out = model.step(x, u);
      return out.allFinite();
    } catch (const Error&) {
      return false;
    }
  };
  const double inf = std::numeric_limits<double>::infinity();
  Vec pred;
  for (const auto& t : test) one += predict(t.x, t.u, pred) ? sq_error(pred, t.next) : inf;
  e.one_step_rmse = std::sqrt(one / static_cast<double>(test.size()));
  // Non-overlapping segments of `horizon` consecutive transitions of one episode.
  for (std::size_t start = 0; start + horizon <= test.size(); start += horizon) {
    if (test[start].episode != test[start + horizon - 1].episode) continue;
    Vec x = test[start].x;
    bool finite = true;
    for (int k = 0; k < horizon && finite; ++k) {
      finite = predict(x, test[start + k].u, pred);
      x = pred;
    }
    multi += finite ? sq_error(x, test[start + horizon - 1].next) : inf;
    ++e.segments;
  }
  e.multi_step_rmse = e.segments > 0 ? std::sqrt(multi / e.segments) : std::nan("");
  return e;
}

}  // namespace lookahead
