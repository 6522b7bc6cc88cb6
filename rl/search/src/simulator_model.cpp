#include <lookahead/rl/search/simulator_model.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/interrupt.hpp>

namespace lookahead::search {

void SimulatorModelOptions::validate() const {
  if (!std::isfinite(discount) || discount < 0 || discount > 1)
    throw make_error("SimulatorModelOptions: discount = ", discount, " must be in [0, 1]");
  if (rollout_depth < 1)
    throw make_error("SimulatorModelOptions: rollout_depth = ", rollout_depth,
                     " must be >= 1 (kToEpisodeEnd for no limit)");
  if (rollouts_per_leaf < 1)
    throw make_error("SimulatorModelOptions: rollouts_per_leaf = ", rollouts_per_leaf,
                     " must be >= 1");
}

SimulatorModel::SimulatorModel(const Environment& prototype, SimulatorModelOptions options)
    : options_(std::move(options)), env_name_(prototype.name()), rng_(options_.seed) {
  options_.validate();
  const ActionSpace space = prototype.action_space();
  if (!space.is_discrete())
    throw make_error("SimulatorModel: ", env_name_, " has action space ", space.describe(),
                     ", tree search needs a Discrete one");
  num_actions_ = space.n;
  for (int a = 0; a < num_actions_; ++a) actions_.push_back(Vec::Constant(1, a));
}

const Environment& SimulatorModel::environment(StateHandle state) const {
  if (state < 0 || state >= arena_size())
    throw make_error(name(), ": state handle ", state, " is not in the arena of ", arena_size(),
                     " states");
  return *arena_[static_cast<std::size_t>(state)];
}

void SimulatorModel::initial_inference(const Environment& root, Inference& out) {
  const ActionSpace space = root.action_space();
  if (!space.is_discrete() || space.n != num_actions_)
    throw make_error(name(), ": root ", root.name(), " has action space ", space.describe(),
                     ", expected Discrete(", num_actions_, ")");
  arena_.push_back(root.clone());
  fill(static_cast<StateHandle>(arena_.size() - 1), 0.0, false, out);
}

void SimulatorModel::recurrent_inference(StateHandle state, int action, Inference& out) {
  // Once per tree transition (a simulation, or a node of a depth search): a
  // long search stops when its caller is interrupted (one thread-local load
  // otherwise, against a clone and a step).
  poll_interrupt();
  const Environment& from = environment(state);
  if (action < 0 || action >= num_actions_)
    throw make_error(name(), ": action ", action, " is not in [0, ", num_actions_, ")");
  std::unique_ptr<Environment> next = from.clone();
  const Step step = next->step(actions_[static_cast<std::size_t>(action)]);
  ++env_steps_;
  arena_.push_back(std::move(next));
  fill(static_cast<StateHandle>(arena_.size() - 1), step.reward, step.terminated || step.truncated,
       out);
}

bool SimulatorModel::same_state(StateHandle state, const Environment& root) const {
  if (state < 0 || state >= arena_size()) return false;
  const Environment& e = *arena_[static_cast<std::size_t>(state)];
  if (e.name() != root.name() || e.elapsed_steps() != root.elapsed_steps()) return false;
  const Vec a = e.state();
  const Vec b = root.state();
  const Vec oa = e.observation();
  const Vec ob = root.observation();
  return a.size() == b.size() && oa.size() == ob.size() && a == b && oa == ob;
}

void SimulatorModel::fill(StateHandle state, double reward, bool terminal, Inference& out) {
  out.state = state;
  out.reward = reward;
  out.terminal = terminal;
  out.value = terminal ? 0.0 : leaf_value(*arena_[static_cast<std::size_t>(state)]);
  out.prior.assign(static_cast<std::size_t>(num_actions_), 1.0 / num_actions_);
}

double SimulatorModel::leaf_value(const Environment& env) {
  if (options_.value_function) {
    const double v = options_.value_function(env);
    if (!std::isfinite(v))
      throw make_error(name(), ": value_function returned ", v, " at a leaf of ", env.name());
    return v;
  }
  double sum = 0.0;
  for (int i = 0; i < options_.rollouts_per_leaf; ++i) sum += rollout(env);
  return sum / options_.rollouts_per_leaf;
}

double SimulatorModel::rollout(const Environment& env) {
  // The leaf itself stays in the arena for later expansion, so the rollout
  // runs on a throw-away copy.
  std::unique_ptr<Environment> sim = env.clone();
  double ret = 0.0;
  double weight = 1.0;
  for (int k = 0; k < options_.rollout_depth; ++k) {
    const auto a = static_cast<std::size_t>(rng_.below(static_cast<std::uint64_t>(num_actions_)));
    const Step step = sim->step(actions_[a]);
    ++env_steps_;
    ret += weight * step.reward;
    if (step.terminated || step.truncated) break;
    weight *= options_.discount;
  }
  return ret;
}

}  // namespace lookahead::search
