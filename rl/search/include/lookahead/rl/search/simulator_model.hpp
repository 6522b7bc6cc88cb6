#pragma once
/// \file
/// SimulatorModel: a SearchModel over a true simulator. States are clones of
/// the environment kept in a per-search arena (a handle is an index into it);
/// the leaf value comes from seeded random rollouts or from a user value
/// function; the prior is uniform.

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/search_model.hpp>

namespace lookahead::search {

/// A rollout depth that only the episode's own end (termination, or the
/// TimeLimit's truncation) stops.
inline constexpr int kToEpisodeEnd = std::numeric_limits<int>::max();

struct SimulatorModelOptions {
  /// γ of the rollout return sum_k γ^k r_{k+1}; use the search's discount.
  double discount = 1.0;
  /// Steps per rollout at most (>= 1), or kToEpisodeEnd. An environment
  /// without a time limit needs a finite depth.
  int rollout_depth = 50;
  /// Rollouts averaged per leaf (>= 1).
  int rollouts_per_leaf = 1;
  /// Seeds the rollout actions; the same seed gives the same values.
  std::uint64_t seed = 0;
  /// When set, the leaf value is value_function(environment at the leaf)
  /// instead of rollouts (terminal leaves are still worth 0).
  std::function<double(const Environment&)> value_function = {};
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// The true simulator as a SearchModel. Needs a Discrete action space.
class SimulatorModel final : public SearchModel {
 public:
  /// `prototype` fixes the action set; the search root is passed to
  /// initial_inference. Throws Error for a Box action space or bad options.
  explicit SimulatorModel(const Environment& prototype, SimulatorModelOptions options = {});

  std::string name() const override { return "SimulatorModel(" + env_name_ + ")"; }
  int num_actions() const override { return num_actions_; }
  void begin_search() override { arena_.clear(); }
  /// Clones `root` into the arena; value from rollouts (or the value function).
  void initial_inference(const Environment& root, Inference& out) override;
  void recurrent_inference(StateHandle state, int action, Inference& out) override;
  /// True when the arena still holds `state` and it equals `root` exactly
  /// (name, step count, simulator state and observation): a deterministic
  /// world's child is then the state the acting environment reached. The
  /// arena is only emptied by begin_search(), so a reused tree must not be
  /// shared with another search on the same model.
  bool same_state(StateHandle state, const Environment& root) const override;

  /// The environment behind a handle (for tests and value functions).
  const Environment& environment(StateHandle state) const;
  /// States in the arena of the current search.
  int arena_size() const { return static_cast<int>(arena_.size()); }
  /// Environment steps taken so far, tree transitions and rollouts together.
  std::int64_t env_steps() const { return env_steps_; }
  const SimulatorModelOptions& options() const { return options_; }

 private:
  double leaf_value(const Environment& env);
  double rollout(const Environment& env);
  void fill(StateHandle state, double reward, bool terminal, Inference& out);

  SimulatorModelOptions options_;
  std::string env_name_;
  int num_actions_ = 0;
  std::vector<Vec> actions_;  // one-element action vectors, built once
  std::vector<std::unique_ptr<Environment>> arena_;
  Rng rng_;
  std::int64_t env_steps_ = 0;
};

}  // namespace lookahead::search
