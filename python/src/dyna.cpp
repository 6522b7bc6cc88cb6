// The Dyna family of `lookahead dyna` as `_lookahead.dyna_train`: an agent
// by name trained on a FrozenLake (or a Sutton & Barto maze) over several
// seeds, with the exact oracle's evaluation after every episode. The
// training runs without the GIL. The trained agents come back as
// `_lookahead.DynaAgent` objects whose `q` is a numpy view onto the C++ Q
// table; the exact oracles (value iteration, finite-horizon DP, the success
// probability of a given policy) are `dyna_value_iteration` and
// `dyna_success_probability`.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/maze.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>
#include <lookahead/rl/tabular/shaping.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>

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

// A trained agent of one seed, kept alive by the Python object so that `q`
// can be a view onto its table.
struct DynaAgentHandle {
  std::shared_ptr<const tabular::TabularAgent> agent;
  std::uint64_t seed = 0;
  std::optional<int> horizon;  // the run's time limit: what train() evaluated within
};

// A policy per steps left as numpy int64 (rows h = 0..H, row 0 = -1: no step
// is left there) from one in time order (entry t: the action at step t, so
// with H - t steps left).
py::array_t<std::int64_t> steps_left_policy(const StepPolicy& by_step, int horizon,
                                            int num_states) {
  py::array_t<std::int64_t> out({py::ssize_t(horizon) + 1, py::ssize_t(num_states)});
  auto w = out.mutable_unchecked<2>();
  for (py::ssize_t s = 0; s < num_states; ++s) w(0, s) = -1;
  for (int h = 1; h <= horizon; ++h) {  // by_step has at least `horizon` entries here
    const std::size_t t = std::min(by_step.size() - 1, std::size_t(horizon - h));
    for (py::ssize_t s = 0; s < num_states; ++s) w(h, s) = by_step[t][std::size_t(s)];
  }
  return out;
}

py::array_t<std::int64_t> int_array(const std::vector<int>& v) {
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(v.size()));
  auto w = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < v.size(); ++i) w(py::ssize_t(i)) = v[i];
  return out;
}

// Q as a read-only (states, actions) view onto the agent's table; `self`
// (the Python DynaAgent) is the array's base, so the table outlives the view.
py::array agent_q(py::object self) {
  const auto& h = self.cast<const DynaAgentHandle&>();
  const tabular::QTable& q = h.agent->q();
  const auto na = static_cast<py::ssize_t>(q.num_actions());
  py::array_t<double> view({py::ssize_t(q.num_states()), na},
                           {na * py::ssize_t(sizeof(double)), py::ssize_t(sizeof(double))},
                           q.data(), self);
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

// What train() evaluated after the last episode: the stationary greedy
// policy (states,), or for an agent that knows the steps left (time-aware)
// its policy per steps left (horizon + 1, states).
py::array agent_greedy_policy(const DynaAgentHandle& h) {
  const StepPolicy p = h.agent->greedy_step_policy();
  if (p.size() == 1 || !h.horizon) return int_array(p.front());
  return steps_left_policy(p, *h.horizon, static_cast<int>(p.front().size()));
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
  py::list agents;
  for (std::size_t i = 0; i < run.agents.size(); ++i)
    agents.append(DynaAgentHandle{run.agents[i], run.config.seed + i, s.time_limit});
  out["agents"] = agents;
  return out;
}

// The finite MDP of a lake (a map name, a file, or the map's text) or a maze.
tabular::TabularMdp oracle_mdp(const std::string& map, const std::string& maze, bool slippery,
                               const char* who) {
  if (!maze.empty()) {
    if (slippery)
      throw make_error(who, ": maze = ", maze, ": mazes are deterministic (no slippery)");
    const GridMazeEnv env = make_maze(maze);
    return tabular::TabularMdp::from_environment(env, env.num_states());
  }
  FrozenLakeOptions o;
  o.slippery = slippery;
  const FrozenLakeMap m = map == "4x4" || map == "8x8"          ? FrozenLakeMap::named(map)
                          : map.find('\n') != std::string::npos ? FrozenLakeMap::from_text(map)
                                                                : FrozenLakeMap::from_file(map);
  return tabular::TabularMdp::from_frozen_lake(FrozenLakeEnv(m, o));
}

std::optional<int> oracle_horizon(std::optional<long long> horizon, const char* who) {
  if (!horizon) return std::nullopt;
  if (*horizon < 0 || *horizon > 1000000)
    throw make_error(who, ": horizon = ", *horizon, " is out of range [0, 1000000] (or None)");
  return static_cast<int>(*horizon);
}

py::array_t<double> rows_array(const std::vector<std::vector<double>>& rows, std::size_t first) {
  const std::size_t cols = rows.empty() ? 0 : rows.front().size();
  py::array_t<double> out({py::ssize_t(rows.size() - first), py::ssize_t(cols)});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t r = first; r < rows.size(); ++r)
    for (std::size_t c = 0; c < cols; ++c) w(py::ssize_t(r - first), py::ssize_t(c)) = rows[r][c];
  return out;
}

