#include <lookahead/rl/tabular/shaping.hpp>

#include <cmath>
#include <cstdlib>
#include <deque>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::tabular {

void ShapingOptions::validate() const {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw make_error("ShapingOptions: gamma = ", gamma, " outside [0, 1]");
  }
  if (!std::isfinite(potential_scale)) {
    throw make_error("ShapingOptions: potential_scale = ", potential_scale, " must be finite");
  }
  if (!(step_penalty >= 0.0) || !std::isfinite(step_penalty)) {
    throw make_error("ShapingOptions: step_penalty = ", step_penalty, " must be finite and >= 0");
  }
  if (!(hole_penalty >= 0.0) || !std::isfinite(hole_penalty)) {
    throw make_error("ShapingOptions: hole_penalty = ", hole_penalty, " must be finite and >= 0");
  }
  if (!(goal_scale > 0.0) || !std::isfinite(goal_scale)) {
    throw make_error("ShapingOptions: goal_scale = ", goal_scale, " must be finite and > 0");
  }
  if (!(step_cost >= 0.0) || !std::isfinite(step_cost)) {
    throw make_error("ShapingOptions: step_cost = ", step_cost, " must be finite and >= 0");
  }
  if (!(terminal_reward >= 0.0) || !std::isfinite(terminal_reward)) {
    throw make_error("ShapingOptions: terminal_reward = ", terminal_reward,
                     " must be finite and >= 0");
  }
}

std::vector<std::string> shaping_names() {
  return {"none",         "potential",   "potential-grid", "step-penalty",
          "hole-penalty", "scaled-goal", "notebook"};
}

std::string to_string(ShapingKind kind) {
  switch (kind) {
    case ShapingKind::None:
      return "none";
    case ShapingKind::Potential:
      return "potential";
    case ShapingKind::PotentialGrid:
      return "potential-grid";
    case ShapingKind::StepPenalty:
      return "step-penalty";
    case ShapingKind::HolePenalty:
      return "hole-penalty";
    case ShapingKind::ScaledGoal:
      return "scaled-goal";
    case ShapingKind::Notebook:
      return "notebook";
  }
  return "unknown";
}

ShapingKind shaping_from_string(const std::string& name) {
  for (const ShapingKind k : {ShapingKind::None, ShapingKind::Potential, ShapingKind::PotentialGrid,
                              ShapingKind::StepPenalty, ShapingKind::HolePenalty,
                              ShapingKind::ScaledGoal, ShapingKind::Notebook}) {
    if (to_string(k) == name) return k;
  }
  throw make_error("unknown shaping '", name, "' (valid: ", join(shaping_names()), ")");
}

bool changes_task(ShapingKind kind) {
  return kind != ShapingKind::None && kind != ShapingKind::Potential &&
         kind != ShapingKind::PotentialGrid;
}

namespace {

// States entered by a terminating outcome. On FrozenLake termination is a
// function of the state entered, so these are the holes and the goal.
std::vector<bool> terminal_states(const TabularMdp& mdp) {
  std::vector<bool> terminal(static_cast<std::size_t>(mdp.num_states()), false);
  for (int s = 0; s < mdp.num_states(); ++s)
    for (int a = 0; a < mdp.num_actions(); ++a)
      for (const MdpOutcome& o : mdp.outcomes(s, a))
        if (o.terminated && o.prob > 0.0) terminal[static_cast<std::size_t>(o.next_state)] = true;
  return terminal;
}

}  // namespace

std::vector<int> goal_distances(const TabularMdp& mdp) {
  const auto ns = static_cast<std::size_t>(mdp.num_states());
  const std::vector<bool> terminal = terminal_states(mdp);
  // Reverse edges s' <- s of the non-terminal states, so one BFS from all goals.
  std::vector<std::vector<int>> into(ns);
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (terminal[static_cast<std::size_t>(s)]) continue;
    for (int a = 0; a < mdp.num_actions(); ++a)
      for (const MdpOutcome& o : mdp.outcomes(s, a))
        if (o.prob > 0.0) into[static_cast<std::size_t>(o.next_state)].push_back(s);
  }
  std::vector<int> dist(ns, -1);
  std::deque<int> frontier;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_goal(s)) {
      dist[static_cast<std::size_t>(s)] = 0;
      frontier.push_back(s);
    }
  }
  while (!frontier.empty()) {
    const int s = frontier.front();
    frontier.pop_front();
    for (const int p : into[static_cast<std::size_t>(s)]) {
      if (dist[static_cast<std::size_t>(p)] >= 0) continue;
      dist[static_cast<std::size_t>(p)] = dist[static_cast<std::size_t>(s)] + 1;
      frontier.push_back(p);
    }
  }
  return dist;
}

