// The trajectory solvers over a problem of the caller's own, as
// `_lookahead.Dynamics`, `_lookahead.ShootingProblem`, `solve` and
// `solve_batch`. The dynamics are a built-in model (Pendulum-v1's step, the
// CVODE pendulum, CartPole's step, x+ = A x + B u + c) or a Python callable;
// the cost is quadratic (goal, Q, R, optional terminal Qf, angle entries
// wrapped), or the pendulum swing-up problem of `lookahead mpc`. Solves run
// without the GIL; a Python callable takes it back for each call (the slow
// path: see docs/python.md for its cost).

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/continuous_dynamics.hpp>
#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/linear_dynamics.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/mpc/batch.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/mpc/terminal_value.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/shooting_problem.hpp>
#include <lookahead/solvers/solver_registry.hpp>

#include "bindings.hpp"
#include "convert.hpp"
#include "interrupt.hpp"

namespace py = pybind11;

namespace lookahead::python {

namespace {

/// Sizes a caller may ask for: states and controls of a Python model, rows of
/// a batch, threads.
constexpr int kMaxDimension = 1000;
constexpr std::size_t kMaxBatch = 1000000;
constexpr int kMaxThreads = 256;

py::array_t<double> vector_array(const Vec& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out.mutable_at(i) = v(i);
  return out;
}

// x+ = step(x, u) computed by Python: the slow path. Every call takes the
// GIL, so solves on several threads over one PythonDynamics run one call at
// a time. Exceptions raised by the callable leave the solve unchanged.
class PythonDynamics final : public DiscreteDynamics {
 public:
  PythonDynamics(py::object step, py::object jacobians, int nx, int nu, std::string name)
      : step_(std::move(step)),
        jacobians_(std::move(jacobians)),
        nx_(nx),
        nu_(nu),
        name_(std::move(name)) {}
  ~PythonDynamics() override {
    // The last owner may be a solve that runs without the GIL.
    const py::gil_scoped_acquire gil;
    step_ = py::object();
    jacobians_ = py::object();
  }
  PythonDynamics(const PythonDynamics&) = delete;
  PythonDynamics& operator=(const PythonDynamics&) = delete;

  int nx() const override { return nx_; }
  int nu() const override { return nu_; }
  std::string name() const override { return name_; }

  Vec step(const Vec& x, const Vec& u) const override {
    check_input(x, u);
    calls_.fetch_add(1, std::memory_order_relaxed);
    const py::gil_scoped_acquire gil;
    const py::object next = step_(vector_array(x), vector_array(u));
    return finite_vector(next, nx_, name_, "step(x, u)'s result");
  }

  void jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const override {
    if (jacobians_.is_none()) {
      DiscreteDynamics::jacobians(x, u, Fx, Fu);  // central differences of step
      return;
    }
    check_input(x, u);
    calls_.fetch_add(1, std::memory_order_relaxed);
    const py::gil_scoped_acquire gil;
    const py::object r = jacobians_(vector_array(x), vector_array(u));
    py::tuple pair;
    if (py::isinstance<py::tuple>(r)) pair = r.cast<py::tuple>();
    if (pair.size() != 2)
      throw make_error(name_, ": jacobians(x, u) must return a pair (Fx, Fu), got ",
                       py::repr(r).cast<std::string>());
    Fx = finite_matrix(pair[0], nx_, nx_, name_, "jacobians(x, u)'s Fx");
    Fu = finite_matrix(pair[1], nx_, nu_, name_, "jacobians(x, u)'s Fu");
  }

  std::int64_t calls() const { return calls_.load(); }

