#pragma once
/// \file
/// Batches of independent problems (mpc.pytorch's N_BATCH) solved in
/// parallel, each with its own solver object, with results identical to
/// solving them one by one.

#include <functional>
#include <memory>
#include <vector>

#include <lookahead/mpc/mpc_controller.hpp>

namespace lookahead {

/// Makes the solver for problem i (a fresh one per problem, so seeded
/// planners give the same answer whatever the thread count).
using SolverFactory = std::function<std::unique_ptr<TrajectorySolver>(int index)>;

/// One solve of `problem` from each start state, on `threads` threads.
std::vector<SolveResult> solve_batch(const ShootingProblem& problem, const SolverFactory& make,
                                     const std::vector<Vec>& starts, int threads);

/// Closed-loop episodes in parallel: episode i runs `make_env(i)` (reset and
/// positioned by the caller's function) under an MpcController built from
/// `make(i)`.
std::vector<ClosedLoopResult> run_closed_loop_batch(
    const ShootingProblem& problem, const SolverFactory& make,
    const std::function<std::unique_ptr<Environment>(int index)>& make_env, int episodes,
    int max_steps, int threads, MpcOptions options = {});

}  // namespace lookahead
