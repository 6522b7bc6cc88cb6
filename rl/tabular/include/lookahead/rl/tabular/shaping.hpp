#pragma once
/// \file
/// Reward shaping: the reward an agent learns from, while success is always
/// measured on the environment's true reward. Potential-based shaping
/// F = gamma Phi(s') - Phi(s) (Ng, Harada & Russell 1999) keeps the optimal
/// policy; the other variants (step penalty, hole penalty, scaled goal
/// reward) change the task and are labelled so.

#include <string>
#include <vector>

#include <lookahead/rl/tabular/agent.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>

namespace lookahead::tabular {

enum class ShapingKind {
  None,
  /// F = gamma Phi(s') - Phi(s), Phi(s) = scale gamma^d(s) with d the BFS
  /// distance to a goal; Phi = 0 at terminal states and where no goal is
  /// reachable. Policy-preserving. It uses the map's holes: gamma^d is V* of
  /// the deterministic lake, so the agent is given the solution's shape.
  Potential,
  /// The same F with d the grid (Manhattan) distance to the nearest goal,
  /// blind to the holes: what a map's geometry alone tells. Needs the grid's
  /// width (ShapingOptions::grid_columns). Policy-preserving.
  PotentialGrid,
  /// -penalty on every step (changes the task: favours short episodes, holes too).
  StepPenalty,
  /// -penalty on entering a hole (changes the task).
  HolePenalty,
  /// The goal reward multiplied by `goal_scale` (changes the task's numbers;
  /// with 0/1 rewards and gamma < 1 it only rescales Q).
  ScaledGoal,
  /// The homework notebook's reward in place of the lake's: -step_cost on
  /// every step that does not end the episode, +terminal_reward on entering
  /// a goal, -terminal_reward on entering a hole (changes the task).
  Notebook,
};

struct ShapingOptions {
  ShapingKind kind = ShapingKind::None;
  /// The discount of F; must be the agent's gamma for policy invariance.
  double gamma = 0.95;
  double potential_scale = 1.0;    ///< Potential: Phi = scale gamma^d, finite
  double step_penalty = 0.01;      ///< StepPenalty: >= 0
  double hole_penalty = 1.0;       ///< HolePenalty: >= 0
  double goal_scale = 10.0;        ///< ScaledGoal: > 0
  double step_cost = 1.0;          ///< Notebook: >= 0
  double terminal_reward = 100.0;  ///< Notebook: >= 0
  /// PotentialGrid: the grid's width (states are row-major cells); 0 = unknown.
  int grid_columns = 0;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// "none", "potential", "potential-grid", "step-penalty", "hole-penalty", "scaled-goal",
/// "notebook".
std::vector<std::string> shaping_names();
std::string to_string(ShapingKind kind);
/// Parses shaping_names(); throws Error listing the valid ones otherwise.
ShapingKind shaping_from_string(const std::string& name);
/// False only for the policy-preserving kinds (None, Potential).
bool changes_task(ShapingKind kind);

/// Fewest steps from each state to a goal along outcomes of positive
/// probability (breadth-first search backwards from the goals); -1 when no
/// goal is reachable. Terminal states other than goals lead nowhere.
std::vector<int> goal_distances(const TabularMdp& mdp);

/// A shaping function bound to one MDP (for the goal, hole and distance tables).
class RewardShaping {
 public:
  /// Throws Error for invalid options.
  RewardShaping(const TabularMdp& mdp, const ShapingOptions& options);

  /// The reward the agent learns from for the real transition e.
  double reward(const Experience& e) const;
  /// Phi per state (all zero unless kind is Potential).
  const std::vector<double>& potential() const { return potential_; }
  const ShapingOptions& options() const { return options_; }
  /// A state entered by a terminating outcome (hole or goal).
  bool is_terminal(int s) const { return terminal_[static_cast<std::size_t>(s)]; }

 private:
  ShapingOptions options_;
  std::vector<bool> goal_;
  std::vector<bool> terminal_;
  std::vector<double> potential_;
};

/// The MDP with every reward replaced by the shaped one (for exact checks:
/// value iteration on it gives the shaped task's optimal policy).
TabularMdp shaped_mdp(const TabularMdp& mdp, const RewardShaping& shaping);

}  // namespace lookahead::tabular
