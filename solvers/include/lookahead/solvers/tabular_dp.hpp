#pragma once
/// \file
/// Dynamic programming over a finite model: value iteration to a fixed point
/// and finite-horizon backward induction over (state, steps left), one
/// planner with options, statuses and the exact evaluation of a given
/// (possibly time-dependent) policy.
///
/// `TabularModel` is the neutral face of a finite model: a true P table, or a
/// model an agent learned (counts turned into probabilities). A pair the
/// model knows nothing of has no outcomes; the planner gives it the value
/// `TabularDpOptions::unknown_value` (optimism for pairs not yet tried).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <lookahead/solvers/trajectory.hpp>

namespace lookahead {

/// One outcome of taking an action: (prob, next, reward, terminated).
struct TabularOutcome {
  double prob = 0.0;
  int next_state = 0;
  double reward = 0.0;
  bool terminated = false;  ///< the episode ends: no value follows
};

/// An immutable finite model: outcomes per (state, action), each list empty
/// (unknown pair) or with probabilities summing to 1.
class TabularModel {
 public:
  /// `table` is indexed s * num_actions + a. Validated: sizes, states in
  /// range, probabilities in [0, 1] summing to 1 within 1e-9, finite rewards;
  /// throws Error naming the entry and the value.
  TabularModel(int num_states, int num_actions, std::vector<std::vector<TabularOutcome>> table);

  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  /// P[s][a]; s and a are not range-checked (the planner's hot path).
  const std::vector<TabularOutcome>& outcomes(int s, int a) const {
    return table_[static_cast<std::size_t>(s * num_actions_ + a)];
  }
  bool known(int s, int a) const { return !outcomes(s, a).empty(); }

 private:
  int num_states_;
  int num_actions_;
  std::vector<std::vector<TabularOutcome>> table_;
};

/// How the finite-horizon planner breaks exact ties between actions.
enum class DpTieBreak {
  /// The lowest action index (numpy's argmax).
  LowestIndex,
  /// The action chosen with one step fewer when it is among the maximisers,
  /// else the lowest index: the policy changes with the steps left only where
  /// that pays, so on a deterministic world an undiscounted plan still takes
  /// the shortest way instead of waiting first.
  PreviousStage,
};

struct TabularDpOptions {
  /// nullopt: value iteration to a fixed point; a value H >= 0: backward
  /// induction over h = 0..H steps left (exact, no iteration test).
  std::optional<int> horizon;
  double gamma = 1.0;  ///< discount in [0, 1]
  /// Value iteration: stop when no value changed by tolerance or more in a
  /// sweep (> 0); the policy evaluation of `evaluate` uses it too.
  double tolerance = 1e-12;
  int max_iterations = 1000000;                    ///< value iteration: sweeps at most (> 0)
  double unknown_value = 0.0;                      ///< Q of a pair without outcomes (finite)
  DpTieBreak tie_break = DpTieBreak::LowestIndex;  ///< finite horizon only
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// What a solve or an evaluation found. Value iteration fills one stage
/// (value[0], policy[0]: the fixed point and its greedy policy); backward
/// induction fills value[h] for h = 0..H and policy[h] for h = 1..H
/// (policy[0] is empty: no step is left to choose); an evaluation fills
/// value[0] only (the policy's value from step 0) and leaves horizon unset.
struct TabularDpResult {
  SolveStatus status = SolveStatus::MaxIterations;
  int iterations = 0;        ///< sweeps (value iteration) or stages (backward induction)
  double residual = 0.0;     ///< largest change of V in the last sweep (0 for backward induction)
  std::int64_t backups = 0;  ///< Q(s, a) backups computed
  std::string message;
  std::optional<int> horizon;  ///< backward induction: H (else unset)
  std::vector<std::vector<double>> value;
  std::vector<std::vector<int>> policy;
  /// Q(s, a) at s * num_actions + a: of the fixed point, or with H steps left.
  std::vector<double> q;

  bool converged() const { return status == SolveStatus::Converged; }
  /// V with `steps_left` steps to go (value iteration: the fixed point for
  /// any steps_left). Unchecked.
  double value_at(int steps_left, int s) const {
    return value[horizon ? static_cast<std::size_t>(steps_left) : 0][static_cast<std::size_t>(s)];
  }
  /// The greedy action with `steps_left` >= 1 steps to go. Unchecked.
  int action_at(int steps_left, int s) const {
    return policy[horizon ? static_cast<std::size_t>(steps_left) : 0][static_cast<std::size_t>(s)];
  }
};

/// A time-dependent deterministic policy: step_policy[t][s] is the action in
/// s at step t of an episode (t = 0, 1, ...); steps past the end use the last
/// entry, so a stationary policy is a list of one.
using StepPolicy = std::vector<std::vector<int>>;

/// The expected backup sum_o p (r + gamma V(s') [not terminated]) of (s, a)
/// against `later`, or `unknown_value` for a pair without outcomes.
double tabular_backup(const TabularModel& model, int s, int a, std::span<const double> later,
                      double gamma, double unknown_value);

/// The planner. Holds only its options: solve and evaluate allocate their
/// results, so one planner may serve several threads.
class TabularDp {
 public:
  /// Validates the options.
  explicit TabularDp(TabularDpOptions options = {});

  /// Optimal values and a greedy policy. Value iteration sweeps in place
  /// (Gauss-Seidel) from V = 0, then extracts Q and the policy from the last
  /// V (ties to the lowest index); status Converged or MaxIterations.
  /// Backward induction is exact: status Converged, iterations = H.
  TabularDpResult solve(const TabularModel& model) const;

  /// The exact value of `policy` from every state at step 0, in value[0]:
  /// within `horizon` steps, or (no horizon) the stationary tail to a
  /// tolerance change by synchronous sweeps (each sweep is one step more),
  /// then backwards over the earlier steps. Throws Error for an empty policy,
  /// a stage of the wrong size or an action out of range.
  TabularDpResult evaluate(const TabularModel& model, const StepPolicy& policy) const;

  const TabularDpOptions& options() const { return options_; }

 private:
  TabularDpResult value_iteration(const TabularModel& model) const;
  TabularDpResult backward_induction(const TabularModel& model, int horizon) const;

  TabularDpOptions options_;
};

/// "lowest-index" or "previous-stage".
std::string to_string(DpTieBreak tie_break);

}  // namespace lookahead
