#pragma once
/// \file
/// A model-based agent that knows how many steps are left. It learns a count
/// model N(s, a, s') from its real transitions and, after every episode (or
/// every `replan_every`), plans backwards over (state, steps left) on that
/// model with finite-horizon dynamic programming (solvers' `TabularDp`). Its
/// greedy policy depends on the steps left, as the optimum within a time
/// limit does (no stationary policy reaches that optimum on a slippery lake).
///
/// The agent counts its own steps since the episode began, so it must be
/// told the episode's limit (`horizon`); past it, it acts as with `horizon`
/// steps left.

#include <cstdint>
#include <string>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/learned_model.hpp>
#include <lookahead/rl/tabular/q_table.hpp>
#include <lookahead/solvers/tabular_dp.hpp>

namespace lookahead::tabular {

struct TimeAwareOptions {
  int horizon = 200;  ///< steps per episode the agent plans for (>= 1)
  /// Discount within the horizon in [0, 1]: 1 plans for the probability of a
  /// success within the limit (0/1 rewards), < 1 also prefers sooner ones.
  double gamma = 1.0;
  /// The behaviour policy (default: epsilon-greedy 0.1, random ties) over the
  /// planned Q with the steps left of each step.
  ExplorationOptions exploration;
  /// Value of a pair tried fewer than min_visits times (finite): >= the
  /// largest return (1 on FrozenLake) is optimism that has every pair tried.
  double initial_q = 0.0;
  int min_visits = 1;    ///< visits before a pair's counts enter the plan (>= 1)
  int replan_every = 1;  ///< episodes between plans (>= 1)
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

class TimeAwareAgent final : public TabularAgent {
 public:
  /// Validates the options; throws Error for non-positive sizes. Plans once
  /// on the empty model (every pair at initial_q).
  TimeAwareAgent(int num_states, int num_actions, const TimeAwareOptions& options,
                 std::uint64_t seed);

  std::string name() const override { return "time-aware"; }
  /// The behaviour action in s with horizon - (steps this episode) steps left.
  int act(int s) override;
  /// Counts the transition (the plan changes only at replanning).
  void observe(const Experience& e) override;
  /// Ends the episode: resets the step clock and replans when due.
  void end_episode() override;
  /// Q with `horizon` steps left (the first step's) of the last plan.
  const QTable& q() const override { return q_; }
  /// The planner's Q(s, a) backups so far.
  std::int64_t value_updates() const override { return updates_; }
  /// Every backup: each replanning recomputes every value by DP.
  std::int64_t changing_updates() const override { return updates_; }
  /// Entry t = the plan's policy with horizon - t steps left (t < horizon),
  /// then the policy with horizon steps left.
  StepPolicy greedy_step_policy() const override;

  const TimeAwareOptions& options() const { return options_; }
  const StochasticModel& model() const { return model_; }
  /// The last plan (value[h], policy[h] per steps left h = 0..horizon).
  const TabularDpResult& plan() const { return plan_; }
  /// Steps left at the next act (horizon when past the limit).
  int steps_left() const;
  /// Plans now on the counts so far.
  void replan();

 private:
  TimeAwareOptions options_;
  StochasticModel model_;
  TabularModel planned_model_;  // the counts as of the last plan
  TabularDp planner_;
  TabularDpResult plan_;
  QTable q_;
  QTable acting_q_;  // row s: Q with the current steps left, for the explorer
  Explorer explorer_;
  Rng acting_rng_;
  std::int64_t updates_ = 0;
  int step_ = 0;  // steps taken in this episode
  std::int64_t episodes_ = 0;
};

}  // namespace lookahead::tabular
