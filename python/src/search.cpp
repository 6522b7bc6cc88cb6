// Tree search over the true simulator, as `lookahead search`, from the
// current state of a `lookahead.make` world: `_lookahead.Searcher` holds one
// searcher (UCT, pUCT, Gumbel, naive depth search or the prior) and its
// SimulatorModel, so successive searches continue the same random streams
// (and pUCT's kept tree) exactly as the program's episodes do. Pendulum-v1
// is searched through a finite torque set with a fitted cost-to-go at the
// leaves. The search runs without the GIL; Ctrl-C stops it.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/pendulum_search.hpp>
#include <lookahead/rl/search/search_factory.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/solvers/value_function.hpp>

#include "bindings.hpp"
#include "interrupt.hpp"

namespace py = pybind11;

namespace lookahead::python {

namespace {

// The ranges of `lookahead search`'s flags (search_command.cpp), so a value
// is accepted or refused as the program would.
template <typename T>
void check_range(const char* name, T value, T lo, T hi) {
  if (!(value >= lo && value <= hi))
    throw make_error("search: ", name, " = ", value, " is out of range [", lo, ", ", hi, "]");
}

template <typename T>
py::array_t<T> array_of(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  T* data = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) data[i] = v[i];
  return out;
}

class Searcher {
 public:
  Searcher(const std::string& algorithm, int simulations, int depth, int rollout_depth,
           std::optional<double> exploration, double discount, double c1, int rollouts_per_leaf,
           bool reuse_tree, long long seed, std::optional<std::string> value, int torques) {
    check_range("simulations", simulations, 1, 1000000);
    check_range("depth", depth, 1, 100);
    check_range("rollout_depth", rollout_depth, 1, 1000000);
    if (exploration) check_range("exploration", *exploration, 0.0, 1e6);
    check_range("discount", discount, 0.0, 1.0);
    check_range("c1", c1, 1e-9, 1e6);
    check_range("rollouts_per_leaf", rollouts_per_leaf, 1, 10000);
    check_range("seed", seed, 0LL, 4294967295LL);  // the program's seed range
    check_range("torques", torques, 2, 1000);
    if (value && value->empty()) throw Error("search: value: the path is empty");
    // As search_command.cpp builds its searcher.
    config_.algorithm = search::parse_search_algorithm(algorithm);
    config_.uct.simulations = config_.puct.simulations = config_.gumbel.simulations = simulations;
    config_.uct.seed = config_.puct.seed = config_.gumbel.seed = static_cast<std::uint64_t>(seed);
    config_.uct.discount = config_.puct.discount = config_.gumbel.discount = discount;
    if (exploration) config_.uct.exploration = *exploration;
    config_.puct.reuse_tree = reuse_tree;
    config_.puct.c1 = config_.gumbel.c1 = c1;
    config_.depth.depth = depth;
    config_.depth.discount = discount;
    model_options_.rollout_depth = rollout_depth;
    model_options_.discount = discount;
    model_options_.seed = static_cast<std::uint64_t>(seed);
    model_options_.rollouts_per_leaf = rollouts_per_leaf;
    torques_ = torques;
    if (value) {
      value_ = std::make_unique<PeriodicValueFunction>(search::load_pendulum_value(*value));
      value_path_ = *value;
      // The value file holds the cost still to pay; a reward is −cost.
      model_options_.value_function = [v = value_.get()](const Environment& e) {
        return -v->value(e.state());
      };
      // A deterministic control task: no root noise (as the program).
      config_.puct.dirichlet_fraction = 0.0;
    }
    search_ = search::make_search(config_);
  }