RewardShaping::RewardShaping(const TabularMdp& mdp, const ShapingOptions& options)
    : options_(options), terminal_(terminal_states(mdp)) {
  options_.validate();
  const auto ns = static_cast<std::size_t>(mdp.num_states());
  goal_.resize(ns);
  for (std::size_t s = 0; s < ns; ++s) goal_[s] = mdp.is_goal(static_cast<int>(s));
  potential_.assign(ns, 0.0);
  if (options_.kind == ShapingKind::Potential) {
    // gamma^d is V* of a deterministic lake: positive, so falling into a hole
    // (Phi = 0 there) costs Phi(s). A potential like -d would instead pay +d
    // for every hole, because Phi must be 0 at terminals to keep the policy.
    const std::vector<int> dist = goal_distances(mdp);
    for (std::size_t s = 0; s < ns; ++s)
      if (!terminal_[s] && dist[s] >= 0)
        potential_[s] = options_.potential_scale * std::pow(options_.gamma, dist[s]);
  }
  if (options_.kind == ShapingKind::PotentialGrid) {
    const int cols = options_.grid_columns;
    if (cols < 1 || mdp.num_states() % cols != 0)
      throw make_error("ShapingOptions: grid_columns = ", cols, " does not divide the ",
                       mdp.num_states(), " states into rows (potential-grid needs a grid world)");
    // The Manhattan distance to the nearest goal, walls and holes ignored.
    for (std::size_t s = 0; s < ns; ++s) {
      if (terminal_[s]) continue;
      int best = -1;
      for (std::size_t g = 0; g < ns; ++g) {
        if (!goal_[g]) continue;
        const int si = static_cast<int>(s), gi = static_cast<int>(g);
        const int d = std::abs(si / cols - gi / cols) + std::abs(si % cols - gi % cols);
        if (best < 0 || d < best) best = d;
      }
      if (best >= 0) potential_[s] = options_.potential_scale * std::pow(options_.gamma, best);
    }
  }
}

double RewardShaping::reward(const Experience& e) const {
  const auto next = static_cast<std::size_t>(e.next_state);
  switch (options_.kind) {
    case ShapingKind::None:
      return e.reward;
    case ShapingKind::Potential:
    case ShapingKind::PotentialGrid: {
      const double after = e.terminated ? 0.0 : potential_[next];
      return e.reward + options_.gamma * after - potential_[static_cast<std::size_t>(e.state)];
    }
    case ShapingKind::StepPenalty:
      return e.reward - options_.step_penalty;
    case ShapingKind::HolePenalty:
      return e.terminated && !goal_[next] && !terminal_[static_cast<std::size_t>(e.state)]
                 ? e.reward - options_.hole_penalty
                 : e.reward;
    case ShapingKind::ScaledGoal:
      return e.terminated && goal_[next] ? e.reward * options_.goal_scale : e.reward;
    case ShapingKind::Notebook:
      // A terminal state's self-loop (an absorbing row of the MDP) earns nothing.
      if (terminal_[static_cast<std::size_t>(e.state)]) return 0.0;
      if (!e.terminated) return -options_.step_cost;
      return goal_[next] ? options_.terminal_reward : -options_.terminal_reward;
  }
  return e.reward;
}

TabularMdp shaped_mdp(const TabularMdp& mdp, const RewardShaping& shaping) {
  const int ns = mdp.num_states();
  const int na = mdp.num_actions();
  std::vector<std::vector<MdpOutcome>> P(static_cast<std::size_t>(ns) * std::size_t(na));
  std::vector<bool> goal(static_cast<std::size_t>(ns));
  for (int s = 0; s < ns; ++s) {
    goal[static_cast<std::size_t>(s)] = mdp.is_goal(s);
    for (int a = 0; a < na; ++a) {
      auto& list = P[static_cast<std::size_t>(s * na + a)];
      for (MdpOutcome o : mdp.outcomes(s, a)) {
        o.reward = shaping.reward({s, a, o.reward, o.next_state, o.terminated});
        list.push_back(o);
      }
    }
  }
  return TabularMdp(ns, na, std::move(P), std::move(goal), mdp.start_state());
}

}  // namespace lookahead::tabular