// Value iteration to a fixed point (no horizon) or backward induction over
// steps left (a horizon), on the lake's rewards discounted by gamma; the
// returned policy's exact success probability, and the optimum the library
// reports (`lookahead dyna`'s optimal_success_probability).
py::dict dyna_value_iteration(const std::string& map, const std::string& maze, bool slippery,
                              double gamma, std::optional<long long> horizon_arg, double tolerance,
                              int max_iterations) {
  const char* who = "dyna.value_iteration";
  const std::optional<int> horizon = oracle_horizon(horizon_arg, who);
  TabularDpOptions o;
  o.horizon = horizon;
  o.gamma = gamma;
  o.tolerance = tolerance;
  o.max_iterations = max_iterations;
  o.validate();
  const tabular::TabularMdp mdp = oracle_mdp(map, maze, slippery, who);
  TabularDpResult r;
  StepPolicy by_step;  // the policy found, in time order (entry t: step t)
  double success = 0.0, optimum = 0.0;
  {
    py::gil_scoped_release release;
    r = TabularDp(o).solve(mdp.model());
    if (horizon) {
      for (int t = 0; t < *horizon; ++t) by_step.push_back(r.policy[std::size_t(*horizon - t)]);
    } else {
      by_step.push_back(r.policy[0]);
    }
    // Within 0 steps nothing succeeds (and there is no policy to evaluate).
    if (!by_step.empty()) success = tabular::step_policy_success_probability(mdp, by_step, horizon);
    optimum = tabular::optimal_success_probability(mdp, horizon);
  }
  const auto ns = py::ssize_t(mdp.num_states()), na = py::ssize_t(mdp.num_actions());
  py::dict out;
  py::array_t<double> q({ns, na});
  auto qw = q.mutable_unchecked<2>();
  for (py::ssize_t s = 0; s < ns; ++s)
    for (py::ssize_t a = 0; a < na; ++a) qw(s, a) = r.q[std::size_t(s * na + a)];
  if (horizon) {
    out["values"] = rows_array(r.value, 0);
    out["policy"] = steps_left_policy(by_step, *horizon, int(ns));
    out["horizon"] = *horizon;
  } else {
    out["values"] = rows_array(r.value, 0).attr("reshape")(ns);
    out["policy"] = int_array(r.policy[0]);
    out["horizon"] = py::none();
  }
  out["q"] = q;
  out["success_probability"] = success;
  out["optimal_success_probability"] = optimum;
  out["start_state"] = mdp.start_state();
  out["gamma"] = gamma;
  out["converged"] = r.converged();
  out["iterations"] = r.iterations;
  out["residual"] = r.residual;
  out["backups"] = r.backups;
  return out;
}

