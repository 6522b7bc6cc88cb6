#pragma once
/// \file
/// Receding-horizon control on top of any TrajectorySolver: solve from the
/// current state, apply the first control, shift the plan one step to warm
/// start the next solve.

#include <memory>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead {

/// How the step that shifting opens at the end of the plan is filled.
enum class ShiftFill {
  RepeatLast,  ///< copy the last control (mpc.pytorch's warm start)
  Zero,        ///< zero (clamped into the box)
};

/// The plan moved one step earlier: u[k] <- u[k+1], the last filled per `fill`;
/// states x[k] <- x[k+1] and the last repeated (solvers re-simulate them).
Trajectory shift_plan(const Trajectory& plan, const ShootingProblem& problem,
                      ShiftFill fill = ShiftFill::RepeatLast);
/// shift_plan() into `out`, reusing its storage (no allocation once it holds
/// a plan of this size). `out` must not be `plan`.
void shift_plan_into(const Trajectory& plan, const ShootingProblem& problem, ShiftFill fill,
                     Trajectory& out);

struct MpcOptions {
  bool warm_start = true;  ///< shift the previous plan into the next solve
  ShiftFill fill = ShiftFill::RepeatLast;
  /// Bang-bang restarts per tick (0 = off; needs a control box). A
  /// warm-started local solver can settle at a plan with every control on one
  /// bound (pushing against a limit it cannot pass: a KKT point), which long
  /// horizons reach from hanging down. With R > 0 the controller also rolls
  /// out the 2R plans "one bound until step s, the other after" (s = k T / R,
  /// both orders), solves from the cheapest of them as well, and keeps the
  /// better of the two solves. Costs one extra solve and 2RT model steps.
  int switch_restarts = 0;
  /// The iteration cap of a cold tick — the first after construction or
  /// reset(), with no plan to shift — and the solver's own cap after it (0 =
  /// the solver's own throughout; needs a solver with a cap,
  /// TrajectorySolver::iteration_cap). From a symmetric start (hanging at
  /// rest) a few iterations from zero controls leave the first plan
  /// undecided between swinging left and right, and the next ticks pay for
  /// turning it round.
  int cold_start_iterations = 0;
  void validate() const;  ///< Error naming the field
};

/// Holds a problem, a solver and the current plan. Not thread-safe (the
/// solver has scratch space); use one controller per thread.
class MpcController {
 public:
  MpcController(ShootingProblem problem, std::unique_ptr<TrajectorySolver> solver,
                MpcOptions options = {});
  /// Solves from x and returns the first control of the new plan. When the
  /// solver fails (NumericalFailure, or a plan or cost that is not finite) the
  /// controller applies the shifted previous plan instead (zero clamped into
  /// the box when there is none) and counts the failure: it never returns NaN.
  Vec act(const Vec& x);
  /// act() with the control written into `u`. With switch_restarts = 0 and a
  /// solver whose solve_into reuses storage (BoxIlqr on its fixed-size path)
  /// a tick allocates nothing once the controller has a plan and `u` has nu entries.
  void act(const Vec& x, Vec& u);
  /// Ticks whose solve failed and fell back to the previous plan.
  int failures() const { return failures_; }
  /// Ticks at which a bang-bang restart gave the better plan.
  int restarts_taken() const { return restarts_taken_; }
  /// Forgets the plan and the failure count (the next act() starts cold).
  void reset() {
    has_plan_ = false;
    failures_ = 0;
    restarts_taken_ = 0;
  }
  const SolveResult& last_result() const { return last_; }
  const ShootingProblem& problem() const { return problem_; }
  TrajectorySolver& solver() { return *solver_; }

 private:
  ShootingProblem problem_;
  std::unique_ptr<TrajectorySolver> solver_;
  MpcOptions options_;
  SolveResult last_;
  Trajectory fallback_;  ///< the shifted plan: warm start, and the plan applied on failure
  bool has_plan_ = false;
  int failures_ = 0;
  int restarts_taken_ = 0;
};

/// One closed-loop episode: the environment's state is the controller's
/// state at every tick (the environment must expose the state the problem's
/// dynamics use, as PendulumEnv does for GymPendulumDynamics).
struct ClosedLoopResult {
  std::vector<Vec> states;   ///< steps + 1
  std::vector<Vec> actions;  ///< steps
  std::vector<double> rewards;
  std::vector<double> solve_seconds;
  std::vector<int> iterations;
  std::vector<SolveStatus> statuses;
  double total_reward = 0.0;
  int steps = 0;
  bool terminated = false;
  bool truncated = false;
  /// Number of ticks whose solve did not converge.
  int unconverged = 0;
  /// Ticks whose solve failed, so the shifted previous plan was applied.
  int solver_failures = 0;
};

/// Runs until the environment terminates or truncates, or `max_steps` ticks.
ClosedLoopResult run_closed_loop(Environment& env, MpcController& controller, int max_steps);

}  // namespace lookahead
