#pragma once
/// \file
/// The search experiments: one per group of the MCTS task's questions
/// (../shared/questions.md, Task 1), each a sweep through this module's
/// searches whose tables and findings (with verdicts on the textbook claims)
/// come from the measured numbers.
///
///   search-trace          Q1, Q6  the four phases traced on a tiny MDP; incremental means
///   search-ucb-c          Q2, Q7  c of UCB1 and c1 of pUCT against return and tree shape
///   search-simulations    Q3      root-value spread and return against simulations
///   search-rollouts       Q4, Q5  random rollouts against value-guided leaves (exact truth)
///   search-priors         Q5      good, uniform and misleading priors steering visits
///   search-temperature    Q8      move-selection distribution and return against τ
///   search-vs-exhaustive  Q9      MCTS against full-width depth search at equal model calls
///   search-pendulum       -       Pendulum-v1 swing-up by pUCT with a fitted value, vs MPC
///
/// Runs are spread over settings.threads with parallel_for and written by
/// index, so the numbers do not depend on the thread count.

#include <string>
#include <vector>

#include <lookahead/dynamics/experiment.hpp>

namespace lookahead::search {

/// The names run_search_experiment accepts, in the order above.
std::vector<std::string> search_experiment_names();

/// The settings each experiment lets a config override (ExperimentSettings::params;
/// sweeps are sorted and repeats dropped). Error for an unknown name, listing
/// the valid ones.
std::vector<ExperimentParam> search_experiment_params(const std::string& name);

/// Runs one experiment. Throws Error naming an unknown experiment (and
/// listing the valid ones) or invalid settings ("<experiment>.<key>" for a
/// bad parameter).
ExperimentResult run_search_experiment(const std::string& name, const ExperimentSettings& s);

}  // namespace lookahead::search
