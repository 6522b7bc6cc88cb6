#pragma once
/// \file
/// The MuZero experiments of Task 1 (questions.md), run by `lookahead
/// experiment <name>`:
///   muzero-agents   — learning curves (greedy evaluation return against
///                     environment steps and against wall time) of the
///                     homework's three agents: MCTS (pUCT), naive depth
///                     search and policy-only acting, each trained by its own
///                     self-play; median and spread over seeds.
///   muzero-ablation — the default CartPole-v1 configuration with one knob
///                     changed at a time: simulations, unroll K, n-step,
///                     temperature schedule, c1; final and area-under-curve
///                     return per setting.
/// Runs go over (setting, seed) pairs with parallel_for on `threads`; every
/// number except the wall times is the same for any thread count.

#include <string>
#include <vector>

#include <lookahead/dynamics/experiment.hpp>

namespace lookahead::muzero {

/// "muzero-agents", "muzero-ablation".
std::vector<std::string> muzero_experiment_names();

/// The settings each experiment lets a config override (ExperimentSettings::params):
/// both take env_steps, eval_interval, eval_episodes and simulations (the
/// default agent's); muzero-ablation also the swept values
/// ablation_simulations, unroll_steps, td_steps, temperature and c1 (a value
/// equal to the default's is the default row). Error for an unknown name.
std::vector<ExperimentParam> muzero_experiment_params(const std::string& name);

/// Runs one experiment. Error for an unknown name (listing the valid ones)
/// or invalid settings ("<experiment>.<key>" for a bad parameter).
ExperimentResult run_muzero_experiment(const std::string& name, const ExperimentSettings& s);

}  // namespace lookahead::muzero
