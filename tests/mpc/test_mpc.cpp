// Receding-horizon control: plan shifting, and the Pendulum-v1 swing-up from
// hanging down closed loop with box-constrained iLQR.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <memory>
#include <numbers>
#include <utility>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/linear_dynamics.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/batch.hpp>

#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/mpc/terminal_value.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/sampling.hpp>
#include "../test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;

namespace {

ShootingProblem pendulum_problem(int horizon) {
  return ShootingProblem(std::make_shared<GymPendulumDynamics>(),
                         std::make_shared<QuadraticCost>(pendulum_swingup_cost()), nullptr, horizon,
                         Vec::Constant(1, -2.0), Vec::Constant(1, 2.0));
}

}  // namespace

BOOST_AUTO_TEST_SUITE(mpc)

BOOST_AUTO_TEST_CASE(shift_plan_moves_controls_one_step) {
  const ShootingProblem p = pendulum_problem(4);
  Trajectory plan;
  for (int k = 0; k < 4; ++k) plan.u.push_back(Vec::Constant(1, k + 0.5));
  p.rollout(Vec::Zero(2), plan.u, plan);
  const Trajectory s = shift_plan(plan, p);
  BOOST_TEST(s.horizon() == 4);
  for (int k = 0; k < 3; ++k) BOOST_TEST(s.u[k](0) == plan.u[k + 1](0));
  BOOST_TEST(s.u[3](0) == plan.u[3](0));
  BOOST_TEST(s.x[0] == plan.x[1]);
  const Trajectory z = shift_plan(plan, p, ShiftFill::Zero);
  BOOST_TEST(z.u[3](0) == 0.0);
  plan.u.pop_back();
  BOOST_CHECK_THROW(shift_plan(plan, p), Error);
}

BOOST_AUTO_TEST_CASE(pendulum_swingup_closed_loop) {
  // Homework setting with a 1 s horizon: T = 20, 10 LQR iterations per tick,
  // 200 steps from (pi, 0). The pendulum must be up and stay up.
  BoxIlqrOptions o;
  o.lqr_iter = 10;
  MpcController ctl(pendulum_problem(20), std::make_unique<BoxIlqr>(o));
  TimeLimit env(std::make_unique<PendulumEnv>(), 200);
  env.reset(0);
  env.set_state(Vec{{std::numbers::pi, 0.0}});
  const ClosedLoopResult r = run_closed_loop(env, ctl, 1000);
  BOOST_TEST(r.steps == 200);
  BOOST_TEST(r.truncated);
  double worst_late = 0.0;
  for (int k = 150; k <= 200; ++k)
    worst_late = std::max(worst_late, std::abs(angle_normalize(r.states[k](0))));
  BOOST_TEST_MESSAGE("T=20 closed loop: total reward "
                     << r.total_reward << ", largest angle in the "
                     << "last 50 steps " << worst_late << ", " << r.unconverged
                     << " unconverged ticks");
  BOOST_TEST(worst_late < 0.05);
  BOOST_TEST(r.total_reward > -450.0);
  for (const Vec& u : r.actions) BOOST_TEST(std::abs(u(0)) <= 2.0);
}

BOOST_AUTO_TEST_CASE(homework_setting_matches_mpc_pytorch) {
  // mpc.pytorch's box-DDP on the homework's problem (T = 10, LQR_ITER = 10,
  // shifted warm start) scores -412.30 from (pi, 0) over 200 steps and
  // -373.56 from (pi, 1) over 500 steps (numbers quoted in the terminal-value
  // issue). The same algorithm here must land on the same trajectories.
  struct Case {
    Vec x0;
    int steps;
    double reference;
  };
  for (const Case& c : {Case{Vec{{std::numbers::pi, 0.0}}, 200, -412.30},
                        Case{Vec{{std::numbers::pi, 1.0}}, 500, -373.56}}) {
    BoxIlqrOptions o;
    o.lqr_iter = 10;
    MpcController ctl(pendulum_problem(10), std::make_unique<BoxIlqr>(o));
    TimeLimit env(std::make_unique<PendulumEnv>(), c.steps);
    env.reset(0);
    env.set_state(c.x0);
    const ClosedLoopResult r = run_closed_loop(env, ctl, c.steps);
    BOOST_TEST_MESSAGE("T=10 from (" << c.x0(0) << ", " << c.x0(1) << "): " << r.total_reward
                                     << " (mpc.pytorch " << c.reference << ")");
    BOOST_TEST(std::abs(r.total_reward - c.reference) < 0.01);
  }
}

