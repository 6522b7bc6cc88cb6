#include <lookahead/mpc/mpc_controller.hpp>

#include <chrono>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/interrupt.hpp>

namespace lookahead {

Trajectory shift_plan(const Trajectory& plan, const ShootingProblem& problem, ShiftFill fill) {
  Trajectory out;
  shift_plan_into(plan, problem, fill, out);
  return out;
}

void shift_plan_into(const Trajectory& plan, const ShootingProblem& problem, ShiftFill fill,
                     Trajectory& out) {
  problem.check_trajectory(plan, "shift_plan");
  const std::size_t N = plan.u.size();
  out.u.resize(N);
  out.x.resize(N + 1);
  for (std::size_t k = 0; k + 1 < N; ++k) out.u[k] = plan.u[k + 1];
  Vec& last = out.u[N - 1];
  if (fill == ShiftFill::RepeatLast) {
    last = plan.u.back();
  } else {
    last.setZero(problem.nu());
    if (problem.bounded()) last = last.cwiseMax(problem.u_min()).cwiseMin(problem.u_max());
  }
  for (std::size_t k = 0; k < N; ++k) out.x[k] = plan.x[k + 1];
  out.x[N] = plan.x.back();
}

void MpcOptions::validate() const {
  if (switch_restarts < 0 || switch_restarts > 1000)
    throw make_error("MpcOptions: switch_restarts = ", switch_restarts, " must be in [0, 1000]");
  if (cold_start_iterations < 0 || cold_start_iterations > 100000)
    throw make_error("MpcOptions: cold_start_iterations = ", cold_start_iterations,
                     " must be in [0, 100000]");
}

MpcController::MpcController(ShootingProblem problem, std::unique_ptr<TrajectorySolver> solver,
                             MpcOptions options)
    : problem_(std::move(problem)), solver_(std::move(solver)), options_(options) {
  if (!solver_) throw Error("MpcController: solver is null");
  options_.validate();
  if (options_.switch_restarts > 0 && !problem_.bounded())
    throw Error("MpcController: switch_restarts needs a control box (the problem is unbounded)");
  if (options_.cold_start_iterations > 0 && solver_ && solver_->iteration_cap() < 1)
    throw make_error("MpcController: cold_start_iterations = ", options_.cold_start_iterations,
                     " needs a solver with an iteration cap; ", solver_->name(), " has none");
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
  Vec u;
  act(x, u);
  return u;
}

void MpcController::act(const Vec& x, Vec& u_out) {
  if (x.size() != problem_.nx())
    throw make_error("MpcController: state has ", x.size(), " entries, nx = ", problem_.nx());
  if (!x.allFinite()) throw make_error("MpcController: the state is not finite");
  if (has_plan_) {
    shift_plan_into(last_.trajectory, problem_, options_.fill, fallback_);
  } else {
    fallback_.u = problem_.constant_controls(Vec::Zero(problem_.nu()));
    fallback_.x.assign(fallback_.u.size() + 1, x);
  }
  // A cold tick may get its own budget; the solver's cap comes back after it.
  const int tick_cap = solver_->iteration_cap();
  const bool cold = !has_plan_ && options_.cold_start_iterations > 0;
  if (cold) solver_->set_iteration_cap(options_.cold_start_iterations);
  // Into last_, reusing its storage; fallback_ (not last_) is the warm start.
  solver_->solve_into(problem_, x, options_.warm_start && has_plan_ ? &fallback_ : nullptr, last_);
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
    if (usable(alt, T) && (!usable(last_, T) || alt.cost < last_.cost)) {
      last_ = std::move(alt);
      ++restarts_taken_;
    }
  }
  if (cold) solver_->set_iteration_cap(tick_cap);
  if (!usable(last_, problem_.horizon())) {
    ++failures_;
    last_.trajectory = fallback_;
    for (Vec& u : last_.trajectory.u) u = problem_.clamp(u);
    last_.status = SolveStatus::NumericalFailure;
    last_.message += " (the controller applied the shifted previous plan)";
  }
  has_plan_ = true;
  u_out = last_.trajectory.u.front();
}

ClosedLoopResult run_closed_loop(Environment& env, MpcController& controller, int max_steps) {
  if (max_steps < 1) throw make_error("run_closed_loop: max_steps = ", max_steps, " must be >= 1");
  ClosedLoopResult r;
  r.states.push_back(env.state());
  for (int k = 0; k < max_steps; ++k) {
    poll_interrupt();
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
