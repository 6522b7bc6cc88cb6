// MuZero as `lookahead muzero train|eval`: `_lookahead.muzero_train` reads
// the configuration with rl/muzero's own reader (a file, or the TOML text
// the package writes from a dict), trains without the GIL and returns the
// summary and the log as numpy arrays, writing the same run directory as
// the program (so `lookahead muzero eval` reads it, and `load` reads the
// program's). `_lookahead.MuZeroAgent` is a trained run loaded back, acting
// from observations by the configured search. Training and evaluation run
// without the GIL and stop at Ctrl-C (KeyboardInterrupt).

#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/rl/muzero/agent.hpp>
#include <lookahead/rl/muzero/config.hpp>
#include <lookahead/rl/muzero/replay_buffer.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

#include "bindings.hpp"
#include "interrupt.hpp"

namespace py = pybind11;

namespace lookahead::python {

namespace {

// The summary with the keys of `lookahead muzero train --json`; a number
// that is not finite yet (no evaluation) is NaN, an unset optional None.
py::dict summary_dict(const std::string& env, std::uint64_t seed, const muzero::TrainerSummary& s) {
  py::dict d;
  d["env"] = env;
  d["seed"] = seed;
  for (const muzero::SummaryEntry& e : muzero::summary_entries(s)) {
    const char* key = e.key.c_str();
    if (const auto* i = std::get_if<std::int64_t>(&e.value))
      d[key] = *i;
    else if (const auto* x = std::get_if<double>(&e.value))
      d[key] = *x;
    else if (const auto* t = std::get_if<std::string>(&e.value))
      d[key] = *t;
    else
      d[key] = py::none();
  }
  return d;
}

// The log, one entry per episode, as log.csv has it (muzero::log_table's
// columns): the counts as int64, the rest float64.
py::dict log_dict(const std::vector<muzero::LogRow>& rows) {
  const CsvTable t = muzero::log_table(rows);
  py::dict d;
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    const std::string& name = t.header[c];
    const bool whole =
        name == "episode" || name == "env_steps" || name == "training_steps" || name == "length";
    py::array column = whole ? py::array(py::array_t<std::int64_t>(t.rows.size()))
                             : py::array(py::array_t<double>(t.rows.size()));
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      if (whole)
        static_cast<std::int64_t*>(column.mutable_data())[i] =
            static_cast<std::int64_t>(t.rows[i][c]);
      else
        static_cast<double*>(column.mutable_data())[i] = t.rows[i][c];
    }
    d[name.c_str()] = column;
  }
  return d;
}

// `lookahead muzero train`: the configuration from `config_path` (a file),
// else `config_text` (TOML the package wrote from a dict, named `source`),
// else the built-in one; `seed` and `stop_when_solved` override it as the
// flags do; `out` (optional here) is the run directory.
py::dict muzero_train(const std::string& env_name, std::optional<std::string> config_path,
                      std::optional<std::string> config_text, const std::string& source,
                      std::optional<long long> seed, std::optional<std::string> out,
                      bool stop_when_solved, bool resume) {
  namespace fs = std::filesystem;
  muzero::TrainerOptions o =
      config_path   ? muzero::load_trainer_config(*config_path, env_name, "config", true)
      : config_text ? muzero::parse_trainer_config(*config_text, source, env_name)
                    : muzero::load_trainer_config("", env_name, "config", false);
  if (seed) {
    if (*seed < 0 || *seed > muzero::kMaxConfigSeed)
      throw make_error("muzero.train: seed = ", *seed, " is out of range [0, ",
                       muzero::kMaxConfigSeed, "]");
    o.seed = static_cast<std::uint64_t>(*seed);
  }
  if (stop_when_solved) o.stop_when_solved = true;
  if (resume && !out) throw Error("muzero.train: resume=True needs out= (the run to continue)");
  const auto env = muzero::make_muzero_environment(env_name);
  // Every output is checked before training starts, as the program does.
  OutputSet start;
  std::optional<OutputSet::Handle> marker, config_copy, run_file;
  if (out) {
    if (out->empty()) throw Error("muzero.train: out: the path is empty");
    o.checkpoint_dir = *out;
    muzero::check_run_directory(*out, "out");
    marker = start.add("out", (fs::path(*out) / muzero::kRunMarker).string());
    config_copy = start.add("out", (fs::path(*out) / "config.toml").string());
    run_file = start.add("out", (fs::path(*out) / "run.toml").string());
    for (const char* f : {"checkpoint.bin", "log.csv"})
      start.add("out", (fs::path(*out) / f).string());  // checked, written by the trainer
    if (o.diagnostics_interval > 0)
      start.add("out",
                (fs::path(*out) / "diagnostics.csv").string());  // [log] diagnostics_interval
  }
  muzero::Trainer trainer(*env, o);
  if (out) {
    if (resume) {
      if (!muzero::Trainer::has_checkpoint(*out))
        throw make_error("muzero.train: resume: no checkpoint in '", *out, "'");
      trainer.load_checkpoint(*out);
    } else if (muzero::Trainer::has_checkpoint(*out)) {
      throw make_error("muzero.train: out '", *out,
                       "' already holds a checkpoint: pass resume=True to continue it, or "
                       "another directory");
    }
    start.set(*marker, muzero::kRunMarkerText);
    start.set(*config_copy, config_path ? read_text_file(*config_path) : config_text.value_or(""));
    start.set(*run_file, muzero::run_file_text(env_name, o));
    start.commit();
  }
  muzero::TrainerSummary s;
  {
    // Ctrl-C: the trainer polls between episodes and training steps.
    const InterruptScope interrupt;
    const py::gil_scoped_release release;
    s = trainer.run();
  }
  py::dict d = summary_dict(env->name(), o.seed, s);
  d["log"] = log_dict(trainer.log());
  return d;
}

