// The Dyna family of `lookahead dyna` as `_lookahead.dyna_train`: an agent
// by name trained on a FrozenLake (or a Sutton & Barto maze) over several
// seeds, with the exact oracle's evaluation after every episode. The
// training runs without the GIL.

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>
#include <lookahead/rl/tabular/shaping.hpp>

#include "bindings.hpp"
#include "interrupt.hpp"

namespace py = pybind11;

namespace lookahead::python {

namespace {

// One column of the per-episode table as a numpy array of `T`.
template <typename T>
py::array_t<T> column(const CsvTable& t, const std::string& name) {
  const std::vector<double> v = t.column_values(name);
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  auto w = out.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < v.size(); ++i) w(static_cast<py::ssize_t>(i)) = static_cast<T>(v[i]);
  return out;
}

py::dict dyna_train(const std::string& map, const std::string& maze, bool slippery,
                    const std::string& agent, int planning, int episodes, int seeds,
                    std::uint64_t seed, const std::string& explore, std::optional<double> epsilon,
                    std::optional<double> temperature, std::optional<double> bonus,
                    std::optional<double> q0, const std::string& shaping, py::object time_limit,
                    double alpha, double gamma, double kappa, double theta, bool run_to_empty,
                    int threads) {
  tabular::DynaRunConfig c;
  c.map = map;
  c.maze = maze;
  c.slippery = slippery;
  c.agent = tabular::parse_dyna_agent(agent, "agent");
  c.planning = planning;
  c.episodes = episodes;
  c.seeds = seeds;
  c.seed = seed;
  c.explore = explore;
  c.epsilon = epsilon;
  c.temperature = temperature;
  c.bonus = bonus;
  c.initial_q = q0;
  c.shaping = tabular::shaping_from_string(shaping);
  // "registered" (the map's limit), None (no limit) or a whole number.
  if (time_limit.is_none()) {
    c.time_limit.reset();
  } else if (py::isinstance<py::str>(time_limit)) {
    const std::string s = time_limit.cast<std::string>();
    if (s != "registered")
      throw make_error("dyna.train: time_limit = '", s,
                       "' (use \"registered\", None or a number of steps)");
    c.time_limit = 0;
  } else if (py::isinstance<py::int_>(time_limit) && !py::isinstance<py::bool_>(time_limit)) {
    const long long n = time_limit.cast<long long>();
    if (n < 1 || n > 100000)
      throw make_error("dyna.train: time_limit = ", n, " is out of range [1, 100000]");
    c.time_limit = static_cast<int>(n);
  } else {
    throw make_error("dyna.train: time_limit must be \"registered\", None or a number of steps");
  }
  c.alpha = alpha;
  c.gamma = gamma;
  c.kappa = kappa;
  c.theta = theta;
  c.run_to_empty = run_to_empty;
  c.threads = threads;
  c.validate();
  tabular::DynaRun run;
  {
    const InterruptScope interrupt;
    const py::gil_scoped_release release;
    run = tabular::run_dyna(c);
  }
  const tabular::DynaSummary& s = run.summary;
  py::dict out;
  out["agent"] = tabular::to_string(s.agent);
  out["map"] = s.map;
  out["slippery"] = s.slippery;
  out["episodes"] = s.episodes;
  out["seeds"] = s.seeds;
  out["time_limit"] = s.time_limit ? py::object(py::int_(*s.time_limit)) : py::object(py::none());
  for (const tabular::SummaryNumber& n : tabular::summary_numbers(s))
    out[n.name.c_str()] = !n.value  ? py::object(py::none())
                          : n.whole ? py::object(py::int_(static_cast<std::int64_t>(*n.value)))
                                    : py::object(py::float_(*n.value));
  out["shaping_changes_task"] = s.shaping_changes_task;
  out["exploration"] = s.exploration_description;
  // Per seed: N1, N2, first optimal episode (None when never).
  py::list n1, n2, first_optimal;
  for (const auto& r : run.results) {
    n1.append(r.n1 ? py::object(py::int_(*r.n1)) : py::object(py::none()));
    n2.append(r.n2 ? py::object(py::int_(*r.n2)) : py::object(py::none()));
    first_optimal.append(r.first_optimal_episode ? py::object(py::int_(*r.first_optimal_episode))
                                                 : py::object(py::none()));
  }
  out["n1"] = n1;
  out["n2"] = n2;
  out["first_optimal_episode"] = first_optimal;
  const CsvTable t = tabular::episodes_table(run);
  py::dict per_episode;
  for (const char* k : {"seed", "episode", "steps", "updates", "changing_updates"})
    per_episode[k] = column<std::int64_t>(t, k);
  per_episode["return"] = column<double>(t, "return");
  per_episode["greedy_success"] = column<double>(t, "greedy_success");
  for (const char* k : {"success", "greedy_optimal"}) per_episode[k] = column<bool>(t, k);
  out["per_episode"] = per_episode;
  return out;
}

}  // namespace

void bind_dyna(py::module_& m) {
  m.def("dyna_train", &dyna_train, py::arg("map"), py::arg("maze"), py::arg("slippery"),
        py::arg("agent"), py::arg("planning"), py::arg("episodes"), py::arg("seeds"),
        py::arg("seed"), py::arg("explore"), py::arg("epsilon"), py::arg("temperature"),
        py::arg("bonus"), py::arg("q0"), py::arg("shaping"), py::arg("time_limit"),
        py::arg("alpha"), py::arg("gamma"), py::arg("kappa"), py::arg("theta"),
        py::arg("run_to_empty"), py::arg("threads"));
  m.def("dyna_agent_names", &tabular::dyna_agent_names);
}

}  // namespace lookahead::python
