#include <lookahead/dynamics/pendulum.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

void require_positive(const char* field, double v) {
  if (!std::isfinite(v) || v <= 0)
    throw make_error("PendulumParams: ", field, " = ", v, " must be > 0");
}

// Python's x**2 calls libm pow, which can differ from x*x in the last bit.
// The exponent is read through a volatile so the compiler cannot fold
// pow(x, 2.0) into x*x, keeping the reward bit-identical to Gymnasium's.
double python_square(double x) {
  static volatile double two = 2.0;
  return std::pow(x, two);
}

}  // namespace

void PendulumParams::validate() const {
  if (!std::isfinite(g) || g < 0) throw make_error("PendulumParams: g = ", g, " must be >= 0");
  require_positive("m", m);
  require_positive("l", l);
  require_positive("dt", dt);
  require_positive("max_speed", max_speed);
  require_positive("max_torque", max_torque);
}

double angle_normalize(double x) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  // NumPy's floor-mod: the remainder takes the sign of the divisor.
  double r = std::fmod(x + std::numbers::pi, two_pi);
  if (r != 0.0) {
    if (r < 0) r += two_pi;
  } else {
    r = 0.0;
  }
  return r - std::numbers::pi;
}

double pendulum_reward(const PendulumParams& /*p*/, const Vec& x, double u) {
  return -(python_square(angle_normalize(x(0))) + 0.1 * python_square(x(1)) +
           0.001 * python_square(u));
}

GymPendulumDynamics::GymPendulumDynamics(PendulumParams p) : p_(p) {
  p_.validate();
  k_sin_ = 3.0 * p_.g / (2.0 * p_.l);
  k_u_ = 3.0 / (p_.m * python_square(p_.l));
}

Vec GymPendulumDynamics::step(const Vec& x, const Vec& u) const {
  Vec next(2);
  step_into(x, u, next);
  return next;
}

void GymPendulumDynamics::step_into(const Vec& x, const Vec& u, Vec& next) const {
  check_input(x, u);
  const double uc = std::clamp(u(0), -p_.max_torque, p_.max_torque);
  const double th = x(0);
  const double thdot = x(1);
  // Same operation order as Gymnasium, so results are bit-identical.
  double newthdot = thdot + (k_sin_ * std::sin(th) + k_u_ * uc) * p_.dt;
  newthdot = std::clamp(newthdot, -p_.max_speed, p_.max_speed);
  next.resize(2);
  next(0) = th + newthdot * p_.dt;
  next(1) = newthdot;
}

void GymPendulumDynamics::jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const {
  check_input(x, u);
  const double torque_rate = std::abs(u(0)) <= p_.max_torque ? 1.0 : 0.0;
  const double uc = std::clamp(u(0), -p_.max_torque, p_.max_torque);
  const double k_sin = k_sin_;
  const double k_u = k_u_;
  const double unclipped = x(1) + (k_sin * std::sin(x(0)) + k_u * uc) * p_.dt;
  const double speed_rate = std::abs(unclipped) < p_.max_speed ? 1.0 : 0.0;
  const double dw_dth = speed_rate * k_sin * std::cos(x(0)) * p_.dt;
  const double dw_dw = speed_rate;
  const double dw_du = speed_rate * k_u * p_.dt * torque_rate;
  Fx.resize(2, 2);
  Fu.resize(2, 1);
  Fx << 1.0 + p_.dt * dw_dth, p_.dt * dw_dw, dw_dth, dw_dw;
  Fu << p_.dt * dw_du, dw_du;
}

PendulumEnv::PendulumEnv(PendulumParams p) : dynamics_(p) {}

Vec PendulumEnv::reset(std::uint64_t seed, const PendulumResetBounds& bounds) {
  if (!std::isfinite(bounds.x_init) || !std::isfinite(bounds.y_init))
    throw make_error("Pendulum-v1 reset: bounds x_init = ", bounds.x_init,
                     ", y_init = ", bounds.y_init, " must be finite");
  rng_.reseed(seed);
  const double x = std::abs(bounds.x_init);
  const double y = std::abs(bounds.y_init);
  state_(0) = rng_.uniform(-x, x);
  state_(1) = rng_.uniform(-y, y);
  elapsed_ = 0;
  was_reset_ = true;
  return observation();
}

Step PendulumEnv::step(const Vec& action) {
  if (!was_reset_) throw Error("Pendulum-v1: call reset() before step()");
  action_space().validate(action, "Pendulum-v1");
  const PendulumParams& p = params();
  const double uc = std::clamp(action(0), -p.max_torque, p.max_torque);
  Step s;
  s.reward = pendulum_reward(p, state_, uc);
  state_ = dynamics_.step(state_, action);
  ++elapsed_;
  s.observation = observation();
  return s;
}

ActionSpace PendulumEnv::action_space() const {
  return ActionSpace::box(Vec::Constant(1, -params().max_torque),
                          Vec::Constant(1, params().max_torque));
}

Vec PendulumEnv::observation() const {
  Vec o(3);
  o << static_cast<float>(std::cos(state_(0))), static_cast<float>(std::sin(state_(0))),
      static_cast<float>(state_(1));
  return o;
}

void PendulumEnv::set_state(const Vec& state) {
  if (state.size() != 2)
    throw make_error("Pendulum-v1: state has ", state.size(),
                     " entries, expected 2 (theta, thetadot)");
  for (Eigen::Index i = 0; i < 2; ++i)
    if (!std::isfinite(state(i)))
      throw make_error("Pendulum-v1: state[", i, "] = ", state(i), " is not finite");
  state_ = state;
  // Setting a state is how the reference cases start, so it also allows stepping.
  was_reset_ = true;
}

std::unique_ptr<Environment> PendulumEnv::clone() const {
  return std::make_unique<PendulumEnv>(*this);
}

std::string pendulum_dynamics_tag(const PendulumParams& p) {
  std::ostringstream os;
  os << "Pendulum-v1 g=" << p.g << " m=" << p.m << " l=" << p.l << " dt=" << p.dt
     << " max_speed=" << p.max_speed << " max_torque=" << p.max_torque;
  return os.str();
}

}  // namespace lookahead
