#include <lookahead/dynamics/dynamics_environment.hpp>

#include <cmath>
#include <numbers>

#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/random.hpp>

namespace lookahead {

DynamicsEnvironment::DynamicsEnvironment(std::shared_ptr<const DiscreteDynamics> dynamics,
                                         Reward reward, Vec u_min, Vec u_max,
                                         std::function<Vec(std::uint64_t)> reset_state,
                                         std::string id)
    : dynamics_(std::move(dynamics)),
      reward_(std::move(reward)),
      u_min_(std::move(u_min)),
      u_max_(std::move(u_max)),
      reset_state_(std::move(reset_state)),
      id_(std::move(id)) {
  if (!dynamics_ || !reward_ || !reset_state_)
    throw Error("DynamicsEnvironment: dynamics, reward and reset_state must be given");
  if (u_min_.size() != dynamics_->nu() || u_max_.size() != dynamics_->nu())
    throw make_error("DynamicsEnvironment: bounds have ", u_min_.size(), " and ", u_max_.size(),
                     " entries, nu = ", dynamics_->nu());
  state_ = Vec::Zero(dynamics_->nx());
}

Vec DynamicsEnvironment::reset(std::uint64_t seed) {
  set_state(reset_state_(seed));
  elapsed_ = 0;
  return state_;
}

Step DynamicsEnvironment::step(const Vec& action) {
  if (!was_reset_) throw make_error(id_, ": call reset() before step()");
  action_space().validate(action, id_);
  const Vec u = action.cwiseMax(u_min_).cwiseMin(u_max_);
  Step s;
  s.reward = reward_(state_, u);
  state_ = dynamics_->step(state_, u);
  ++elapsed_;
  s.observation = state_;
  return s;
}

void DynamicsEnvironment::set_state(const Vec& state) {
  if (state.size() != dynamics_->nx())
    throw make_error(id_, ": state has ", state.size(), " entries, expected ", dynamics_->nx());
  if (!state.allFinite()) throw make_error(id_, ": the state is not finite");
  state_ = state;
  was_reset_ = true;
}

std::unique_ptr<Environment> DynamicsEnvironment::clone() const {
  return std::make_unique<DynamicsEnvironment>(*this);
}

std::unique_ptr<Environment> make_cvode_pendulum_plant(double rtol) {
  const PendulumParams p;
  auto model = std::make_shared<CvodeDynamics>(
      std::make_shared<GymPendulumOde>(GymPendulumOdeParams{.g = p.g, .m = p.m, .l = p.l}), p.dt,
      CvodeOptions{.rtol = rtol, .atol = rtol});
  return std::make_unique<DynamicsEnvironment>(
      model, [p](const Vec& x, const Vec& u) { return pendulum_reward(p, x, u(0)); },
      Vec::Constant(1, -p.max_torque), Vec::Constant(1, p.max_torque),
      [](std::uint64_t seed) {
        Rng rng(seed);
        const double th = rng.uniform(-std::numbers::pi, std::numbers::pi);
        return Vec{{th, rng.uniform(-1.0, 1.0)}};
      },
      "Pendulum-v1-cvode");
}

}  // namespace lookahead
