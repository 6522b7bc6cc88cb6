#pragma once
/// \file
/// An Environment made from any DiscreteDynamics and a reward function: the
/// way to use a model as a plant (e.g. the CVODE-integrated pendulum under an
/// MPC whose model is the Gym step). The observation is the state.

#include <functional>
#include <memory>
#include <string>

#include <lookahead/dynamics/discrete_dynamics.hpp>
#include <lookahead/dynamics/environment.hpp>

namespace lookahead {

class DynamicsEnvironment final : public Environment {
 public:
  /// reward(x, u) is evaluated on the state before the step with the control
  /// clipped into the box (as Pendulum-v1 computes its reward).
  using Reward = std::function<double(const Vec& x, const Vec& u)>;
  /// `reset_state` gives the start state of reset(seed) (it may draw from the
  /// seed or ignore it). Never terminates; wrap it in TimeLimit.
  DynamicsEnvironment(std::shared_ptr<const DiscreteDynamics> dynamics, Reward reward, Vec u_min,
                      Vec u_max, std::function<Vec(std::uint64_t)> reset_state, std::string id);

  Vec reset(std::uint64_t seed) override;
  Step step(const Vec& action) override;
  ActionSpace action_space() const override { return ActionSpace::box(u_min_, u_max_); }
  int observation_dim() const override { return dynamics_->nx(); }
  Vec observation() const override { return state_; }
  Vec state() const override { return state_; }
  void set_state(const Vec& state) override;
  std::unique_ptr<Environment> clone() const override;
  std::string name() const override { return id_; }
  int elapsed_steps() const override { return elapsed_; }

 private:
  std::shared_ptr<const DiscreteDynamics> dynamics_;
  Reward reward_;
  Vec u_min_, u_max_;
  std::function<Vec(std::uint64_t)> reset_state_;
  std::string id_;
  Vec state_;
  int elapsed_ = 0;
  bool was_reset_ = false;
};

/// Gymnasium's pendulum in continuous time (GymPendulumOde integrated by
/// CVODE over dt = 0.05 with the torque held), with Pendulum-v1's reward and
/// torque box and reset distribution: the plant of the model-mismatch
/// experiments. No speed clip (the ODE has none).
std::unique_ptr<Environment> make_cvode_pendulum_plant(double rtol = 1e-10);

}  // namespace lookahead