// A real observation of `size` entries, or (one-hot worlds) a state index.
Vec observation_vector(py::handle value, Eigen::Index size, bool one_hot) {
  if (one_hot && !py::isinstance<py::array>(value) && !py::isinstance<py::list>(value) &&
      !py::isinstance<py::tuple>(value)) {
    PyObject* index = PyNumber_Index(value.ptr());
    if (index == nullptr) {
      PyErr_Clear();
      throw py::type_error(
          "MuZeroAgent.act: observation must be a state index (int) or a one-hot "
          "array, got " +
          py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>());
    }
    const long long s = PyLong_AsLongLong(index);
    Py_DECREF(index);
    if (PyErr_Occurred() || s < 0 || s >= size) {
      PyErr_Clear();
      throw make_error("MuZeroAgent.act: observation ", py::repr(value).cast<std::string>(),
                       " is not a state index in [0, ", size, ")");
    }
    Vec v = Vec::Zero(size);
    v(static_cast<Eigen::Index>(s)) = 1.0;
    return v;
  }
  py::array a = py::array::ensure(value);
  if (!a) {
    PyErr_Clear();
    throw py::type_error("MuZeroAgent.act: observation must be an array of numbers, got " +
                         py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>());
  }
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error("MuZeroAgent.act: observation must hold real numbers, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  if (a.ndim() != 1 || a.shape(0) != size) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
      shape += std::to_string(a.shape(i)) + (a.ndim() == 1 ? "," : i + 1 < a.ndim() ? ", " : "");
    throw make_error("MuZeroAgent.act: observation has shape ", shape, "), expected (", size, ",)");
  }
  const auto d = py::array_t<double, py::array::forcecast>::ensure(a);
  Vec v(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    v(i) = d.data()[i];
    if (!std::isfinite(v(i)))
      throw make_error("MuZeroAgent.act: observation[", i, "] = ", v(i), " is not finite");
  }
  return v;
}

// Marks an object in use for a call that releases the GIL: its networks'
// buffers are one thread's, so a second thread's call is refused, not raced.
class Busy {
 public:
  explicit Busy(std::atomic<bool>& flag) : flag_(flag) {
    if (flag_.exchange(true))
      throw Error("MuZeroAgent: in use by another thread (load one agent per thread)");
  }
  ~Busy() { flag_ = false; }
  Busy(const Busy&) = delete;
  Busy& operator=(const Busy&) = delete;

 private:
  std::atomic<bool>& flag_;
};

// A trained run loaded back: its networks (from checkpoint.bin), the
// environment it trained on and an agent acting by its configured search
// (or another: `search`, `simulations`, as `muzero eval`'s flags).
class MuZeroAgent {
 public:
  MuZeroAgent(const std::string& dir, std::optional<std::string> search,
              std::optional<int> simulations)
      : saved_(muzero::load_run(dir, "checkpoint")),
        env_(muzero::make_muzero_environment(saved_.env)),
        trainer_(std::make_unique<muzero::Trainer>(*env_, saved_.options)),
        agent_options_(saved_.options.agent) {
    if (!muzero::Trainer::has_checkpoint(dir))
      throw make_error("checkpoint '", dir, "': no checkpoint.bin (the run never saved one)");
    trainer_->load_checkpoint(dir);
    // The network a user of the run gets: the kept best with eval.keep_best.
    trainer_->networks().set_all_parameters(trainer_->deployed_parameters());
    if (search) agent_options_.mode = muzero::parse_acting_mode(*search);
    if (simulations) {
      const muzero::ActingMode mode = agent_options_.mode;
      if (mode != muzero::ActingMode::Mcts && mode != muzero::ActingMode::Gumbel)
        throw make_error("simulations: search ", muzero::acting_mode_name(mode),
                         " runs no simulations (only mcts and gumbel do)");
      if (*simulations < 1 || *simulations > muzero::kMaxSimulations)
        throw make_error("simulations = ", *simulations, " is out of range [1, ",
                         muzero::kMaxSimulations, "]");
      agent_options_.puct.simulations = agent_options_.gumbel.simulations = *simulations;
    }
    agent_ = std::make_unique<muzero::Agent>(agent_options_);
    reset(0);
  }

  void reset(std::uint64_t seed) {
    const Busy busy(busy_);
    agent_->begin_episode(seed);
    history_.observations.clear();
  }

