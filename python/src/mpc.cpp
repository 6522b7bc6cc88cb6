// The pendulum MPC of `lookahead mpc` as `_lookahead.PendulumMpc`: one
// controller (any solver by name, the model inside it, the plant its closed
// loop runs on) with act(state) and run(init, steps). The solve runs without
// the GIL, so Python threads can run controllers side by side.

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/mpc/terminal_value.hpp>

#include "bindings.hpp"
#include "interrupt.hpp"

namespace py = pybind11;

namespace lookahead::python {

namespace {

// A pendulum state (theta, theta_dot) from any real array-like of 2 finite
// entries; anything else names the argument.
Vec pendulum_state(py::handle value, const char* what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a || a.ndim() != 1 || a.shape(0) != 2)
    throw make_error("PendulumMpc: ", what, " must be 2 numbers (theta, theta_dot)");
  Vec x(2);
  for (int i = 0; i < 2; ++i) {
    x(i) = a.at(i);
    if (!std::isfinite(x(i)))
      throw make_error("PendulumMpc: ", what, "[", i, "] = ", x(i), " is not finite");
  }
  return x;
}

class PendulumMpc {
 public:
  PendulumMpc(const std::string& solver, int horizon, std::optional<int> iterations,
              std::optional<double> eps, std::optional<int> samples, const std::string& model,
              const std::string& plant, std::uint64_t seed, const std::string& terminal_value,
              int cold_start_iterations, int switch_restarts)
      : config_(make_config(solver, horizon, iterations, eps, samples, model, plant, seed,
                            terminal_value, cold_start_iterations, switch_restarts)),
        controller_(pendulum_mpc_problem(config_, &report_), make_solver(config_.solver),
                    options(config_)) {}

  double act(py::handle state) {
    const Vec x = pendulum_state(state, "state");
    Vec u;
    {
      py::gil_scoped_release release;
      u = controller_.act(x);
    }
    return u(0);
  }

  py::dict run(py::handle init, int steps) {
    if (steps < 1 || steps > 10000000)
      throw make_error("PendulumMpc.run: steps = ", steps, " must be in [1, 10000000]");
    const Vec x0 = pendulum_state(init, "init");
    ClosedLoopResult r;
    {
      const InterruptScope interrupt;
      const py::gil_scoped_release release;
      TimeLimit env(make_pendulum_plant(config_), steps);
      env.reset(config_.seed);
      env.set_state(x0);
      controller_.reset();
      r = run_closed_loop(env, controller_, steps);
    }
    return episode_dict(r);
  }

  // `episodes` closed loops of `steps` steps on `threads` threads, as
  // `lookahead mpc --batch`: episode 0 from `init`, episode i > 0 from the
  // plant's reset(seed + i); each with its own controller (the model of this
  // one, fitted again for a learned model from the same data).
  py::dict run_batch(py::handle init, int steps, int episodes, int threads) {
    if (steps < 1 || steps > 10000000)
      throw make_error("PendulumMpc.run_batch: steps = ", steps, " must be in [1, 10000000]");
    if (episodes < 1 || episodes > 100000)
      throw make_error("PendulumMpc.run_batch: episodes = ", episodes, " must be in [1, 100000]");
    if (threads < 1 || threads > 256)
      throw make_error("PendulumMpc.run_batch: threads = ", threads, " must be in [1, 256]");
    PendulumMpcConfig c = config_;
    c.init = pendulum_state(init, "init");
    c.steps = steps;
    c.batch = episodes;
    c.threads = threads;
    c.validate();
    PendulumMpcRun run;
    {
      const InterruptScope interrupt;
      const py::gil_scoped_release release;
      run = run_pendulum_mpc(c);
    }
    py::list list;
    py::array_t<double> totals(static_cast<py::ssize_t>(run.episodes.size()));
    for (std::size_t i = 0; i < run.episodes.size(); ++i) {
      list.append(episode_dict(run.episodes[i]));
      totals.mutable_at(static_cast<py::ssize_t>(i)) = run.episodes[i].total_reward;
    }
    py::dict out;
    out["episodes"] = list;
    out["total_rewards"] = totals;
    out["total_reward_mean"] = run.batch_reward_mean;
    out["problems_per_second"] = run.problems_per_second;
    out["wall_seconds"] = run.wall_seconds;
    return out;
  }

