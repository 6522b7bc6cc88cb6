#pragma once
/// \file
/// Tabular Q-learning and Dyna-Q (Sutton & Barto, section 8.2): each real step
/// is a Q-learning update, then `planning_steps` simulated updates from a
/// learned model. planning_steps = 0 is plain Q-learning; kappa > 0 is
/// Dyna-Q+ (section 8.3).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/learned_model.hpp>
#include <lookahead/rl/tabular/q_table.hpp>

namespace lookahead::tabular {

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

/// The planning budget driven by how much of the model is trustworthy: n
/// that changes over time, set by the model instead of the clock.
/// n = round(min_steps + (max_steps - min_steps) c), where c is the fraction
/// of observed (s, a) whose model is confident. Deterministic model: a pair is
/// confident after `confirmations` observations in a row that agree with its
/// model (a changed outcome resets its count to 1), so n grows as the model
/// settles and shrinks while it keeps changing (a slippery lake, a moved
/// wall). Stochastic models: after `confirmations` observations of the pair.
struct ConfidencePlanning {
  int min_steps = 0;      ///< n while no pair is confident (>= 0)
  int max_steps = 50;     ///< n when every observed pair is (>= min_steps)
  int confirmations = 3;  ///< observations that make a pair confident (>= 1)
  /// Throws Error naming `field`.member and the value.
  void validate(const std::string& field) const;
};

struct DynaQOptions {
  double alpha = 0.1;   ///< step size in (0, 1]
  double gamma = 0.95;  ///< discount in [0, 1]
  /// The behaviour policy (default: epsilon-greedy, constant 0.1, random ties).
  ExplorationOptions exploration;
  int planning_steps = 0;  ///< n >= 0 model updates per real step
  /// When set, n at each real step is round(schedule(t)) (>= 0), replacing
  /// planning_steps: the "change n over time" variant (grow or shrink).
  std::optional<Schedule> planning_schedule;
  /// When set, n follows the model's confidence (see ConfidencePlanning),
  /// replacing planning_steps; exclusive with planning_schedule.
  std::optional<ConfidencePlanning> planning_confidence;
  /// Initial Q (finite): the Q baseline. 0 is plain Dyna-Q; >= the largest
  /// return (1 on FrozenLake) is optimism that drives exploration.
  double initial_q = 0.0;
  PlanningModel model = PlanningModel::Deterministic;
  /// Dyna-Q+ when > 0 (deterministic model only): planning adds kappa sqrt(tau)
  /// to the reward of (s, a) untried for tau real steps, and plans untried
  /// actions of visited states as self-loops with reward 0.
  double kappa = 0.0;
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
  std::int64_t changing_updates() const override { return changing_; }

  const DynaQOptions& options() const { return options_; }
  const DeterministicModel& deterministic_model() const { return det_model_; }
  const StochasticModel& stochastic_model() const { return stoch_model_; }
  const Explorer& explorer() const { return explorer_; }
  /// The planning budget n of the next real step.
  int current_planning_steps() const;
  /// Fraction of observed (s, a) whose model is confident (planning_confidence
  /// only; 0 before the first observation or without it).
  double model_confidence() const;
  void end_episode() override { explorer_.end_episode(); }
  /// Real steps since (s, a) was last taken (since the start if never).
  std::int64_t steps_since_tried(int s, int a) const {
    return steps_ - last_tried_[static_cast<std::size_t>(s * q_.num_actions() + a)];
  }

 private:
  void q_update(int s, int a, double reward, int next, bool terminated);
  void plan_once();
  void plan_once_plus();
  void update_confidence(const Experience& e);
  bool keeps_model() const;

  DynaQOptions options_;
  QTable q_;
  DeterministicModel det_model_;
  StochasticModel stoch_model_;
  Explorer explorer_;
  Rng acting_rng_;
  Rng planning_rng_;
  std::int64_t updates_ = 0;
  std::int64_t changing_ = 0;
  // Dyna-Q+: real step count, the step each pair was last tried, visited states.
  std::int64_t steps_ = 0;
  std::vector<std::int64_t> last_tried_;
  std::vector<bool> visited_;
  std::vector<int> visited_list_;
  // planning_confidence: per pair, agreeing observations in a row (or the count).
  std::vector<int> streak_;
  std::int64_t observed_pairs_ = 0;
  std::int64_t confident_pairs_ = 0;
};

/// The seed of a secondary stream derived from an agent's seed (planning).
std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream);

}  // namespace lookahead::tabular
