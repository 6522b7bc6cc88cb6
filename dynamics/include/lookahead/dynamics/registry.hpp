#pragma once
/// \file
/// Environments by name, with physical parameters and time limits, as the CLI
/// and experiment files name them.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>

namespace lookahead {

/// Which environment to build.
struct EnvSpec {
  /// One of environment_names(): pendulum, cartpole, cartpole-v0, frozenlake, frozenlake8x8.
  std::string name = "pendulum";
  /// FrozenLake map: "4x4", "8x8" or a file path; empty means the registered
  /// default (4x4 for frozenlake, 8x8 for frozenlake8x8).
  std::string map;
  bool slippery = false;  ///< FrozenLake only
  /// FrozenLake only: observations as one-hot vectors of the map's size (a
  /// network's input) instead of one element holding the state index.
  bool one_hot = false;
  /// Physical parameters by name (see parameter_names(name)); unknown names are errors.
  std::map<std::string, double> params;
  /// nullopt: the limit Gymnasium registers; 0: no limit; n > 0: n steps.
  std::optional<int> time_limit;
};

/// The names make_environment accepts.
std::vector<std::string> environment_names();
/// The parameter names an environment accepts in EnvSpec::params.
std::vector<std::string> parameter_names(const std::string& env_name);
/// The time limit Gymnasium registers: Pendulum-v1 200, CartPole-v1 500,
/// CartPole-v0 200, FrozenLake-v1 100 (whatever the map), FrozenLake8x8-v1 200.
int registered_time_limit(const std::string& env_name);
/// Builds the environment, wrapped in TimeLimit unless the limit is 0. Throws
/// Error for an unknown name or parameter (listing the valid ones), a bad value,
/// or a malformed map.
std::unique_ptr<Environment> make_environment(const EnvSpec& spec);

/// Throws Error unless every key of `params` is in `valid`; `who` names the
/// model in the message, which lists the valid names.
void check_parameter_names(const std::string& who, const std::map<std::string, double>& params,
                           const std::vector<std::string>& valid);

}  // namespace lookahead
