// Figures of the tree-search experiments (gnuplot panels over their CSV tables).
#include <algorithm>

#include <lookahead/rl/search/experiments.hpp>

#include "figures.hpp"

namespace lookahead::cli {

namespace {

std::string lp(const std::string& x, const std::string& y, const std::string& title) {
  return "DATA using \"" + x + "\":\"" + y + "\" with linespoints lw 2 pt 7 title '" + title + "'";
}

std::string pts(const std::string& x, const std::string& y, const std::string& title) {
  return "DATA using \"" + x + "\":\"" + y + "\" with points pt 7 ps 1.2 title '" + title + "'";
}

// Points per labelled row (the label is the CSV's first column).
std::string labelled(const std::string& y, const std::string& title) {
  return "DATA using 0:\"" + y + "\":xtic(1) with points pt 7 ps 1.5 title '" + title + "'";
}

}  // namespace

std::optional<Figure> search_figure(const std::string& name, const std::string& suffix) {
  const auto names = search::search_experiment_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
  if (name == "search-trace" && suffix.empty())
    return Figure{
        "UCT traced on the two-armed toy MDP: each simulation's backup and the root's "
        "incremental mean",
        {{"simulation",
          "return at the root",
          {pts("simulation", "backed_up_return", "backed-up return"),
           lp("simulation", "root_value", "root value (incremental mean)"),
           pts("simulation", "leaf_value", "rollout value at the new leaf")}},
         {"simulation",
          "depth",
          {lp("simulation", "selection_depth", "selection stopped at"),
           pts("simulation", "expanded_depth", "expanded node")}}}};
  if (name == "search-trace" && suffix == "aggregation")
    return Figure{"Incremental means of discounted returns converge on the exact values",
                  {{"simulations",
                    "|root value - V*|",
                    {lp("simulations", "root_value_error", "error")},
                    true,
                    true},
                   {"simulations",
                    "Q of each arm",
                    {lp("simulations", "q_arm0", "arm 0"), lp("simulations", "q_arm1", "arm 1"),
                     lp("simulations", "exact_q_arm0", "exact arm 0"),
                     lp("simulations", "exact_q_arm1", "exact arm 1")},
                    true}}};
  if (name == "search-ucb-c" && suffix.empty())
    return Figure{
        "UCT: exploration constant c against return and tree shape",
        {{"c", "CartPole-v1 return", {lp("c", "cartpole_return", "mean return")}},
         {"c", "FrozenLake 4x4 success", {lp("c", "lake_success", "success rate")}},
         {"c",
          "tree at the start",
          {lp("c", "cartpole_max_depth", "CartPole max depth"),
           lp("c", "lake_max_depth", "FrozenLake max depth")}},
         {"c",
          "visit share of the best root action",
          {lp("c", "cartpole_best_share", "CartPole"), lp("c", "lake_best_share", "FrozenLake")}}}};
  if (name == "search-ucb-c")
    return Figure{"pUCT on CartPole-v1: c1 against return and tree depth",
                  {{"c1", "mean return", {lp("c1", "cartpole_return", "return")}, true},
                   {"c1", "max depth at the start", {lp("c1", "max_depth", "depth")}, true}}};
  if (name == "search-simulations" && suffix.empty())
    return Figure{
        "UCT root value over seeds against simulations (one CartPole-v1 state)",
        {{"simulations",
          "standard deviation of the root value",
          {lp("simulations", "root_value_std", "std over seeds")},
          true,
          true},
         {"simulations", "mean root value", {lp("simulations", "root_value_mean", "mean")}, true},
         {"simulations",
          "seeds agreeing on the action",
          {lp("simulations", "action_agreement", "agreement")},
          true}}};
  if (name == "search-simulations")
    return Figure{"UCT on CartPole-v1: return against simulations per move",
                  {{"simulations per move",
                    "mean return",
                    {lp("simulations", "mean_return", "return")},
                    true}}};
  if (name == "search-rollouts" && suffix.empty())
    return Figure{"Random rollouts from each state of the 4x4 lake against exact values",
                  {{"state",
                    "value",
                    {pts("state", "optimal_value", "V* (exact)"),
                     pts("state", "random_policy_value", "random policy (exact)"),
                     pts("state", "rollout_mean", "mean of rollouts")}}}};
  if (name == "search-rollouts")
    return Figure{"UCT root value at the start by leaf evaluation",
                  {{"simulations",
                    "root value",
                    {lp("simulations", "exact_value", "V* (exact)"),
                     lp("simulations", "rollout_mean", "random rollouts"),
                     lp("simulations", "value_mean", "exact value at leaves"),
                     lp("simulations", "noisy_value_mean", "value + noise 0.1")},
                    true},
                   {"simulations",
                    "standard deviation over seeds",
                    {lp("simulations", "rollout_std", "random rollouts"),
                     lp("simulations", "value_std", "exact value"),
                     lp("simulations", "noisy_value_std", "value + noise")},
                    true}}};
  if (name == "search-priors")
    return Figure{"pUCT on the 8x8 lake: how the prior steers the root visits",
                  {{"simulations",
                    "share of root visits on optimal actions",
                    {lp("simulations", "good_optimal_share", "good prior"),
                     lp("simulations", "uniform_optimal_share", "uniform prior"),
                     lp("simulations", "misleading_optimal_share", "misleading prior")},
                    true},
                   {"simulations",
                    "closed-loop success",
                    {lp("simulations", "good_success", "good prior"),
                     lp("simulations", "uniform_success", "uniform prior"),
                     lp("simulations", "misleading_success", "misleading prior")},
                    true}}};
  if (name == "search-temperature")
    return Figure{
        "pUCT: temperature against the move distribution and the return",
        {{"temperature",
          "move distribution",
          {lp("temperature", "p_most_visited", "p(most visited)"),
           lp("temperature", "entropy", "entropy [nats]")}},
         {"temperature", "CartPole-v1 return", {lp("temperature", "mean_return", "mean")}}}};
  if (name == "search-vs-exhaustive" && suffix.empty())
    return Figure{
        "CartPole-v1: full-width depth search against UCT at equal model calls",
        {{"model calls per move",
          "mean return",
          {lp("model_calls", "depth_rollout_return", "depth search, rollout leaves"),
           lp("model_calls", "depth_zero_return", "depth search, no evaluation"),
           lp("model_calls", "uct_return", "UCT")},
          true},
         {"model calls per move",
          "depth reached",
          {lp("model_calls", "depth", "depth search"), lp("model_calls", "uct_max_depth", "UCT")},
          true}}};
  if (name == "search-vs-exhaustive")
    return Figure{"FrozenLake 4x4 without an evaluation function: success at equal model calls",
                  {{"model calls per move",
                    "success",
                    {lp("model_calls", "depth_success", "full-width depth search"),
                     lp("model_calls", "uct_success", "UCT with rollouts")},
                    true}}};
  if (name == "search-pendulum" && suffix.empty())
    return Figure{
        "Pendulum-v1 swing-up by pUCT from θ = π (T: torques, S: simulations per move, w0: start "
        "speed; no-V: leaf value 0)",
        {{"configuration", "total reward", {labelled("total_reward", "pUCT")}},
         {"configuration",
          "max |θ| over the last 50 steps [rad]",
          {labelled("final_max_abs_angle", "pUCT")}}}};
  if (name == "search-pendulum" && suffix == "trajectory")
    return Figure{
        "pUCT swing-up from (π, 0): 5 torques, 100 simulations",
        {{"step",
          "state",
          {"DATA using \"step\":\"theta\" with lines lw 2 title 'θ [rad]'",
           "DATA using \"step\":\"thetadot\" with lines lw 2 title 'θ̇ [rad/s]'"}},
         {"step", "torque", {"DATA using \"step\":\"torque\" with steps lw 2 title 'u'"}}}};
  return std::nullopt;
}

}  // namespace lookahead::cli