 private:
  py::object step_, jacobians_;
  int nx_, nu_;
  std::string name_;
  mutable std::atomic<std::int64_t> calls_{0};
};

// A model handle as Python holds it.
struct Dynamics {
  std::shared_ptr<const DiscreteDynamics> model;
  const PythonDynamics* python = nullptr;  // set for a Python callable
};

Dynamics builtin_dynamics(const std::string& name, const Params& params) {
  if (name == "pendulum") {
    check_parameter_names("pendulum dynamics", params,
                          {"g", "m", "l", "dt", "max_speed", "max_torque"});
    const PendulumParams p = pendulum_params(params);
    p.validate();
    return {std::make_shared<GymPendulumDynamics>(p)};
  }
  if (name == "pendulum-cvode") {
    check_parameter_names("pendulum-cvode dynamics", params, {"g", "m", "l", "dt"});
    const PendulumParams p = pendulum_params(params);
    const GymPendulumOdeParams ode{.g = p.g, .m = p.m, .l = p.l};
    ode.validate();
    if (!(p.dt > 0) || !std::isfinite(p.dt))
      throw make_error("pendulum-cvode dynamics: dt = ", p.dt, " must be finite and > 0");
    return {std::make_shared<CvodeDynamics>(std::make_shared<GymPendulumOde>(ode), p.dt)};
  }
  if (name == "cartpole") {
    check_parameter_names("cartpole dynamics", params,
                          {"gravity", "masscart", "masspole", "length", "force_mag", "tau"});
    const CartPoleParams c = cartpole_params(params);
    c.validate();
    return {std::make_shared<CartPoleDynamics>(c)};
  }
  throw make_error("unknown dynamics '", name, "' (valid: pendulum, pendulum-cvode, cartpole)");
}

Dynamics linear(py::handle A, py::handle B, py::handle c) {
  const py::array a = py::array::ensure(A), b = py::array::ensure(B);
  if (!a || a.ndim() != 2 || a.shape(0) != a.shape(1) || a.shape(0) < 1 ||
      a.shape(0) > kMaxDimension)
    throw make_error("linear dynamics: A must be a square (nx, nx) array with 1 <= nx <= ",
                     kMaxDimension);
  const auto nx = static_cast<Eigen::Index>(a.shape(0));
  if (!b || b.ndim() != 2 || b.shape(0) != nx || b.shape(1) < 1 || b.shape(1) > kMaxDimension)
    throw make_error("linear dynamics: B must be an (", nx,
                     ", nu) array with 1 <= nu <= ", kMaxDimension);
  const auto nu = static_cast<Eigen::Index>(b.shape(1));
  Mat Am = finite_matrix(A, nx, nx, "linear dynamics", "A");
  Mat Bm = finite_matrix(B, nx, nu, "linear dynamics", "B");
  Vec cv = c.is_none() ? Vec() : finite_vector(c, nx, "linear dynamics", "c");
  return {std::make_shared<LinearDynamics>(std::move(Am), std::move(Bm), std::move(cv))};
}

Dynamics python_dynamics(py::object step, int nx, int nu, py::object jacobians,
                         const std::string& name) {
  if (!PyCallable_Check(step.ptr()))
    throw py::type_error("python dynamics: step must be callable, got " + type_name(step));
  if (!jacobians.is_none() && !PyCallable_Check(jacobians.ptr()))
    throw py::type_error("python dynamics: jacobians must be callable or None, got " +
                         type_name(jacobians));
  if (nx < 1 || nx > kMaxDimension)
    throw make_error("python dynamics: nx = ", nx, " must be in [1, ", kMaxDimension, "]");
  if (nu < 1 || nu > kMaxDimension)
    throw make_error("python dynamics: nu = ", nu, " must be in [1, ", kMaxDimension, "]");
  if (name.empty()) throw make_error("python dynamics: name must not be empty");
  auto model =
      std::make_shared<PythonDynamics>(std::move(step), std::move(jacobians), nx, nu, name);
  const PythonDynamics* raw = model.get();
  return {std::move(model), raw};
}

// A ShootingProblem and what made it (kept alive with it).
struct Problem {
  std::shared_ptr<const ShootingProblem> problem;
  Dynamics dynamics;
};

Problem quadratic_problem(const Dynamics& d, int horizon, py::handle Q, py::handle R,
                          py::handle goal, py::handle terminal_Q, py::handle u_min,
                          py::handle u_max, const std::vector<int>& angle_dims) {
  const char* who = "ShootingProblem";
  const int nx = d.model->nx(), nu = d.model->nu();
  if (horizon < 1 || horizon > 100000)
    throw make_error(who, ": horizon = ", horizon, " must be in [1, 100000]");
  const Vec g = goal.is_none() ? Vec(Vec::Zero(nx)) : finite_vector(goal, nx, who, "goal");
  const Mat q = finite_matrix(Q, nx, nx, who, "Q");
  const Mat r = finite_matrix(R, nu, nu, who, "R");
  auto stage = std::make_shared<QuadraticCost>(g, q, r, angle_dims);
  std::shared_ptr<const TerminalCost> terminal;
  if (!terminal_Q.is_none())
    terminal = std::make_shared<QuadraticCost>(
        g, finite_matrix(terminal_Q, nx, nx, who, "terminal_Q"), Mat::Zero(nu, nu), angle_dims);
  if (u_min.is_none() != u_max.is_none())
    throw make_error(who, ": give both u_min and u_max, or neither");
  Vec lo, hi;
  if (!u_min.is_none()) {
    lo = finite_vector(u_min, nu, who, "u_min");
    hi = finite_vector(u_max, nu, who, "u_max");
  }
  return {std::make_shared<ShootingProblem>(d.model, std::move(stage), std::move(terminal), horizon,
                                            std::move(lo), std::move(hi)),
          d};
}

Problem swingup_problem(int horizon, const std::string& model, const std::string& terminal_value,
                        std::uint64_t seed) {
  PendulumMpcConfig c;
  c.horizon = horizon;
  c.model = parse_pendulum_model(model, "model");
  c.seed = seed;
  if (!terminal_value.empty())
    c.terminal_value = std::make_shared<PeriodicValueFunction>(
        PeriodicValueFunction::load(terminal_value, pendulum_dynamics_tag()));
  c.validate();
  auto p = std::make_shared<ShootingProblem>(pendulum_mpc_problem(c));
  return {p, {p->dynamics_ptr()}};
}

SolverSpec solver_spec(const std::string& name, std::optional<int> iterations,
                       std::optional<double> eps, std::optional<int> samples, std::uint64_t seed,
                       int threads) {
  SolverSpec s;
  s.name = name;
  s.iterations = iterations;
  s.eps = eps;
  s.samples = samples;
  s.seed = seed;
  if (threads < 1 || threads > kMaxThreads)
    throw make_error("threads = ", threads, " must be in [1, ", kMaxThreads, "]");
  s.threads = threads;
  make_solver(s);  // refuses a bad name or setting now, with the GIL held
  return s;
}

py::dict result_dict(const ShootingProblem& p, const SolveResult& r) {
  py::dict out;
  out["states"] = rows_array(r.trajectory.x, p.nx());
  out["controls"] = rows_array(r.trajectory.u, p.nu());
  out["cost"] = r.cost;
  out["iterations"] = r.iterations;
  out["status"] = to_string(r.status);
  out["converged"] = r.converged();
  out["message"] = r.message;
  const auto n = static_cast<py::ssize_t>(r.log.size());
  py::array_t<double> cost(n), step(n), reg(n), change(n), seconds(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const IterationLog& l = r.log[static_cast<std::size_t>(i)];
    cost.mutable_at(i) = l.cost;
    step.mutable_at(i) = l.step;
    reg.mutable_at(i) = l.regularization;
    change.mutable_at(i) = l.control_change;
    seconds.mutable_at(i) = l.seconds;
  }
  py::dict log;
  log["cost"] = cost;
  log["step"] = step;
  log["regularization"] = reg;
  log["control_change"] = change;
  log["seconds"] = seconds;
  out["log"] = log;
  if (!r.feedback.empty()) {
    const auto N = static_cast<py::ssize_t>(r.feedback.size());
    py::array_t<double> K({N, static_cast<py::ssize_t>(p.nu()), static_cast<py::ssize_t>(p.nx())});
    auto k = K.mutable_unchecked<3>();
    for (py::ssize_t t = 0; t < N; ++t)
      for (py::ssize_t i = 0; i < p.nu(); ++i)
        for (py::ssize_t j = 0; j < p.nx(); ++j) k(t, i, j) = r.feedback[std::size_t(t)](i, j);
    out["feedback"] = K;
  }
  return out;
}

py::dict solve(const Problem& p, py::handle x0, const SolverSpec& spec, py::handle warm_start) {
  const ShootingProblem& problem = *p.problem;
  const Vec x = finite_vector(x0, problem.nx(), "solve", "x0");
  std::optional<Trajectory> warm;
  if (!warm_start.is_none()) {
    Trajectory t;
    t.u = finite_rows(warm_start, problem.nu(), kMaxBatch, "solve", "warm_start");
    if (t.horizon() != problem.horizon())
      throw make_error("solve: warm_start has ", t.horizon(), " controls, the horizon is ",
                       problem.horizon());
    warm = std::move(t);
  }
  auto solver = make_solver(spec);
  SolveResult r;
  {
    const InterruptScope interrupt;
    const py::gil_scoped_release release;
    r = solver->solve(problem, x, warm ? &*warm : nullptr);
  }
  return result_dict(problem, r);
}

py::dict solve_many(const Problem& p, py::handle starts, const SolverSpec& spec, int threads) {
  const ShootingProblem& problem = *p.problem;
  if (threads < 1 || threads > kMaxThreads)
    throw make_error("solve_batch: threads = ", threads, " must be in [1, ", kMaxThreads, "]");
  const std::vector<Vec> x0 = finite_rows(starts, problem.nx(), kMaxBatch, "solve_batch", "starts");
  const SolverFactory make = [&spec](int) { return make_solver(spec); };
  std::vector<SolveResult> results;
  double seconds = 0.0;
  {
    const InterruptScope interrupt;
    const py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    results = solve_batch(problem, make, x0, threads);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const auto B = static_cast<py::ssize_t>(results.size());
  const auto N = static_cast<py::ssize_t>(problem.horizon());
  const auto nx = static_cast<py::ssize_t>(problem.nx()),
             nu = static_cast<py::ssize_t>(problem.nu());
  py::array_t<double> states({B, N + 1, nx}), controls({B, N, nu}), cost(B);
  py::array_t<std::int64_t> iterations(B);
  py::array_t<bool> converged(B);
  py::list status;
  auto s = states.mutable_unchecked<3>();
  auto c = controls.mutable_unchecked<3>();
  for (py::ssize_t b = 0; b < B; ++b) {
    const SolveResult& r = results[static_cast<std::size_t>(b)];
    for (py::ssize_t k = 0; k <= N; ++k)
      for (py::ssize_t i = 0; i < nx; ++i) s(b, k, i) = r.trajectory.x[std::size_t(k)](i);
    for (py::ssize_t k = 0; k < N; ++k)
      for (py::ssize_t i = 0; i < nu; ++i) c(b, k, i) = r.trajectory.u[std::size_t(k)](i);
    cost.mutable_at(b) = r.cost;
    iterations.mutable_at(b) = r.iterations;
    converged.mutable_at(b) = r.converged();
    status.append(to_string(r.status));
  }
  py::dict out;
  out["states"] = states;
  out["controls"] = controls;
  out["cost"] = cost;
  out["iterations"] = iterations;
  out["converged"] = converged;
  out["status"] = status;
  out["wall_seconds"] = seconds;
  out["problems_per_second"] = seconds > 0 ? double(B) / seconds : 0.0;
  return out;
}

}  // namespace

void bind_solvers(py::module_& m) {
  py::class_<Dynamics>(m, "Dynamics")
      .def_property_readonly("nx", [](const Dynamics& d) { return d.model->nx(); })
      .def_property_readonly("nu", [](const Dynamics& d) { return d.model->nu(); })
      .def_property_readonly("name", [](const Dynamics& d) { return d.model->name(); })
      .def_property_readonly("python_calls",
                             [](const Dynamics& d) -> std::optional<std::int64_t> {
                               if (d.python == nullptr) return std::nullopt;
                               return d.python->calls();
                             })
      .def(
          "step",
          [](const Dynamics& d, py::handle x, py::handle u) {
            const Vec xv = finite_vector(x, d.model->nx(), d.model->name(), "x");
            const Vec uv = finite_vector(u, d.model->nu(), d.model->name(), "u");
            return vector_array(d.model->step(xv, uv));
          },
          py::arg("x"), py::arg("u"))
      .def(
          "jacobians",
          [](const Dynamics& d, py::handle x, py::handle u) {
            const Vec xv = finite_vector(x, d.model->nx(), d.model->name(), "x");
            const Vec uv = finite_vector(u, d.model->nu(), d.model->name(), "u");
            Mat Fx, Fu;
            d.model->jacobians(xv, uv, Fx, Fu);
            return py::make_tuple(matrix_array(Fx), matrix_array(Fu));
          },
          py::arg("x"), py::arg("u"));
  m.def("builtin_dynamics", &builtin_dynamics, py::arg("name"), py::arg("params"));
  m.def("linear_dynamics", &linear, py::arg("A"), py::arg("B"), py::arg("c"));
  m.def("python_dynamics", &python_dynamics, py::arg("step"), py::arg("nx"), py::arg("nu"),
        py::arg("jacobians"), py::arg("name"));

  py::class_<Problem>(m, "ShootingProblem")
      .def_property_readonly("horizon", [](const Problem& p) { return p.problem->horizon(); })
      .def_property_readonly("nx", [](const Problem& p) { return p.problem->nx(); })
      .def_property_readonly("nu", [](const Problem& p) { return p.problem->nu(); })
      .def_property_readonly("dynamics", [](const Problem& p) { return p.dynamics; })
      .def_property_readonly("u_min",
                             [](const Problem& p) -> py::object {
                               if (!p.problem->bounded()) return py::none();
                               return vector_array(p.problem->u_min());
                             })
      .def_property_readonly("u_max",
                             [](const Problem& p) -> py::object {
                               if (!p.problem->bounded()) return py::none();
                               return vector_array(p.problem->u_max());
                             })
      .def(
          "rollout",
          [](const Problem& p, py::handle x0, py::handle controls) {
            const ShootingProblem& q = *p.problem;
            const Vec x = finite_vector(x0, q.nx(), "rollout", "x0");
            const std::vector<Vec> u =
                finite_rows(controls, q.nu(), kMaxBatch, "rollout", "controls");
            Trajectory t;
            const double cost = q.rollout(x, u, t);
            return py::make_tuple(rows_array(t.x, q.nx()), cost);
          },
          py::arg("x0"), py::arg("controls"));
  m.def("quadratic_problem", &quadratic_problem, py::arg("dynamics"), py::arg("horizon"),
        py::arg("Q"), py::arg("R"), py::arg("goal"), py::arg("terminal_Q"), py::arg("u_min"),
        py::arg("u_max"), py::arg("angle_dims"));
  m.def("swingup_problem", &swingup_problem, py::arg("horizon"), py::arg("model"),
        py::arg("terminal_value"), py::arg("seed"));

  py::class_<SolverSpec>(m, "SolverSpec")
      .def_readonly("name", &SolverSpec::name)
      .def_readonly("iterations", &SolverSpec::iterations)
      .def_readonly("eps", &SolverSpec::eps)
      .def_readonly("samples", &SolverSpec::samples)
      .def_readonly("seed", &SolverSpec::seed)
      .def_readonly("threads", &SolverSpec::threads);
  m.def("solver_spec", &solver_spec, py::arg("name"), py::arg("iterations"), py::arg("eps"),
        py::arg("samples"), py::arg("seed"), py::arg("threads"));
  m.def("solver_names", &solver_names);
  m.def("solve", &solve, py::arg("problem"), py::arg("x0"), py::arg("spec"), py::arg("warm_start"));
  m.def("solve_batch", &solve_many, py::arg("problem"), py::arg("starts"), py::arg("spec"),
        py::arg("threads"));
}

}  // namespace lookahead::python