// Whole numbers from an integer numpy array (any integer dtype); a float or
// object array is a TypeError naming the argument.
py::array_t<std::int64_t> policy_array(py::handle value, const char* who) {
  py::array a = py::array::ensure(value);
  if (!a) {
    PyErr_Clear();
    throw py::type_error(std::string(who) + ": policy must be an array of actions");
  }
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw py::type_error(std::string(who) + ": policy must hold integer actions, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  return py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
}

// Entry `where` of a policy as an action of `mdp`; Error naming it otherwise.
int action_of(std::int64_t a, const tabular::TabularMdp& mdp, const char* who,
              const std::string& where) {
  if (a < 0 || a >= mdp.num_actions())
    throw make_error(who, ": policy", where, " = ", a, " is not an action in [0, ",
                     mdp.num_actions(), ")");
  return static_cast<int>(a);
}

// The exact success probability of a deterministic policy from the start
// state: stationary (states,) or per steps left (rows h = 0..K, row 0 unused;
// the episode starts with `horizon` <= K steps left).
double dyna_success_probability(py::handle policy_arg, const std::string& map,
                                const std::string& maze, bool slippery,
                                std::optional<long long> horizon_arg) {
  const char* who = "dyna.success_probability";
  const std::optional<int> horizon = oracle_horizon(horizon_arg, who);
  const py::array_t<std::int64_t> p = policy_array(policy_arg, who);
  const tabular::TabularMdp mdp = oracle_mdp(map, maze, slippery, who);
  const auto ns = static_cast<py::ssize_t>(mdp.num_states());
  StepPolicy by_step;
  if (p.ndim() == 1) {
    if (p.shape(0) != ns)
      throw make_error(who, ": policy has ", p.shape(0), " actions, expected one per state (", ns,
                       ")");
    std::vector<int> row;
    for (py::ssize_t s = 0; s < ns; ++s)
      row.push_back(action_of(p.at(s), mdp, who, "[" + std::to_string(s) + "]"));
    by_step.push_back(std::move(row));
  } else if (p.ndim() == 2) {
    if (p.shape(1) != ns)
      throw make_error(who, ": policy has shape (", p.shape(0), ", ", p.shape(1),
                       "), expected (steps left + 1, ", ns, ")");
    if (!horizon)
      throw make_error(who, ": a policy per steps left needs a horizon (at most ", p.shape(0) - 1,
                       ")");
    if (*horizon > p.shape(0) - 1)
      throw make_error(who, ": horizon = ", *horizon, " but the policy has rows for at most ",
                       p.shape(0) - 1, " steps left");
    if (*horizon == 0) return 0.0;  // no step: no success
    for (int t = 0; t < *horizon; ++t) {
      std::vector<int> row;
      for (py::ssize_t s = 0; s < ns; ++s)
        row.push_back(
            action_of(p.at(*horizon - t, s), mdp, who,
                      "[" + std::to_string(*horizon - t) + ", " + std::to_string(s) + "]"));
      by_step.push_back(std::move(row));
    }
  } else {
    throw make_error(who, ": policy has ", p.ndim(),
                     " dimensions, expected (states,) or (steps left + 1, states)");
  }
  py::gil_scoped_release release;
  return tabular::step_policy_success_probability(mdp, by_step, horizon);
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
  py::class_<DynaAgentHandle>(m, "DynaAgent",
                              "One trained agent of lookahead.dyna.train (one seed).")
      .def_property_readonly("q", &agent_q)
      .def_property_readonly("greedy_policy", &agent_greedy_policy)
      .def_property_readonly("name", [](const DynaAgentHandle& h) { return h.agent->name(); })
      .def_property_readonly("seed", [](const DynaAgentHandle& h) { return h.seed; })
      .def_property_readonly(
          "horizon", [](const DynaAgentHandle& h) -> std::optional<int> { return h.horizon; })
      .def_property_readonly("value_updates",
                             [](const DynaAgentHandle& h) { return h.agent->value_updates(); })
      .def("__repr__", [](const DynaAgentHandle& h) {
        return "<lookahead.dyna agent '" + h.agent->name() + "', seed " + std::to_string(h.seed) +
               ">";
      });
  m.def("dyna_value_iteration", &dyna_value_iteration, py::arg("map"), py::arg("maze"),
        py::arg("slippery"), py::arg("gamma"), py::arg("horizon"), py::arg("tolerance"),
        py::arg("max_iterations"));
  m.def("dyna_success_probability", &dyna_success_probability, py::arg("policy"), py::arg("map"),
        py::arg("maze"), py::arg("slippery"), py::arg("horizon"));
}

}  // namespace lookahead::python
