#include <lookahead/mpc/batch.hpp>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/parallel.hpp>

namespace lookahead {

std::vector<SolveResult> solve_batch(const ShootingProblem& problem, const SolverFactory& make,
                                     const std::vector<Vec>& starts, int threads) {
  for (std::size_t i = 0; i < starts.size(); ++i)
    if (starts[i].size() != problem.nx() || !starts[i].allFinite())
      throw make_error("solve_batch: start ", i, " has ", starts[i].size(),
                       " entries or is not finite (nx = ", problem.nx(), ")");
  std::vector<SolveResult> out(starts.size());
  parallel_for(static_cast<int>(starts.size()), threads, [&](int i) {
    const auto solver = make(i);
    out[static_cast<std::size_t>(i)] =
        solver->solve(problem, starts[static_cast<std::size_t>(i)], nullptr);
  });
  return out;
}

std::vector<ClosedLoopResult> run_closed_loop_batch(
    const ShootingProblem& problem, const SolverFactory& make,
    const std::function<std::unique_ptr<Environment>(int index)>& make_env, int episodes,
    int max_steps, int threads, MpcOptions options) {
  if (episodes < 1)
    throw make_error("run_closed_loop_batch: episodes = ", episodes, " must be >= 1");
  std::vector<ClosedLoopResult> out(static_cast<std::size_t>(episodes));
  parallel_for(episodes, threads, [&](int i) {
    auto env = make_env(i);
    MpcController controller(problem, make(i), options);
    out[static_cast<std::size_t>(i)] = run_closed_loop(*env, controller, max_steps);
  });
  return out;
}

}  // namespace lookahead
