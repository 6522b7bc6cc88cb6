#include <lookahead/mpc/mpc_controller.hpp>

#include <chrono>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

Trajectory shift_plan(const Trajectory& plan, const ShootingProblem& problem, ShiftFill fill) {
  problem.check_trajectory(plan, "shift_plan");
  Trajectory out;
  out.u.assign(plan.u.begin() + 1, plan.u.end());
  out.u.push_back(fill == ShiftFill::RepeatLast ? plan.u.back()
                                                : problem.clamp(Vec::Zero(problem.nu())));
  out.x.assign(plan.x.begin() + 1, plan.x.end());
  out.x.push_back(plan.x.back());
  return out;
}

void MpcOptions::validate() const {
  if (switch_restarts < 0 || switch_restarts > 1000)
    throw make_error("MpcOptions: switch_restarts = ", switch_restarts, " must be in [0, 1000]");
}

MpcController::MpcController(ShootingProblem problem, std::unique_ptr<TrajectorySolver> solver,
                             MpcOptions options)
    : problem_(std::move(problem)), solver_(std::move(solver)), options_(options) {
  if (!solver_) throw Error("MpcController: solver is null");
  options_.validate();
  if (options_.switch_restarts > 0 && !problem_.bounded())
    throw Error("MpcController: switch_restarts needs a control box (the problem is unbounded)");
}

namespace {

bool usable(const SolveResult& r, int horizon) {
  if (r.status == SolveStatus::NumericalFailure || !std::isfinite(r.cost)) return false;
  if (r.trajectory.horizon() != horizon) return false;
  for (const Vec& u : r.trajectory.u)
    if (!u.allFinite()) return false;
  return true;
}

}  // namespace

Vec MpcController::act(const Vec& x) {
  if (x.size() != problem_.nx())
    throw make_error("MpcController: state has ", x.size(), " entries, nx = ", problem_.nx());
  if (!x.allFinite()) throw make_error("MpcController: the state is not finite");
  Trajectory fallback;
  if (has_plan_) {
    fallback = shift_plan(last_.trajectory, problem_, options_.fill);
  } else {
    fallback.u = problem_.constant_controls(Vec::Zero(problem_.nu()));
    fallback.x.assign(fallback.u.size() + 1, x);
  }
  SolveResult result =
      solver_->solve(problem_, x, options_.warm_start && has_plan_ ? &fallback : nullptr);
  if (options_.switch_restarts > 0) {
    // The cheapest one-switch bang-bang plan, polished by the same solver.
    const int T = problem_.horizon(), R = options_.switch_restarts;
    Trajectory best, trial;
    double best_cost = std::numeric_limits<double>::infinity();
    std::vector<Vec> u(static_cast<std::size_t>(T));
    for (int order = 0; order < 2; ++order)
      for (int k = 0; k < R; ++k) {
        const int s = static_cast<int>(std::lround(double(k) * T / R));
        for (int t = 0; t < T; ++t)
          u[static_cast<std::size_t>(t)] =
              (t < s) == (order == 0) ? problem_.u_max() : problem_.u_min();
        const double c = problem_.rollout(x, u, trial);
        if (c < best_cost) {
          best_cost = c;
          best = trial;
        }
      }
    SolveResult alt = solver_->solve(problem_, x, &best);
    if (usable(alt, T) && (!usable(result, T) || alt.cost < result.cost)) {
      result = std::move(alt);
      ++restarts_taken_;
    }
  }
  if (!usable(result, problem_.horizon())) {
    ++failures_;
    result.trajectory = fallback;
    for (Vec& u : result.trajectory.u) u = problem_.clamp(u);
    result.status = SolveStatus::NumericalFailure;
    result.message += " (the controller applied the shifted previous plan)";
  }
  last_ = std::move(result);
  has_plan_ = true;
  return last_.trajectory.u.front();
}

ClosedLoopResult run_closed_loop(Environment& env, MpcController& controller, int max_steps) {
  if (max_steps < 1) throw make_error("run_closed_loop: max_steps = ", max_steps, " must be >= 1");
  ClosedLoopResult r;
  r.states.push_back(env.state());
  for (int k = 0; k < max_steps; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const Vec u = controller.act(env.state());
    r.solve_seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    const SolveResult& s = controller.last_result();
    r.iterations.push_back(s.iterations);
    r.statuses.push_back(s.status);
    if (!s.converged()) ++r.unconverged;
    r.solver_failures = controller.failures();
    const Step st = env.step(u);
    r.actions.push_back(u);
    r.rewards.push_back(st.reward);
    r.total_reward += st.reward;
    r.states.push_back(env.state());
    ++r.steps;
    if (st.terminated || st.truncated) {
      r.terminated = st.terminated;
      r.truncated = st.truncated;
      break;
    }
  }
  return r;
}

}  // namespace lookahead
