#include <lookahead/mpc/pendulum_mpc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/dynamics_environment.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/dynamics/statistics.hpp>
#include <lookahead/mpc/learned_model.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>

namespace lookahead {

std::string to_string(PendulumModel model) {
  switch (model) {
    case PendulumModel::GymStep:
      return "true";
    case PendulumModel::Cvode:
      return "cvode";
    case PendulumModel::LearnedParams:
      return "learned-params";
    case PendulumModel::LearnedFeatures:
      return "learned-features";
  }
  return "unknown";
}

PendulumModel parse_pendulum_model(const std::string& text, const std::string& field) {
  if (text == "true") return PendulumModel::GymStep;
  if (text == "cvode") return PendulumModel::Cvode;
  if (text == "learned-params") return PendulumModel::LearnedParams;
  // "learned" is the short name of the model that learns the most.
  if (text == "learned" || text == "learned-features") return PendulumModel::LearnedFeatures;
  throw make_error(field, ": '", text,
                   "' is not one of true, cvode, learned, learned-params, learned-features");
}

bool is_learned(PendulumModel model) {
  return model == PendulumModel::LearnedParams || model == PendulumModel::LearnedFeatures;
}

std::string to_string(PendulumPlant plant) {
  switch (plant) {
    case PendulumPlant::Gym:
      return "gym";
    case PendulumPlant::Cvode:
      return "cvode";
  }
  return "unknown";
}

PendulumPlant parse_pendulum_plant(const std::string& text, const std::string& field) {
  if (text == "gym") return PendulumPlant::Gym;
  if (text == "cvode") return PendulumPlant::Cvode;
  throw make_error(field, ": '", text, "' is not one of gym, cvode");
}

void PendulumMpcConfig::validate() const {
  if (horizon < 1) throw make_error("PendulumMpcConfig: horizon = ", horizon, " must be >= 1");
  if (steps < 1) throw make_error("PendulumMpcConfig: steps = ", steps, " must be >= 1");
  if (batch < 1) throw make_error("PendulumMpcConfig: batch = ", batch, " must be >= 1");
  if (threads < 1) throw make_error("PendulumMpcConfig: threads = ", threads, " must be >= 1");
  if (switch_restarts < 0 || switch_restarts > 1000)
    throw make_error("PendulumMpcConfig: switch_restarts = ", switch_restarts,
                     " must be in [0, 1000]");
  if (cold_start_iterations < 0 || cold_start_iterations > 100000)
    throw make_error("PendulumMpcConfig: cold_start_iterations = ", cold_start_iterations,
                     " must be in [0, 100000]");
  if (init.size() != 2 || !init.allFinite())
    throw make_error("PendulumMpcConfig: init has ", init.size(),
                     " entries or is not finite; expected theta, thetadot");
  if (!(learn_noise >= 0) || !std::isfinite(learn_noise))
    throw make_error("PendulumMpcConfig: learn_noise = ", learn_noise, " must be >= 0");
  if (learn_episodes < 2 || learn_steps < 20)
    throw make_error("PendulumMpcConfig: learn_episodes = ", learn_episodes,
                     ", learn_steps = ", learn_steps, " must be >= 2 and >= 20");
}

EpisodeMetrics episode_metrics(const ClosedLoopResult& r) {
  EpisodeMetrics m;
  m.total_reward = r.total_reward;
  m.steps = r.steps;
  m.step_us_median = 1e6 * quantile(r.solve_seconds, 0.5);
  m.step_us_p90 = 1e6 * quantile(r.solve_seconds, 0.9);
  double total = 0.0;
  for (double s : r.solve_seconds) total += s;
  m.step_us_mean = r.steps > 0 ? 1e6 * total / r.steps : 0.0;
  for (int k = static_cast<int>(r.states.size()) - 1; k >= 0; --k) {
    if (std::abs(angle_normalize(r.states[static_cast<std::size_t>(k)](0))) >= 0.1) break;
    m.swing_up_step = k;
  }
  m.held_upright = r.steps >= 50;
  for (int k = std::max(0, r.steps - 49); k <= r.steps && m.held_upright; ++k)
    m.held_upright = std::abs(angle_normalize(r.states[static_cast<std::size_t>(k)](0))) < 0.1;
  m.final_angle = angle_normalize(r.states.back()(0));
  for (int it : r.iterations) {
    m.iterations_mean += it;
    m.iterations_max = std::max(m.iterations_max, it);
  }
  if (r.steps > 0) m.iterations_mean /= r.steps;
  m.unconverged = r.unconverged;
  m.solver_failures = r.solver_failures;
  return m;
}

namespace {

// Fits the learned model to random-torque data from `plant_env`, filling the
// report (held-out prediction errors included).
std::shared_ptr<const DiscreteDynamics> fit_learned_model(const PendulumMpcConfig& c,
                                                          std::unique_ptr<Environment> plant_env,
                                                          const PendulumParams& params,
                                                          ModelReport& report) {
  std::shared_ptr<const DiscreteDynamics> model;
  // Random torques on the plant; the last episode is held out for the report.
  TimeLimit plant(std::move(plant_env), c.learn_steps);
  const std::vector<Transition> data =
      collect_random_transitions(plant, c.learn_episodes, c.learn_steps, c.seed + 1000);
  std::vector<Transition> train, test;
  for (const auto& t : data) (t.episode + 1 < c.learn_episodes ? train : test).push_back(t);
  if (c.learn_noise > 0) {
    Rng noise(c.seed + 2000);
    for (auto& t : train)
      for (int i = 0; i < 2; ++i) {
        t.x(i) += c.learn_noise * noise.normal();
        t.next(i) += c.learn_noise * noise.normal();
      }
  }
  if (c.model == PendulumModel::LearnedParams) {
    // Start the fit away from the truth, as a user who knows little would.
    PendulumParams guess = params;
    guess.g = 5.0;
    guess.l = 2.0;
    const PendulumFit fit = fit_pendulum_parameters(train, guess);
    model = std::make_shared<GymPendulumDynamics>(fit.params);
    report.samples = fit.samples_used;
    report.fit_cost = fit.fit.cost;
    report.converged = fit.fit.converged;
    report.g = fit.params.g;
    report.l = fit.params.l;
  } else {
    const FeatureFit fit = fit_feature_model(train, params.dt, params.max_speed);
    model = fit.model;
    report.samples = fit.samples_used;
    report.fit_cost = fit.fit.cost;
    report.converged = fit.fit.converged;
  }
  const PredictionError e = prediction_error(*model, test, 20);
  report.one_step_rmse = e.one_step_rmse;
  report.multi_step_rmse = e.multi_step_rmse;
  return model;
}

}  // namespace

std::unique_ptr<Environment> make_pendulum_plant(const PendulumMpcConfig& c) {
  if (c.plant == PendulumPlant::Cvode) return make_cvode_pendulum_plant();
  return std::make_unique<PendulumEnv>(PendulumParams{});
}

ShootingProblem pendulum_mpc_problem(const PendulumMpcConfig& c, ModelReport* report) {
  c.validate();
  const PendulumParams params;
  std::shared_ptr<const DiscreteDynamics> model;
  ModelReport fitted;
  switch (c.model) {
    case PendulumModel::GymStep:
      model = std::make_shared<GymPendulumDynamics>(params);
      break;
    case PendulumModel::Cvode:
      model = std::make_shared<CvodeDynamics>(std::make_shared<GymPendulumOde>(GymPendulumOdeParams{
                                                  .g = params.g, .m = params.m, .l = params.l}),
                                              params.dt, CvodeOptions{.rtol = 1e-8, .atol = 1e-8});
      break;
    case PendulumModel::LearnedParams:
    case PendulumModel::LearnedFeatures:
      model = fit_learned_model(c, make_pendulum_plant(c), params, fitted);
      break;
  }
  if (report) *report = fitted;
  return ShootingProblem(model, std::make_shared<QuadraticCost>(pendulum_swingup_cost()),
                         c.terminal_value, c.horizon, Vec::Constant(1, -params.max_torque),
                         Vec::Constant(1, params.max_torque));
}

PendulumMpcRun run_pendulum_mpc(const PendulumMpcConfig& c) {
  c.validate();
  const auto start = std::chrono::steady_clock::now();
  const auto make_plant = [&c] { return make_pendulum_plant(c); };
  ModelReport report;
  const ShootingProblem problem = pendulum_mpc_problem(c, &report);
  SolverSpec per_episode = c.solver;
  per_episode.threads = c.batch > 1 ? 1 : c.threads;
  const SolverFactory make = [&per_episode](int i) {
    SolverSpec s = per_episode;
    s.seed += static_cast<std::uint64_t>(i);
    return make_solver(s);
  };
  const auto make_env = [&](int i) {
    auto env = std::make_unique<TimeLimit>(make_plant(), c.steps);
    env->reset(c.seed + static_cast<std::uint64_t>(i));
    if (i == 0) env->set_state(c.init);
    return std::unique_ptr<Environment>(std::move(env));
  };
  PendulumMpcRun run;
  run.solver_name = make(0)->name();
  run.model = report;
  MpcOptions options;
  options.fill = c.fill;
  options.switch_restarts = c.switch_restarts;
  options.cold_start_iterations = c.cold_start_iterations;
  const auto batch_start = std::chrono::steady_clock::now();
  run.episodes = run_closed_loop_batch(problem, make, make_env, c.batch, c.steps,
                                       c.batch > 1 ? c.threads : 1, options);
  const double batch_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - batch_start).count();
  run.metrics = episode_metrics(run.episodes.front());
  int batch_steps = 0;
  for (const auto& e : run.episodes) {
    run.batch_reward_mean += e.total_reward;
    batch_steps += e.steps;
  }
  run.batch_reward_mean /= c.batch;
  run.problems_per_second = batch_steps / batch_seconds;
  run.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

SolveResult best_swingup_trajectory(const Vec& init, int steps) {
  const PendulumParams params;
  const ShootingProblem whole(std::make_shared<GymPendulumDynamics>(params),
                              std::make_shared<QuadraticCost>(pendulum_swingup_cost()), nullptr,
                              steps, Vec::Constant(1, -params.max_torque),
                              Vec::Constant(1, params.max_torque));
  SolveResult best;
  best.cost = std::numeric_limits<double>::infinity();
  // Short horizons find the best plans near upright (where a long first solve
  // from zero torque settles for falling and swinging back), long ones the
  // best swing-ups from below.
  for (int T : {10, 20, 30, 50, 55, 60, 65}) {
    PendulumMpcConfig c;
    c.horizon = T;
    c.steps = steps;
    c.init = init;
    c.solver.iterations = 20;
    Trajectory warm;
    warm.u = run_pendulum_mpc(c).episodes.front().actions;
    if (static_cast<int>(warm.u.size()) != steps) continue;
    BoxIlqrOptions o;
    o.lqr_iter = 500;
    SolveResult r = BoxIlqr(o).solve(whole, init, &warm);
    if (r.cost < best.cost) best = std::move(r);
  }
  return best;
}

double reference_swingup_cost(const Vec& init, int steps) {
  return best_swingup_trajectory(init, steps).cost;
}

}  // namespace lookahead