  py::dict decide(py::handle observation, double temperature) {
    const Busy busy(busy_);
    if (!std::isfinite(temperature) || temperature < 0)
      throw make_error("MuZeroAgent.act: temperature = ", temperature, " must be >= 0");
    const bool one_hot = muzero::muzero_environment_spec(saved_.env).one_hot;
    history_.observations.push_back(
        observation_vector(observation, env_->observation_dim(), one_hot));
    const int frames = saved_.options.replay.stack_frames;
    // Only the last `frames` observations are ever read (as evaluate keeps them).
    if (history_.observations.size() > static_cast<std::size_t>(frames))
      history_.observations.erase(history_.observations.begin());
    const Vec input =
        muzero::stack_observations(history_, history_.observations.size() - 1, frames);
    muzero::Decision d;
    {
      py::gil_scoped_release release;
      d = agent_->act(trainer_->networks(), input, temperature);
    }
    py::dict out;
    out["action"] = d.action;
    out["root_value"] = d.root_value;
    py::array_t<double> policy(d.policy.size());
    for (Eigen::Index i = 0; i < d.policy.size(); ++i) policy.mutable_at(i) = d.policy(i);
    out["policy"] = policy;
    return out;
  }

  // `lookahead muzero eval`: greedy episodes from the run's evaluation seed.
  py::dict evaluate(int episodes) {
    if (episodes < 1 || episodes > muzero::kMaxEvalEpisodes)
      throw make_error("evaluate: episodes = ", episodes, " is out of range [1, ",
                       muzero::kMaxEvalEpisodes, "]");
    const Busy busy(busy_);
    muzero::EvaluationResult e;
    {
      const InterruptScope interrupt;
      const py::gil_scoped_release release;
      e = muzero::evaluate(trainer_->networks(), *env_, agent_options_, episodes,
                           saved_.options.replay.stack_frames,
                           muzero::derive_seed(saved_.options.seed, 99));
    }
    py::dict out;
    out["returns"] =
        py::array_t<double>(static_cast<py::ssize_t>(e.returns.size()), e.returns.data());
    out["lengths"] =
        py::array_t<std::int64_t>(static_cast<py::ssize_t>(e.lengths.size()), e.lengths.data());
    out["mean_return"] = e.mean_return;
    out["std_return"] = e.std_return;
    return out;
  }

  py::dict summary() const {
    return summary_dict(env_->name(), saved_.options.seed, trainer_->summary());
  }
  py::dict log() const { return log_dict(trainer_->log()); }
  std::string env() const { return saved_.env; }
  std::string env_id() const { return env_->name(); }
  std::string search() const { return muzero::acting_mode_name(agent_options_.mode); }
  int num_actions() const { return trainer_->networks().num_actions(); }
  int observation_size() const { return static_cast<int>(env_->observation_dim()); }
  int stack_frames() const { return saved_.options.replay.stack_frames; }

 private:
  muzero::SavedRun saved_;
  std::unique_ptr<Environment> env_;
  std::unique_ptr<muzero::Trainer> trainer_;
  muzero::AgentOptions agent_options_;
  std::unique_ptr<muzero::Agent> agent_;
  muzero::Trajectory history_;  // the episode's last observations, for stacking
  std::atomic<bool> busy_{false};
};

}  // namespace

void bind_muzero(py::module_& m) {
  m.def("muzero_train", &muzero_train, py::arg("env"), py::arg("config_path"),
        py::arg("config_text"), py::arg("source"), py::arg("seed"), py::arg("out"),
        py::arg("stop_when_solved"), py::arg("resume"));
  m.def("muzero_environment_names", &muzero::muzero_environment_names);
  m.def("muzero_acting_modes", &muzero::acting_mode_names);
  m.def(
      "muzero_derive_seed",
      [](std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
        return muzero::derive_seed(seed, stream, index);
      },
      py::arg("seed"), py::arg("stream"), py::arg("index") = 0);
  py::class_<MuZeroAgent>(m, "MuZeroAgent", "A trained MuZero run; wrapped by lookahead.muzero.")
      .def(py::init<const std::string&, std::optional<std::string>, std::optional<int>>(),
           py::arg("checkpoint"), py::arg("search"), py::arg("simulations"))
      .def("reset", &MuZeroAgent::reset, py::arg("seed"))
      .def("decide", &MuZeroAgent::decide, py::arg("observation"), py::arg("temperature"))
      .def("evaluate", &MuZeroAgent::evaluate, py::arg("episodes"))
      .def("summary", &MuZeroAgent::summary)
      .def("log", &MuZeroAgent::log)
      .def_property_readonly("env", &MuZeroAgent::env)
      .def_property_readonly("env_id", &MuZeroAgent::env_id)
      .def_property_readonly("search", &MuZeroAgent::search)
      .def_property_readonly("num_actions", &MuZeroAgent::num_actions)
      .def_property_readonly("observation_size", &MuZeroAgent::observation_size)
      .def_property_readonly("stack_frames", &MuZeroAgent::stack_frames);
}

}  // namespace lookahead::python
