// The C++ worlds as one Python class, `_lookahead.World`: reset and step with
// the conversions a Gymnasium user passes (numpy arrays of any real dtype,
// Python or numpy integers), observations as Gymnasium returns them (float32
// arrays, or a Python int for the lake). The Gymnasium surface itself (spaces,
// spec, render, seeding by None) is Python, in lookahead/envs.py.

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/registry.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace lookahead::python {

namespace {

enum class WorldKind { Pendulum, CartPole, FrozenLake };

// One world and, when it has one, its time limit. `inner_` points into
// `env_` at the typed world so its own members (reset bounds, P, uniforms)
// stay reachable through the TimeLimit.
class World {
 public:
  World(std::unique_ptr<Environment> world, WorldKind kind, int time_limit)
      : kind_(kind), inner_(world.get()) {
    if (time_limit < 0)
      throw make_error(world->name(), ": max_episode_steps = ", time_limit, " must be > 0");
    if (time_limit > 0) {
      auto limited = std::make_unique<TimeLimit>(std::move(world), time_limit);
      limit_ = limited.get();
      env_ = std::move(limited);
    } else {
      env_ = std::move(world);
    }
    action_ = env_->action_space();
  }

  py::object reset(std::uint64_t seed) { return observation_object(env_->reset(seed)); }

  // Pendulum-v1's reset options. TimeLimit::reset clears the step count; the
  // second reset then draws from the requested bounds with the same seed.
  py::object reset_pendulum(std::uint64_t seed, double x_init, double y_init) {
    env_->reset(seed);
    return observation_object(pendulum().reset(seed, PendulumResetBounds{x_init, y_init}));
  }

  py::tuple step(py::handle action) {
    const Step s = env_->step(action_vector(action));
    py::dict info;
    if (kind_ == WorldKind::FrozenLake) info["prob"] = lake().last_prob();
    return py::make_tuple(observation_object(s.observation), s.reward, s.terminated, s.truncated,
                          std::move(info));
  }

  py::object observation() const { return observation_object(env_->observation()); }

  py::object state() const {
    if (kind_ == WorldKind::FrozenLake) return py::int_(lake().current_state());
    const Vec s = env_->state();
    py::array_t<double> out(s.size());
    for (Eigen::Index i = 0; i < s.size(); ++i) out.mutable_at(i) = s(i);
    return out;
  }

  void set_state(py::handle value) {
    if (kind_ == WorldKind::FrozenLake) {
      env_->set_state(
          Vec::Constant(1, static_cast<double>(integer_value(value, env_->name(), "state"))));
      return;
    }
    env_->set_state(real_vector(value, inner_->state().size(), env_->name(), "state"));
  }

  std::string name() const { return env_->name(); }
  int max_episode_steps() const { return limit_ != nullptr ? limit_->max_steps() : 0; }
  int elapsed_steps() const { return env_->elapsed_steps(); }
  bool discrete_actions() const { return action_.is_discrete(); }
  int num_actions() const { return action_.n; }
  std::vector<double> action_low() const { return {action_.low.begin(), action_.low.end()}; }
  std::vector<double> action_high() const { return {action_.high.begin(), action_.high.end()}; }

  Params params() const {
    if (kind_ == WorldKind::Pendulum) {
      const PendulumParams& p = pendulum().params();
      return {{"g", p.g},
              {"m", p.m},
              {"l", p.l},
              {"dt", p.dt},
              {"max_speed", p.max_speed},
              {"max_torque", p.max_torque}};
    }
    if (kind_ == WorldKind::CartPole) {
      const CartPoleParams& p = cartpole().params();
      return {{"gravity", p.gravity},
              {"masscart", p.masscart},
              {"masspole", p.masspole},
              {"length", p.length},
              {"force_mag", p.force_mag},
              {"tau", p.tau},
              {"theta_threshold", p.theta_threshold},
              {"x_threshold", p.x_threshold},
              {"sutton_barto_reward", p.sutton_barto_reward ? 1.0 : 0.0}};
    }
    const FrozenLakeOptions& o = lake().options();
    return {{"success_rate", o.success_rate},
            {"reward_goal", o.reward_schedule[0]},
            {"reward_hole", o.reward_schedule[1]},
            {"reward_frozen", o.reward_schedule[2]},
            {"is_slippery", o.slippery ? 1.0 : 0.0}};
  }

  // FrozenLake only.
  std::vector<std::string> map_lines() const { return lake().map().lines(); }
  int num_states() const { return lake().num_states(); }
  double last_prob() const { return lake().last_prob(); }
  double last_uniform() const { return lake().last_uniform(); }
  void queue_uniforms(std::vector<double> uniforms) { lake().queue_uniforms(std::move(uniforms)); }
  /// P[s][a] as Gymnasium lists it: (prob, next_state, reward, terminated).
  std::vector<std::tuple<double, int, double, bool>> transitions(int s, int a) const {
    std::vector<std::tuple<double, int, double, bool>> out;
    for (const auto& t : lake().transitions(s, a))
      out.emplace_back(t.prob, t.next_state, t.reward, t.terminated);
    return out;
  }

 private:
  Vec action_vector(py::handle action) const {
    if (!action_.is_discrete()) return real_vector(action, action_.dim(), env_->name(), "action");
    const long long a = integer_value(action, env_->name(), "action");
    return Vec::Constant(1, static_cast<double>(a));  // the range is checked by the world
  }

  py::object observation_object(const Vec& obs) const {
    if (kind_ == WorldKind::FrozenLake) return py::int_(static_cast<long long>(obs(0)));
    // The C++ worlds already round each entry to float32, as Gymnasium does.
    py::array_t<float> out(obs.size());
    float* data = out.mutable_data();
    for (Eigen::Index i = 0; i < obs.size(); ++i) data[i] = static_cast<float>(obs(i));
    return out;
  }

  PendulumEnv& pendulum() const { return *static_cast<PendulumEnv*>(inner_); }
  CartPoleEnv& cartpole() const { return *static_cast<CartPoleEnv*>(inner_); }
  FrozenLakeEnv& lake() const {
    if (kind_ != WorldKind::FrozenLake)
      throw make_error(env_->name(), ": this applies to FrozenLake only");
    return *static_cast<FrozenLakeEnv*>(inner_);
  }

  WorldKind kind_;
  std::unique_ptr<Environment> env_;
  Environment* inner_ = nullptr;
  TimeLimit* limit_ = nullptr;
  ActionSpace action_;
};

World make_pendulum(const Params& params, int time_limit) {
  check_parameter_names("Pendulum-v1", params, parameter_names("pendulum"));
  return World(std::make_unique<PendulumEnv>(pendulum_params(params)), WorldKind::Pendulum,
               time_limit);
}

World make_cartpole(const std::string& id, const Params& params, bool sutton_barto_reward,
                    int time_limit) {
  if (id != "CartPole-v1" && id != "CartPole-v0")
    throw make_error("unknown CartPole id '", id, "' (valid: CartPole-v1, CartPole-v0)");
  check_parameter_names(id, params, parameter_names("cartpole"));
  CartPoleParams p = cartpole_params(params);
  p.sutton_barto_reward = sutton_barto_reward;
  return World(std::make_unique<CartPoleEnv>(p, id), WorldKind::CartPole, time_limit);
}

World make_frozen_lake(const std::string& id, const std::string& map_text, bool slippery,
                       const Params& params, int time_limit) {
  if (id != "FrozenLake-v1" && id != "FrozenLake8x8-v1")
    throw make_error("unknown FrozenLake id '", id, "' (valid: FrozenLake-v1, FrozenLake8x8-v1)");
  check_parameter_names(id, params, parameter_names("frozenlake"));
  FrozenLakeOptions o;
  o.slippery = slippery;
  o.success_rate = param(params, "success_rate", o.success_rate);
  o.reward_schedule = {param(params, "reward_goal", o.reward_schedule[0]),
                       param(params, "reward_hole", o.reward_schedule[1]),
                       param(params, "reward_frozen", o.reward_schedule[2])};
  o.validate();
  return World(std::make_unique<FrozenLakeEnv>(FrozenLakeMap::from_text(map_text), o, id),
               WorldKind::FrozenLake, time_limit);
}

}  // namespace

void bind_worlds(py::module_& m) {
  py::class_<World>(m, "World", "One C++ world (and its time limit); wrapped by lookahead.Env.")
      .def("reset", &World::reset, py::arg("seed"))
      .def("reset_pendulum", &World::reset_pendulum, py::arg("seed"), py::arg("x_init"),
           py::arg("y_init"))
      .def("step", &World::step, py::arg("action"))
      .def("observation", &World::observation)
      .def_property("state", &World::state, &World::set_state)
      .def_property_readonly("name", &World::name)
      .def_property_readonly("max_episode_steps", &World::max_episode_steps)
      .def_property_readonly("elapsed_steps", &World::elapsed_steps)
      .def_property_readonly("discrete_actions", &World::discrete_actions)
      .def_property_readonly("num_actions", &World::num_actions)
      .def_property_readonly("action_low", &World::action_low)
      .def_property_readonly("action_high", &World::action_high)
      .def("params", &World::params)
      .def("map_lines", &World::map_lines)
      .def_property_readonly("num_states", &World::num_states)
      .def_property_readonly("last_prob", &World::last_prob)
      .def_property_readonly("last_uniform", &World::last_uniform)
      .def("queue_uniforms", &World::queue_uniforms, py::arg("uniforms"))
      .def("transitions", &World::transitions, py::arg("state"), py::arg("action"));

  m.def("make_pendulum", &make_pendulum, py::arg("params"), py::arg("time_limit"));
  m.def("make_cartpole", &make_cartpole, py::arg("id"), py::arg("params"),
        py::arg("sutton_barto_reward"), py::arg("time_limit"));
  m.def("make_frozen_lake", &make_frozen_lake, py::arg("id"), py::arg("map_text"),
        py::arg("slippery"), py::arg("params"), py::arg("time_limit"));
  m.def(
      "frozen_lake_map", [](const std::string& name) { return FrozenLakeMap::named(name).lines(); },
      py::arg("name"), "Gymnasium's MAPS[name] for name 4x4 or 8x8, one string per row.");
  m.def(
      "random_frozen_lake_map",
      [](int size, double p, std::uint64_t seed) {
        return FrozenLakeMap::random(size, p, seed).lines();
      },
      py::arg("size"), py::arg("p"), py::arg("seed"));
  m.def("registered_time_limit", &registered_time_limit, py::arg("name"),
        "The TimeLimit Gymnasium registers for a registry name (pendulum, cartpole, ...).");
}

}  // namespace lookahead::python
