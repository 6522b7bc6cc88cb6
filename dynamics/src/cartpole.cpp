#include <lookahead/dynamics/cartpole.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

void CartPoleParams::validate() const {
  auto positive = [](const char* field, double v) {
    if (!std::isfinite(v) || v <= 0)
      throw make_error("CartPoleParams: ", field, " = ", v, " must be > 0");
  };
  if (!std::isfinite(gravity) || gravity < 0)
    throw make_error("CartPoleParams: gravity = ", gravity, " must be >= 0");
  positive("masscart", masscart);
  positive("masspole", masspole);
  positive("length", length);
  positive("force_mag", force_mag);
  positive("tau", tau);
  positive("theta_threshold", theta_threshold);
  positive("x_threshold", x_threshold);
}

CartPoleDynamics::CartPoleDynamics(CartPoleParams p) : p_(p) {
  p_.validate();
}

Vec CartPoleDynamics::step(const Vec& s, const Vec& u) const {
  check_input(s, u);
  const double x = s(0), x_dot = s(1), theta = s(2), theta_dot = s(3);
  const double force = u(0);
  const double total_mass = p_.total_mass();
  const double pml = p_.polemass_length();
  const double costheta = std::cos(theta);
  const double sintheta = std::sin(theta);
  // Gymnasium's operation order, for bit-identical trajectories.
  const double temp = (force + pml * (theta_dot * theta_dot) * sintheta) / total_mass;
  const double thetaacc =
      (p_.gravity * sintheta - costheta * temp) /
      (p_.length * (4.0 / 3.0 - p_.masspole * (costheta * costheta) / total_mass));
  const double xacc = temp - pml * thetaacc * costheta / total_mass;
  Vec next(4);
  next << x + p_.tau * x_dot, x_dot + p_.tau * xacc, theta + p_.tau * theta_dot,
      theta_dot + p_.tau * thetaacc;
  return next;
}

void CartPoleDynamics::jacobians(const Vec& s, const Vec& u, Mat& Fx, Mat& Fu) const {
  check_input(s, u);
  const double theta = s(2), w = s(3), force = u(0);
  const double M = p_.total_mass();
  const double pml = p_.polemass_length();
  const double c = std::cos(theta), sn = std::sin(theta);
  const double tau = p_.tau;

  const double temp = (force + pml * w * w * sn) / M;
  const double dtemp_dth = pml * w * w * c / M;
  const double dtemp_dw = 2.0 * pml * w * sn / M;
  const double dtemp_df = 1.0 / M;

  const double num = p_.gravity * sn - c * temp;
  const double dnum_dth = p_.gravity * c + sn * temp - c * dtemp_dth;
  const double dnum_dw = -c * dtemp_dw;
  const double dnum_df = -c * dtemp_df;

  const double den = p_.length * (4.0 / 3.0 - p_.masspole * c * c / M);
  const double dden_dth = p_.length * 2.0 * p_.masspole * c * sn / M;

  const double thacc = num / den;
  const double dthacc_dth = (dnum_dth * den - num * dden_dth) / (den * den);
  const double dthacc_dw = dnum_dw / den;
  const double dthacc_df = dnum_df / den;

  // xacc = temp - pml * thacc * cos(theta) / M
  const double dxacc_dth = dtemp_dth - pml / M * (dthacc_dth * c - thacc * sn);
  const double dxacc_dw = dtemp_dw - pml / M * c * dthacc_dw;
  const double dxacc_df = dtemp_df - pml / M * c * dthacc_df;

  Fx.setZero(4, 4);
  Fx(0, 0) = 1.0;
  Fx(0, 1) = tau;
  Fx(1, 1) = 1.0;
  Fx(1, 2) = tau * dxacc_dth;
  Fx(1, 3) = tau * dxacc_dw;
  Fx(2, 2) = 1.0;
  Fx(2, 3) = tau;
  Fx(3, 2) = tau * dthacc_dth;
  Fx(3, 3) = 1.0 + tau * dthacc_dw;
  Fu.setZero(4, 1);
  Fu(1, 0) = tau * dxacc_df;
  Fu(3, 0) = tau * dthacc_df;
}

bool CartPoleDynamics::is_terminal(const Vec& s) const {
  return s(0) < -p_.x_threshold || s(0) > p_.x_threshold || s(2) < -p_.theta_threshold ||
         s(2) > p_.theta_threshold;
}

CartPoleEnv::CartPoleEnv(CartPoleParams p, std::string id) : dynamics_(p), id_(std::move(id)) {}

Vec CartPoleEnv::reset(std::uint64_t seed) {
  rng_.reseed(seed);
  for (int i = 0; i < 4; ++i) state_(i) = rng_.uniform(-0.05, 0.05);
  elapsed_ = 0;
  was_reset_ = true;
  steps_beyond_terminated_.reset();
  return observation();
}

Step CartPoleEnv::step(const Vec& action) {
  if (!was_reset_) throw make_error(id_, ": call reset() before step()");
  action_space().validate(action, id_);
  const CartPoleParams& p = params();
  const Vec force = Vec::Constant(1, action(0) == 1.0 ? p.force_mag : -p.force_mag);
  state_ = dynamics_.step(state_, force);
  ++elapsed_;
  Step s;
  s.terminated = dynamics_.is_terminal(state_);
  if (!s.terminated) {
    s.reward = p.sutton_barto_reward ? 0.0 : 1.0;
  } else if (!steps_beyond_terminated_) {
    steps_beyond_terminated_ = 0;
    s.reward = p.sutton_barto_reward ? -1.0 : 1.0;
  } else {
    ++*steps_beyond_terminated_;
    s.reward = p.sutton_barto_reward ? -1.0 : 0.0;
  }
  s.observation = observation();
  return s;
}

Vec CartPoleEnv::observation() const {
  Vec o(4);
  for (int i = 0; i < 4; ++i) o(i) = static_cast<float>(state_(i));
  return o;
}

void CartPoleEnv::set_state(const Vec& state) {
  if (state.size() != 4)
    throw make_error(id_, ": state has ", state.size(),
                     " entries, expected 4 (x, x_dot, theta, theta_dot)");
  for (Eigen::Index i = 0; i < 4; ++i)
    if (!std::isfinite(state(i)))
      throw make_error(id_, ": state[", i, "] = ", state(i), " is not finite");
  state_ = state;
  was_reset_ = true;
}

std::unique_ptr<Environment> CartPoleEnv::clone() const {
  return std::make_unique<CartPoleEnv>(*this);
}

}  // namespace lookahead