BOOST_AUTO_TEST_CASE(failed_solves_fall_back_to_the_shifted_plan) {
  // A solver that works on even calls and returns NaN plans on odd ones.
  struct Flaky final : TrajectorySolver {
    BoxIlqr inner;
    int calls = 0;
    std::string name() const override { return "flaky"; }
    SolveResult solve(const ShootingProblem& p, const Vec& x0, const Trajectory* warm) override {
      SolveResult r = inner.solve(p, x0, warm);
      if (calls++ % 2 == 1) {
        for (Vec& u : r.trajectory.u) u.setConstant(std::nan(""));
        r.status = SolveStatus::NumericalFailure;
      }
      return r;
    }
  };
  const ShootingProblem p = pendulum_problem(15);
  MpcController ctl(p, std::make_unique<Flaky>());
  TimeLimit env(std::make_unique<PendulumEnv>(), 40);
  env.reset(0);
  env.set_state(Vec{{0.4, 0.0}});
  const ClosedLoopResult r = run_closed_loop(env, ctl, 40);
  BOOST_TEST(r.solver_failures == 20);
  for (const Vec& u : r.actions) {
    BOOST_TEST(u.allFinite());
    BOOST_TEST(std::abs(u(0)) <= 2.0);
  }
  // The fallback is the previous plan moved one step: from 0.4 rad it still balances.
  BOOST_TEST(std::abs(angle_normalize(r.states.back()(0))) < 0.1);
  BOOST_CHECK_THROW(ctl.act(Vec{{std::nan(""), 0.0}}), Error);
}

BOOST_AUTO_TEST_CASE(warm_start_saves_iterations) {
  // Near upright, consecutive problems differ little: the shifted plan should
  // need fewer iterations than a cold start from zero controls.
  BoxIlqrOptions o;
  o.lqr_iter = 100;
  const Vec x{{0.3, -0.5}};
  MpcController warm(pendulum_problem(30), std::make_unique<BoxIlqr>(o));
  MpcController cold(pendulum_problem(30), std::make_unique<BoxIlqr>(o),
                     MpcOptions{.warm_start = false});
  GymPendulumDynamics f;
  Vec xw = x, xc = x;
  int warm_iters = 0, cold_iters = 0;
  for (int k = 0; k < 20; ++k) {
    const Vec uw = warm.act(xw);
    const Vec uc = cold.act(xc);
    if (k > 0) {
      warm_iters += warm.last_result().iterations;
      cold_iters += cold.last_result().iterations;
    }
    xw = f.step(xw, uw);
    xc = f.step(xc, uc);
  }
  BOOST_TEST_MESSAGE("iterations over 19 ticks: warm " << warm_iters << ", cold " << cold_iters);
  BOOST_TEST(warm_iters < cold_iters);
  BOOST_CHECK_THROW(warm.act(Vec::Zero(3)), Error);
}