  void reset() { controller_.reset(); }
  std::string solver_name() { return controller_.solver().name(); }
  int horizon() const { return config_.horizon; }
  py::dict learned_model() const {
    py::dict d;
    if (!is_learned(config_.model)) return d;
    d["samples"] = report_.samples;
    d["one_step_rmse"] = report_.one_step_rmse;
    d["multi_step_rmse_20"] = report_.multi_step_rmse;
    if (config_.model == PendulumModel::LearnedParams) {
      d["g"] = report_.g;
      d["l"] = report_.l;
    }
    return d;
  }

 private:
  static py::dict episode_dict(const ClosedLoopResult& r) {
    const auto n = static_cast<py::ssize_t>(r.actions.size());
    py::array_t<double> states({n + 1, py::ssize_t{2}});
    py::array_t<double> actions(n), rewards(n), solve_seconds(n);
    py::array_t<std::int64_t> iterations(n);
    auto s = states.mutable_unchecked<2>();
    for (py::ssize_t k = 0; k <= n; ++k)
      for (py::ssize_t i = 0; i < 2; ++i) s(k, i) = r.states[std::size_t(k)](i);
    for (py::ssize_t k = 0; k < n; ++k) {
      const auto j = static_cast<std::size_t>(k);
      actions.mutable_at(k) = r.actions[j](0);
      rewards.mutable_at(k) = r.rewards[j];
      solve_seconds.mutable_at(k) = r.solve_seconds[j];
      iterations.mutable_at(k) = r.iterations[j];
    }
    py::dict out;
    out["states"] = states;
    out["actions"] = actions;
    out["rewards"] = rewards;
    out["solve_seconds"] = solve_seconds;
    out["iterations"] = iterations;
    out["total_reward"] = r.total_reward;
    out["unconverged"] = r.unconverged;
    out["solver_failures"] = r.solver_failures;
    return out;
  }

  static PendulumMpcConfig make_config(const std::string& solver, int horizon,
                                       std::optional<int> iterations, std::optional<double> eps,
                                       std::optional<int> samples, const std::string& model,
                                       const std::string& plant, std::uint64_t seed,
                                       const std::string& terminal_value, int cold_start_iterations,
                                       int switch_restarts) {
    PendulumMpcConfig c;
    c.solver.name = solver;
    c.solver.iterations = iterations;
    c.solver.eps = eps;
    c.solver.samples = samples;
    c.solver.seed = seed;
    c.horizon = horizon;
    c.model = parse_pendulum_model(model, "model");
    c.plant = parse_pendulum_plant(plant, "plant");
    c.seed = seed;
    if (!terminal_value.empty())
      c.terminal_value = std::make_shared<PeriodicValueFunction>(
          PeriodicValueFunction::load(terminal_value, pendulum_dynamics_tag()));
    c.cold_start_iterations = cold_start_iterations;
    c.switch_restarts = switch_restarts;
    c.validate();
    return c;
  }

  static MpcOptions options(const PendulumMpcConfig& c) {
    MpcOptions o;
    o.fill = c.fill;
    o.switch_restarts = c.switch_restarts;
    o.cold_start_iterations = c.cold_start_iterations;
    return o;
  }

  PendulumMpcConfig config_;
  ModelReport report_;
  MpcController controller_;
};

}  // namespace

void bind_mpc(py::module_& m) {
  py::class_<PendulumMpc>(m, "PendulumMpc")
      .def(py::init<const std::string&, int, std::optional<int>, std::optional<double>,
                    std::optional<int>, const std::string&, const std::string&, std::uint64_t,
                    const std::string&, int, int>(),
           py::arg("solver"), py::arg("horizon"), py::arg("iterations"), py::arg("eps"),
           py::arg("samples"), py::arg("model"), py::arg("plant"), py::arg("seed"),
           py::arg("terminal_value"), py::arg("cold_start_iterations"), py::arg("switch_restarts"))
      .def("act", &PendulumMpc::act, py::arg("state"))
      .def("run", &PendulumMpc::run, py::arg("init"), py::arg("steps"))
      .def("run_batch", &PendulumMpc::run_batch, py::arg("init"), py::arg("steps"),
           py::arg("episodes"), py::arg("threads"))
      .def("reset", &PendulumMpc::reset)
      .def_property_readonly("solver_name", &PendulumMpc::solver_name)
      .def_property_readonly("horizon", &PendulumMpc::horizon)
      .def_property_readonly("learned_model", &PendulumMpc::learned_model);
}

}  // namespace lookahead::python