  py::dict search(py::handle world) {
    const Environment& env = world_environment(world);
    const bool pendulum = env.name() == "Pendulum-v1";
    if (pendulum && !value_)
      throw make_error(
          "search: Pendulum-v1: tree search needs a discrete action set and a leaf value; "
          "pass value=FILE (from `lookahead value-fit`) and optionally torques=N");
    if (!pendulum && value_)
      throw make_error("search: value: a value file applies to Pendulum-v1 only, not ", env.name());
    // The pendulum's root: its clone acted on by an index into the torque set.
    std::unique_ptr<Environment> discretised;
    if (pendulum)
      discretised =
          std::make_unique<search::DiscretizedActions>(env.clone(), search::torque_set(torques_));
    const Environment& root = pendulum ? *discretised : env;
    if (!model_) {
      model_ = std::make_unique<search::SimulatorModel>(root, model_options_);
      env_name_ = root.name();
    } else if (root.name() != env_name_) {
      throw make_error("search: this Searcher searches ", env_name_, ", not ", root.name(),
                       " (make one Searcher per world)");
    }
    // The search and its model are one thread's: a second thread's call
    // while the GIL is released is refused, not raced.
    if (busy_.exchange(true))
      throw Error("search: this Searcher is searching in another thread (make one per thread)");
    const struct Release {
      std::atomic<bool>& flag;
      ~Release() { flag = false; }
    } release_busy{busy_};
    search::SearchResult r;
    {
      // Ctrl-C: the model polls once per transition (SimulatorModel).
      const InterruptScope interrupt;
      const py::gil_scoped_release release;
      r = search_->search(*model_, root);
    }
    py::dict out;
    out["action"] = r.action;
    if (pendulum)
      out["torque"] = static_cast<const search::DiscretizedActions&>(root).action(r.action)(0);
    std::vector<std::int64_t> visits(r.visit_counts.begin(), r.visit_counts.end());
    out["visit_counts"] = array_of(visits);
    out["values"] = array_of(r.q_values);
    out["policy"] = array_of(r.policy);
    out["prior"] = array_of(r.root_prior);
    out["root_value"] = r.root_value;
    out["simulations"] = r.simulations;
    out["max_depth"] = r.max_depth;
    out["nodes"] = r.nodes;
    return out;
  }

  void advance(int action) {
    if (busy_) throw Error("search: this Searcher is searching in another thread");
    search_->advance(action);
  }
  std::string algorithm() const {
    return std::string(search::search_algorithm_name(config_.algorithm));
  }
  std::int64_t env_steps() const { return model_ ? model_->env_steps() : 0; }

 private:
  search::SearchConfig config_;
  search::SimulatorModelOptions model_options_;
  std::unique_ptr<search::TreeSearch> search_;
  std::unique_ptr<search::SimulatorModel> model_;
  std::unique_ptr<PeriodicValueFunction> value_;
  std::string value_path_;
  std::string env_name_;
  int torques_ = 5;
  std::atomic<bool> busy_{false};
};

}  // namespace

void bind_search(py::module_& m) {
  py::class_<Searcher>(m, "Searcher",
                       "One tree search over the true simulator; wrapped by lookahead.search.")
      .def(py::init<const std::string&, int, int, int, std::optional<double>, double, double, int,
                    bool, long long, std::optional<std::string>, int>(),
           py::arg("algorithm"), py::arg("simulations"), py::arg("depth"), py::arg("rollout_depth"),
           py::arg("exploration"), py::arg("discount"), py::arg("c1"), py::arg("rollouts_per_leaf"),
           py::arg("reuse_tree"), py::arg("seed"), py::arg("value"), py::arg("torques"))
      .def("search", &Searcher::search, py::arg("world"))
      .def("advance", &Searcher::advance, py::arg("action"))
      .def_property_readonly("algorithm", &Searcher::algorithm)
      .def_property_readonly("env_steps", &Searcher::env_steps);
  m.def("search_algorithm_names", [] {
    std::vector<std::string> names;
    for (const auto a : {search::SearchAlgorithm::Uct, search::SearchAlgorithm::Puct,
                         search::SearchAlgorithm::Gumbel, search::SearchAlgorithm::Depth,
                         search::SearchAlgorithm::Prior})
      names.emplace_back(search::search_algorithm_name(a));
    return names;
  });
}

}  // namespace lookahead::python