BOOST_AUTO_TEST_CASE(batches_match_serial_solves) {
  const ShootingProblem p = pendulum_problem(10);
  std::vector<Vec> starts;
  PendulumEnv env;
  for (std::uint64_t s = 0; s < 9; ++s) {
    env.reset(s);
    starts.push_back(env.state());
  }
  // Seeded planners too: each problem gets its own solver, seeded by index.
  const SolverFactory cem = [](int i) {
    CemOptions o;
    o.samples = 50;
    o.seed = static_cast<std::uint64_t>(i);
    return std::make_unique<Cem>(o);
  };
  const SolverFactory ilqr = [](int) { return std::make_unique<BoxIlqr>(); };
  for (const SolverFactory& make : {ilqr, cem}) {
    const auto serial = solve_batch(p, make, starts, 1);
    const auto parallel = solve_batch(p, make, starts, 2);
    BOOST_REQUIRE_EQUAL(serial.size(), 9u);
    for (std::size_t i = 0; i < 9; ++i) {
      BOOST_TEST(serial[i].cost == parallel[i].cost);
      BOOST_TEST(serial[i].trajectory.u.front()(0) == parallel[i].trajectory.u.front()(0));
    }
  }
  const auto make_env = [&starts](int i) {
    auto e = std::make_unique<TimeLimit>(std::make_unique<PendulumEnv>(), 30);
    e->reset(0);
    e->set_state(starts[static_cast<std::size_t>(i)]);
    return std::unique_ptr<Environment>(std::move(e));
  };
  const auto a = run_closed_loop_batch(p, ilqr, make_env, 5, 30, 1);
  const auto b = run_closed_loop_batch(p, ilqr, make_env, 5, 30, 2);
  for (std::size_t i = 0; i < 5; ++i) {
    BOOST_TEST(a[i].total_reward == b[i].total_reward);
    BOOST_TEST(a[i].steps == 30);
  }
  BOOST_CHECK_THROW(solve_batch(p, ilqr, {Vec::Zero(3)}, 1), Error);
}

BOOST_AUTO_TEST_CASE(pendulum_mpc_config_is_validated) {
  PendulumMpcConfig c;
  c.horizon = 0;
  BOOST_CHECK_THROW(run_pendulum_mpc(c), Error);
  c = PendulumMpcConfig{};
  c.init = Vec{{std::nan(""), 0.0}};
  BOOST_CHECK_THROW(run_pendulum_mpc(c), Error);
  c = PendulumMpcConfig{};
  c.solver.name = "magic";
  BOOST_CHECK_THROW(run_pendulum_mpc(c), Error);
}

BOOST_AUTO_TEST_CASE(reference_optimum_is_found) {
  BOOST_TEST(std::abs(reference_swingup_cost(Vec{{std::numbers::pi, 0.0}}, 200) - 295.30) < 0.01);
}

BOOST_AUTO_TEST_CASE(open_loop_polish_reaches_the_reference_optimum) {
  // The 200-step swing-up optimum from (pi, 0) is 295.30 (multi-start iLQR,
  // bang-bang enumeration and grid DP agree; quoted in the terminal-value
  // issue). Receding horizon with T = 50..65 lands within 13% of it; BoxIlqr
  // on the whole 200-step problem, warm-started from that closed loop, must
  // reach it.
  const ShootingProblem whole = pendulum_problem(200);
  const Vec x0{{std::numbers::pi, 0.0}};
  for (int T : {50, 60}) {
    PendulumMpcConfig c;
    c.horizon = T;
    c.solver.iterations = 20;
    const PendulumMpcRun run = run_pendulum_mpc(c);
    Trajectory init;
    init.u = run.episodes.front().actions;
    BoxIlqrOptions o;
    o.lqr_iter = 500;
    const SolveResult r = BoxIlqr(o).solve(whole, x0, &init);
    BOOST_TEST_MESSAGE("T=" << T << " closed loop " << -run.metrics.total_reward
                            << ", polished open loop " << r.cost);
    BOOST_TEST(r.converged(), r.message);
    BOOST_TEST(std::abs(r.cost - 295.30) < 0.01);
  }
}

