#pragma once
/// \file
/// Tabular Q-learning and Dyna-Q (Sutton & Barto, section 8.2): each real step
/// is a Q-learning update, then `planning_steps` simulated updates from a
/// learned model. planning_steps = 0 is plain Q-learning.

#include <cstdint>
#include <string>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/rl/tabular/learned_model.hpp>
#include <lookahead/rl/tabular/q_table.hpp>

namespace lookahead::rl {

/// Which learned model planning uses and how it backs up.
enum class PlanningModel {
  /// Last seen (r, s') per (s, a); sample updates (the textbook Dyna-Q).
  Deterministic,
  /// Counts N(s, a, s'): draw s' from the counts, sample update with step alpha.
  StochasticSample,
  /// Counts N(s, a, s'): expected update Q(s,a) = sum p(s') (r(s') + gamma max Q(s')).
  StochasticExpected,
};

/// "deterministic", "stochastic-sample" or "stochastic-expected".
std::string to_string(PlanningModel model);
/// Parses the names of to_string; throws Error naming the value otherwise.
PlanningModel planning_model_from_string(const std::string& name);

struct DynaQOptions {
  double alpha = 0.1;      ///< step size in (0, 1]
  double gamma = 0.95;     ///< discount in [0, 1]
  double epsilon = 0.1;    ///< constant exploration rate in [0, 1]
  int planning_steps = 0;  ///< n >= 0 model updates per real step
  double initial_q = 0.0;  ///< initial Q (finite); > 0 is optimism that drives exploration
  TieBreak tie_break = TieBreak::Random;
  PlanningModel model = PlanningModel::Deterministic;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// Q-learning plus Dyna planning. Acting and planning draw from separate
/// streams, both fixed by the seed, so changing n leaves the acting stream's
/// sequence of draws intact.
class DynaQAgent final : public TabularAgent {
 public:
  /// Validates the options; throws Error for non-positive sizes.
  DynaQAgent(int num_states, int num_actions, const DynaQOptions& options, std::uint64_t seed);

  std::string name() const override;
  int act(int s) override;
  void observe(const Experience& e) override;
  const QTable& q() const override { return q_; }
  std::int64_t value_updates() const override { return updates_; }

  const DynaQOptions& options() const { return options_; }
  const DeterministicModel& deterministic_model() const { return det_model_; }
  const StochasticModel& stochastic_model() const { return stoch_model_; }

 private:
  void q_update(int s, int a, double reward, int next, bool terminated);
  void plan_once();

  DynaQOptions options_;
  QTable q_;
  DeterministicModel det_model_;
  StochasticModel stoch_model_;
  Rng acting_rng_;
  Rng planning_rng_;
  std::int64_t updates_ = 0;
};

/// The seed of a secondary stream derived from an agent's seed (planning).
std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream);

}  // namespace lookahead::rl
