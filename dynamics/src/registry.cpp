#include <lookahead/dynamics/registry.hpp>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/pendulum.hpp>

namespace lookahead {

namespace {

bool is_cartpole(const std::string& n) {
  return n == "cartpole" || n == "cartpole-v0";
}
bool is_frozenlake(const std::string& n) {
  return n == "frozenlake" || n == "frozenlake8x8";
}

void require_known(const std::string& name) {
  for (const auto& n : environment_names())
    if (n == name) return;
  throw make_error("unknown environment '", name, "' (valid: ", join(environment_names()), ")");
}

}  // namespace

void check_parameter_names(const std::string& who, const std::map<std::string, double>& params,
                           const std::vector<std::string>& valid) {
  for (const auto& [key, value] : params) {
    bool ok = false;
    for (const auto& v : valid) ok = ok || v == key;
    if (!ok) throw make_error(who, ": unknown parameter '", key, "' (valid: ", join(valid), ")");
  }
}

std::vector<std::string> environment_names() {
  return {"pendulum", "cartpole", "cartpole-v0", "frozenlake", "frozenlake8x8"};
}

std::vector<std::string> parameter_names(const std::string& env_name) {
  require_known(env_name);
  if (env_name == "pendulum") return {"g", "m", "l", "dt", "max_speed", "max_torque"};
  if (is_cartpole(env_name))
    return {"gravity",   "masscart", "masspole",        "length",
            "force_mag", "tau",      "theta_threshold", "x_threshold"};
  return {"success_rate", "reward_goal", "reward_hole", "reward_frozen"};
}

int registered_time_limit(const std::string& env_name) {
  require_known(env_name);
  if (env_name == "pendulum") return 200;
  if (env_name == "cartpole") return 500;
  if (env_name == "cartpole-v0") return 200;
  if (env_name == "frozenlake") return 100;
  return 200;  // frozenlake8x8
}

std::unique_ptr<Environment> make_environment(const EnvSpec& spec) {
  require_known(spec.name);
  check_parameter_names(spec.name, spec.params, parameter_names(spec.name));
  if (!is_frozenlake(spec.name) && (!spec.map.empty() || spec.slippery || spec.one_hot))
    throw make_error(spec.name, ": map, slippery and one_hot apply to frozenlake only");
  auto get = [&spec](const char* key, double fallback) {
    const auto it = spec.params.find(key);
    return it == spec.params.end() ? fallback : it->second;
  };

  std::unique_ptr<Environment> env;
  if (spec.name == "pendulum") {
    PendulumParams p;
    p.g = get("g", p.g);
    p.m = get("m", p.m);
    p.l = get("l", p.l);
    p.dt = get("dt", p.dt);
    p.max_speed = get("max_speed", p.max_speed);
    p.max_torque = get("max_torque", p.max_torque);
    env = std::make_unique<PendulumEnv>(p);
  } else if (is_cartpole(spec.name)) {
    CartPoleParams p;
    p.gravity = get("gravity", p.gravity);
    p.masscart = get("masscart", p.masscart);
    p.masspole = get("masspole", p.masspole);
    p.length = get("length", p.length);
    p.force_mag = get("force_mag", p.force_mag);
    p.tau = get("tau", p.tau);
    p.theta_threshold = get("theta_threshold", p.theta_threshold);
    p.x_threshold = get("x_threshold", p.x_threshold);
    env = std::make_unique<CartPoleEnv>(p, spec.name == "cartpole" ? "CartPole-v1" : "CartPole-v0");
  } else {
    FrozenLakeOptions o;
    o.slippery = spec.slippery;
    o.success_rate = get("success_rate", o.success_rate);
    o.reward_schedule = {get("reward_goal", o.reward_schedule[0]),
                         get("reward_hole", o.reward_schedule[1]),
                         get("reward_frozen", o.reward_schedule[2])};
    o.validate();
    std::string map = spec.map.empty() ? (spec.name == "frozenlake" ? "4x4" : "8x8") : spec.map;
    FrozenLakeMap m =
        (map == "4x4" || map == "8x8") ? FrozenLakeMap::named(map) : FrozenLakeMap::from_file(map);
    const int states = m.num_states();
    env = std::make_unique<FrozenLakeEnv>(
        std::move(m), o, spec.name == "frozenlake" ? "FrozenLake-v1" : "FrozenLake8x8-v1");
    if (spec.one_hot) env = std::make_unique<OneHotObservation>(std::move(env), states);
  }

  const int limit = spec.time_limit ? *spec.time_limit : registered_time_limit(spec.name);
  if (limit < 0) throw make_error(spec.name, ": time limit ", limit, " must be >= 0 (0 = none)");
  if (limit == 0) return env;
  return std::make_unique<TimeLimit>(std::move(env), limit);
}

}  // namespace lookahead