BOOST_AUTO_TEST_CASE(every_solver_family_swings_up_to_a_similar_cost) {
  // Closed loop, T = 20, from hanging down: iLQR sets the reference; every
  // other family must hold the pendulum up and score within 10% of it
  // (measured: Ceres +0.4%, NLopt L-BFGS +0.8%, CEM -2.2% with 500 samples,
  // MPPI +7.7%).
  PendulumMpcConfig c;
  c.horizon = 20;
  c.solver.iterations = 10;
  const double ilqr = run_pendulum_mpc(c).metrics.total_reward;
  struct Family {
    const char* name;
    int iterations;
    int samples;
  };
  for (const Family& f : {Family{"ceres", 20, 0}, Family{"nlopt:LD_LBFGS", 50, 0},
                          Family{"cem", 5, 300}, Family{"mppi", 1, 500}}) {
    PendulumMpcConfig s = c;
    s.solver = SolverSpec{};
    s.solver.name = f.name;
    s.solver.iterations = f.iterations;
    if (f.samples) s.solver.samples = f.samples;
    const EpisodeMetrics m = run_pendulum_mpc(s).metrics;
    BOOST_TEST_MESSAGE(f.name << ": " << m.total_reward << " (iLQR " << ilqr << ")");
    BOOST_TEST(m.held_upright, f.name);
    BOOST_TEST(std::abs(m.total_reward - ilqr) <= 0.10 * std::abs(ilqr), f.name);
  }
}

BOOST_AUTO_TEST_CASE(status_says_when_a_solver_hits_its_limit) {
  const ShootingProblem p = pendulum_problem(30);
  const Vec x0{{3.0, 0.0}};
  for (const char* name : {"ilqr", "ceres", "nlopt:LD_LBFGS", "cem", "mppi"}) {
    SolverSpec spec;
    spec.name = name;
    spec.iterations = 1;
    spec.samples = 50;
    const SolveResult r = make_solver(spec)->solve(p, x0, nullptr);
    BOOST_TEST_CONTEXT(name) {
      BOOST_TEST((r.status == SolveStatus::MaxIterations), to_string(r.status)
                                                               << ": " << r.message);
      BOOST_TEST(std::isfinite(r.cost));
    }
  }
}

BOOST_AUTO_TEST_CASE(mpc_against_the_cvode_plant) {
  // Model mismatch both ways: the Gym step plans for the continuous-time plant.
  PendulumMpcConfig c;
  c.solver.iterations = 10;
  c.plant = PendulumPlant::Cvode;
  const EpisodeMetrics m = run_pendulum_mpc(c).metrics;
  BOOST_TEST_MESSAGE("Gym-step model on the CVODE plant: " << m.total_reward);
  BOOST_TEST(m.held_upright);
}

BOOST_AUTO_TEST_CASE(model_and_plant_names_round_trip_and_bad_ones_name_the_field) {
  for (const PendulumModel m : {PendulumModel::GymStep, PendulumModel::Cvode,
                                PendulumModel::LearnedParams, PendulumModel::LearnedFeatures})
    BOOST_TEST((parse_pendulum_model(to_string(m), "model") == m), to_string(m));
  BOOST_TEST((parse_pendulum_model("learned", "model") == PendulumModel::LearnedFeatures));
  BOOST_TEST(to_string(PendulumModel::GymStep) == "true");
  BOOST_TEST(is_learned(PendulumModel::LearnedParams));
  BOOST_TEST(!is_learned(PendulumModel::Cvode));
  BOOST_TEST(error_of([] { parse_pendulum_model("learned-by-magic", "--model"); }) ==
             "--model: 'learned-by-magic' is not one of true, cvode, learned, learned-params, "
             "learned-features");
  for (const PendulumPlant p : {PendulumPlant::Gym, PendulumPlant::Cvode})
    BOOST_TEST((parse_pendulum_plant(to_string(p), "plant") == p), to_string(p));
  BOOST_TEST(error_of([] { parse_pendulum_plant("magic", "plant"); }) ==
             "plant: 'magic' is not one of gym, cvode");
}

