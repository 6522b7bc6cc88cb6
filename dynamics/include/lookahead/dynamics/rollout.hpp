#pragma once
/// \file
/// Replays an action sequence in any world and records the trajectory in the
/// reference files' format, so every reference case can be reproduced.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/registry.hpp>

namespace lookahead {

struct RolloutSpec {
  /// The world: an EnvSpec name, or "pendulum-ode" (angle from hanging down,
  /// params g, m, l, b) / "pendulum-ode-gym" (Gymnasium's convention, params
  /// g, m, l), integrated by CVODE over each interval of `dt`.
  EnvSpec env;
  std::uint64_t seed = 0;   ///< reset seed
  std::optional<Vec> init;  ///< start state, set after reset
  double dt = 0.01;         ///< ODE worlds only: the control/sample interval
  CvodeOptions cvode{.method = CvodeOptions::Method::Adams, .rtol = 1e-12, .atol = 1e-12};
  std::vector<double> actions;  ///< one per step (the scalar action or torque)
  /// FrozenLake only: the uniform draw of each step, replacing the generator's.
  std::vector<double> uniforms;
  /// FrozenLake only: the value to record as reset's draw in row 0.
  std::optional<double> reset_uniform;
};

struct RolloutResult {
  /// Columns as the reference files: Pendulum
  /// step,theta,thetadot,action,reward,obs_cos,obs_sin,obs_thdot; CartPole
  /// step,x,x_dot,theta,theta_dot,action,reward,terminated,truncated;
  /// FrozenLake step,state,action,reward,terminated,truncated,prob,uniform;
  /// ODE t,theta,thetadot,energy. Row 0 is the start state.
  CsvTable table;
  int steps = 0;
  double total_reward = 0.0;  ///< 0 for the ODE worlds, which have no reward
  bool terminated = false;
  bool truncated = false;
  /// Actions left over when the episode ended before the sequence did.
  std::size_t unused_actions = 0;
  Vec final_state;
};

/// Every world rollout() accepts.
std::vector<std::string> rollout_world_names();

/// Replays spec.actions from the start state until they run out or the
/// episode terminates or is truncated. Throws Error on bad input (unknown
/// world, bad parameter, wrong-size init, NaN action, uniforms given for a
/// world other than FrozenLake or fewer uniforms than actions, a step whose
/// state, reward or energy overflows to a non-finite number) and
/// IntegrationError naming the action when CVODE fails.
RolloutResult rollout(const RolloutSpec& spec);

}  // namespace lookahead