BOOST_AUTO_TEST_CASE(value_targets_are_costs_to_go) {
  // Upright at rest costs nothing; hanging down costs the reference optimum;
  // tail samples along the optimal trajectory never cost more than its start.
  const auto samples =
      pendulum_value_targets({Vec{{0.0, 0.0}}, Vec{{std::numbers::pi, 0.0}}}, 200, 20, 2);
  BOOST_REQUIRE_EQUAL(samples.size(), 2u + 2u * 5u);
  BOOST_TEST(std::abs(samples.front().value) < 1e-9);
  double hanging = -1.0;
  for (const auto& s : samples)
    if (s.x(0) == std::numbers::pi && s.x(1) == 0.0) hanging = s.value;
  BOOST_TEST(std::abs(hanging - 295.30) < 0.01);
  for (const auto& s : samples) BOOST_TEST(s.value <= hanging + 1e-9);
  BOOST_TEST(pendulum_value_grid(4, 3).size() == 12u);
  BOOST_TEST(pendulum_dynamics_tag().find("Pendulum-v1") == 0u);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(bang_bang_restarts_leave_the_torque_limit_optimum) {
  // At T = 70 the warm-started iLQR settles on a plan that pushes +2 against
  // gravity forever (every control on the bound: a KKT point) and never
  // swings up; the restarts find the swing-up, at the optimum 295.30.
  PendulumMpcConfig c;
  c.horizon = 70;
  c.solver.name = "ilqr";
  c.solver.iterations = 10;
  const EpisodeMetrics plain = run_pendulum_mpc(c).metrics;
  BOOST_TEST(!plain.held_upright);
  c.switch_restarts = 8;
  const EpisodeMetrics restarted = run_pendulum_mpc(c).metrics;
  BOOST_TEST(restarted.held_upright);
  BOOST_TEST(-restarted.total_reward == 295.30, boost::test_tools::tolerance(1e-3));
  c.switch_restarts = -1;
  BOOST_TEST(contains(error_of([&] { run_pendulum_mpc(c); }), "switch_restarts = -1"));
  MpcOptions o;
  o.switch_restarts = 2;
  const auto lin = std::make_shared<LinearDynamics>(Mat::Identity(1, 1), Mat::Identity(1, 1));
  const ShootingProblem unbounded(
      lin, std::make_shared<QuadraticCost>(Vec::Zero(1), Mat::Identity(1, 1), Mat::Identity(1, 1)),
      nullptr, 5);
  BOOST_TEST(contains(error_of([&] { MpcController m(unbounded, std::make_unique<BoxIlqr>(), o); }),
                      "needs a control box"));
}

BOOST_AUTO_TEST_CASE(a_cold_tick_gets_its_own_iteration_cap) {
  // The first tick (no plan to shift) gets 50 iterations, every later one
  // the solver's 3; the cap comes back after it.
  PendulumMpcConfig c;
  c.horizon = 30;
  const ShootingProblem problem = pendulum_mpc_problem(c);
  MpcOptions o;
  o.cold_start_iterations = 50;
  BoxIlqrOptions three;
  three.lqr_iter = 3;
  MpcController m(problem, std::make_unique<BoxIlqr>(three), o);
  const Vec start{{2.0, 0.5}};  // off the symmetric rest: the first plan needs iterations
  m.act(start);
  const int first = m.last_result().iterations;
  BOOST_TEST(first > 3);
  BOOST_TEST(m.solver().iteration_cap() == 3);
  m.act(start);
  BOOST_TEST(m.last_result().iterations <= 3);
  m.reset();
  m.act(start);
  BOOST_TEST(m.last_result().iterations == first);  // cold again after reset()
  // Without it the first tick stops at 3.
  MpcController plain(problem, std::make_unique<BoxIlqr>(three));
  plain.act(start);
  BOOST_TEST(plain.last_result().iterations <= 3);
  // A solver without a cap, and a negative budget, are refused by name.
  BOOST_TEST(contains(error_of([&] { MpcController bad(problem, std::make_unique<Cem>(), o); }),
                      "cold_start_iterations = 50 needs a solver with an iteration cap"));
  o.cold_start_iterations = -1;
  BOOST_TEST(contains(error_of([&] { o.validate(); }), "cold_start_iterations = -1"));
  c.cold_start_iterations = -2;
  BOOST_TEST(contains(error_of([&] { run_pendulum_mpc(c); }), "cold_start_iterations = -2"));
}

BOOST_AUTO_TEST_CASE(a_terminal_value_on_a_small_grid_closes_half_the_gap_at_t10) {
  // The terminal-value recipe on a small DP (128 x 81 nodes, 32 x 24 cells,
  // about a second): with it T = 10 MPC (3 iterations per tick) must close at
  // least half the gap to the optimum that plain T = 10 leaves, from both
  // starts (measured: 418.5 -> 346.8 of 295.3; 377.8 -> 293.5 of 280.9).
  PendulumTerminalValueOptions o;
  o.dp.angles = 128;
  o.dp.speeds = 81;
  o.dp.threads = 2;
  o.basis.theta_cells = 32;
  o.basis.speed_cells = 24;
  const auto value = std::make_shared<PeriodicValueFunction>(fit_pendulum_terminal_value(o));
  for (const auto& [speed, steps] : {std::pair{0.0, 200}, std::pair{1.0, 500}}) {
    const Vec init{{std::numbers::pi, speed}};
    PendulumMpcConfig c;
    c.horizon = 10;
    c.solver.iterations = 3;
    c.init = init;
    c.steps = steps;
    const double plain = -run_pendulum_mpc(c).metrics.total_reward;
    c.terminal_value = value;
    const EpisodeMetrics with = run_pendulum_mpc(c).metrics;
    const SwingupValueCheck check = check_value_along_swingup(*value, init, steps);
    const double optimum = check.optimal_cost;
    BOOST_TEST_MESSAGE("from (pi, " << speed << "): plain " << plain << ", with V "
                                    << -with.total_reward << ", optimum " << optimum
                                    << "; V along the optimum: RMSE " << check.rmse);
    BOOST_TEST(-with.total_reward - optimum <= 0.5 * (plain - optimum));
    BOOST_TEST(-with.total_reward >= optimum - 1e-6);  // nothing beats the optimum
    BOOST_TEST(check.states == steps / 2 + 1);
  }
  // The grid value on the same DP (its nodes, nothing fitted) closes most of
  // the gap (measured: 418.5 -> 305.0; 377.8 -> 286.1).
  o.basis.kind = ValueBasisKind::Grid;
  const auto grid = std::make_shared<PeriodicValueFunction>(fit_pendulum_terminal_value(o));
  for (const auto& [speed, steps] : {std::pair{0.0, 200}, std::pair{1.0, 500}}) {
    PendulumMpcConfig c;
    c.horizon = 10;
    c.solver.iterations = 3;
    c.init = Vec{{std::numbers::pi, speed}};
    c.steps = steps;
    const double plain = -run_pendulum_mpc(c).metrics.total_reward;
    c.terminal_value = grid;
    const double with = -run_pendulum_mpc(c).metrics.total_reward;
    const double optimum = best_swingup_trajectory(c.init, steps).cost;
    BOOST_TEST_MESSAGE("grid value from (pi, " << speed << "): plain " << plain << ", with V "
                                               << with << ", optimum " << optimum);
    BOOST_TEST(with - optimum <= 0.25 * (plain - optimum));
    BOOST_TEST(with >= optimum - 1e-6);
  }
  BOOST_TEST(contains(error_of([&] { check_value_along_swingup(*value, Vec::Zero(3), 200); }),
                      "init has 3 entries"));
  BOOST_TEST(
      contains(error_of([&] { check_value_along_swingup(*value, Vec::Zero(2), 1); }), "steps = 1"));
}
