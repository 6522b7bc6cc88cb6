// `lookahead mpc`: receding-horizon control of Pendulum-v1 from a start state
// with any trajectory solver; writes the closed-loop trajectory as CSV and a
// JSON summary with the per-tick solve times.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/batch.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/solver_registry.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace lookahead::cli {

namespace {

struct MpcArgs {
  std::string solver = "ilqr";
  std::string algorithm = "LD_LBFGS";
  int horizon = 10;
  int iterations = 0;
  int samples = 0;
  double eps = -1.0;
  std::uint64_t seed = 0;
  int threads = 1;
  int steps = 200;
  std::string init = "3.141592653589793,0";
  std::string out;
  std::string json;
  std::string model = "true";
  std::string fill = "repeat";
  int batch = 1;
  bool quiet = false;
};

// The q-quantile (0..1) by linear interpolation between order statistics.
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// First step from which |angle| < 0.1 holds to the end; -1 if never.
int swing_up_step(const ClosedLoopResult& r) {
  int step = -1;
  for (int k = static_cast<int>(r.states.size()) - 1; k >= 0; --k) {
    if (std::abs(angle_normalize(r.states[static_cast<std::size_t>(k)](0))) >= 0.1) break;
    step = k;
  }
  return step;
}

std::shared_ptr<const DiscreteDynamics> controller_model(const std::string& model,
                                                         const PendulumParams& p) {
  if (model == "true") return std::make_shared<GymPendulumDynamics>(p);
  if (model == "cvode")
    return std::make_shared<CvodeDynamics>(
        std::make_shared<GymPendulumOde>(GymPendulumOdeParams{.g = p.g, .m = p.m, .l = p.l}), p.dt,
        CvodeOptions{.rtol = 1e-8, .atol = 1e-8});
  throw make_error("--model: '", model, "' is not one of true, cvode");
}

int run_mpc(const MpcArgs& a, const std::string& command_line) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (a.horizon < 1) throw make_error("--horizon: ", a.horizon, " must be >= 1");
  if (a.steps < 1) throw make_error("--steps: ", a.steps, " must be >= 1");
  if (a.iterations < 0) throw make_error("--iterations: ", a.iterations, " must be >= 1");
  if (a.samples < 0) throw make_error("--samples: ", a.samples, " must be >= 1");
  SolverSpec spec;
  spec.name = a.solver;
  spec.algorithm = a.algorithm;
  if (a.iterations > 0) spec.iterations = a.iterations;
  if (a.samples > 0) spec.samples = a.samples;
  if (a.eps >= 0) spec.eps = a.eps;
  spec.seed = a.seed;
  spec.threads = a.threads;
  const Vec x0 = parse_vector(a.init, "--init");

  if (a.batch < 1) throw make_error("--batch: ", a.batch, " must be >= 1");
  if (a.threads < 1) throw make_error("--threads: ", a.threads, " must be >= 1");
  if (a.fill != "repeat" && a.fill != "zero")
    throw make_error("--fill: '", a.fill, "' is not one of repeat, zero");
  const PendulumParams params;
  const ShootingProblem problem(controller_model(a.model, params),
                                std::make_shared<QuadraticCost>(pendulum_swingup_cost()), nullptr,
                                a.horizon, Vec::Constant(1, -params.max_torque),
                                Vec::Constant(1, params.max_torque));
  MpcOptions mpc_options;
  mpc_options.fill = a.fill == "zero" ? ShiftFill::Zero : ShiftFill::RepeatLast;
  // Episode 0 starts at --init; further episodes of a batch at reset(seed + i).
  const auto make_env = [&](int i) {
    auto env = std::make_unique<TimeLimit>(std::make_unique<PendulumEnv>(params), a.steps);
    env->reset(a.seed + static_cast<std::uint64_t>(i));
    if (i == 0) env->set_state(x0);
    return std::unique_ptr<Environment>(std::move(env));
  };
  // One solver per episode; threads go to the batch when there is one.
  SolverSpec per_episode = spec;
  if (a.batch > 1) per_episode.threads = 1;
  const SolverFactory make = [&per_episode](int i) {
    SolverSpec s = per_episode;
    s.seed += static_cast<std::uint64_t>(i);
    return make_solver(s);
  };
  const std::string solver_name = make(0)->name();
  const auto batch_start = std::chrono::steady_clock::now();
  const std::vector<ClosedLoopResult> episodes = run_closed_loop_batch(
      problem, make, make_env, a.batch, a.steps, a.batch > 1 ? a.threads : 1, mpc_options);
  const double batch_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - batch_start).count();
  const ClosedLoopResult& r = episodes.front();

  CsvTable table;
  table.header = {"step",   "theta",         "thetadot",   "action",
                  "reward", "solve_seconds", "iterations", "converged"};
  table.rows.push_back({0, r.states[0](0), r.states[0](1), std::nan(""), std::nan(""), std::nan(""),
                        std::nan(""), std::nan("")});
  for (int k = 0; k < r.steps; ++k)
    table.rows.push_back({double(k + 1), r.states[k + 1](0), r.states[k + 1](1), r.actions[k](0),
                          r.rewards[k], r.solve_seconds[k], double(r.iterations[k]),
                          r.statuses[k] == SolveStatus::Converged ? 1.0 : 0.0});
  if (!a.out.empty()) write_output(a.out, to_csv(table));

  double mean_iter = 0.0;
  int max_iter = 0;
  for (int k = 0; k < r.steps; ++k) {
    mean_iter += r.iterations[k];
    max_iter = std::max(max_iter, r.iterations[k]);
  }
  mean_iter /= r.steps;
  const int up_step = swing_up_step(r);
  bool held = r.steps >= 50;
  for (int k = std::max(0, r.steps - 49); k <= r.steps && held; ++k)
    held = std::abs(angle_normalize(r.states[k](0))) < 0.1;
  const double final_angle = angle_normalize(r.states.back()(0));
  const double median_us = 1e6 * quantile(r.solve_seconds, 0.5);
  const double p90_us = 1e6 * quantile(r.solve_seconds, 0.9);
  double batch_reward = 0.0;
  int batch_steps = 0;
  for (const auto& e : episodes) {
    batch_reward += e.total_reward;
    batch_steps += e.steps;
  }
  const double problems_per_second = batch_steps / batch_seconds;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!a.json.empty()) {
    nlohmann::json j;
    j["command"] = command_line;
    j["version"] = LOOKAHEAD_VERSION;
    j["env"] = "Pendulum-v1";
    j["solver"] = solver_name;
    j["model"] = a.model;
    j["horizon"] = a.horizon;
    if (a.iterations > 0) {
      j["lqr_iter"] = a.iterations;
    } else {
      j["lqr_iter"] = nullptr;
    }
    j["samples"] = a.samples;
    if (a.eps >= 0) {
      j["eps"] = a.eps;
    } else {
      j["eps"] = nullptr;
    }
    j["seed"] = a.seed;
    j["fill"] = a.fill;
    j["init"] = {x0(0), x0(1)};
    j["steps"] = r.steps;
    j["total_reward"] = r.total_reward;
    j["step_time_us_median"] = median_us;
    j["step_time_us_p90"] = p90_us;
    j["swing_up_step"] = up_step;
    j["held_upright"] = held;
    j["final_angle"] = final_angle;
    j["final_state"] = {r.states.back()(0), r.states.back()(1)};
    j["iterations_mean"] = mean_iter;
    j["iterations_max"] = max_iter;
    j["unconverged_ticks"] = r.unconverged;
    j["solver_failures"] = r.solver_failures;
    j["batch"] = a.batch;
    j["threads"] = a.threads;
    j["batch_total_reward_mean"] = batch_reward / a.batch;
    j["problems_per_second"] = problems_per_second;
    j["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()}};
    j["wall_seconds"] = wall;
    write_output(a.json, j.dump(2) + "\n");
  }
  if (!a.quiet) {
    std::ostringstream os;
    os.precision(6);
    os << "mpc " << solver_name << " T=" << a.horizon << " (model " << a.model << "): total reward "
       << r.total_reward << " over " << r.steps << " steps\n"
       << "  solve time per step  median " << median_us << " us, p90 " << p90_us << " us\n"
       << "  iterations per step  mean " << mean_iter << ", max " << max_iter << "; "
       << r.unconverged << " of " << r.steps << " ticks unconverged, " << r.solver_failures
       << " solver failures\n"
       << "  swing-up             "
       << (up_step >= 0 ? "upright (|angle| < 0.1) from step " + std::to_string(up_step)
                        : std::string("not upright at the end"))
       << (held ? ", held for the last 50 steps" : "") << "\n";
    if (a.batch > 1)
      os << "  batch                " << a.batch << " episodes on " << a.threads
         << " threads: mean total reward " << batch_reward / a.batch << ", " << problems_per_second
         << " problems/s\n";
    if (!a.out.empty()) os << "  trajectory           " << a.out << "\n";
    if (!a.json.empty()) os << "  summary              " << a.json << "\n";
    std::cout << os.str();
  }
  return 0;
}

}  // namespace
Runner add_mpc_command(CLI::App& app, const std::string& command_line) {
  auto args = std::make_shared<MpcArgs>();
  auto* cmd = app.add_subcommand(
      "mpc",
      "Receding-horizon control of Pendulum-v1 (swing-up from hanging down by default) with the "
      "homework's cost (theta^2 + 0.1 thetadot^2 + 0.001 u^2, torque in [-2, 2]); each tick "
      "solves from the current state, warm-started by the shifted previous plan.");
  cmd->add_option("--solver", args->solver,
                  "Trajectory solver: ilqr (default), cem, mppi, random, nlopt:<ALGORITHM> (e.g. "
                  "nlopt:LD_LBFGS, nlopt:LN_BOBYQA, nlopt:GN_CRS2_LM)");
  cmd->add_option("--algorithm", args->algorithm, "NLopt algorithm for plain --solver nlopt");
  cmd->add_option("--horizon", args->horizon, "Planning horizon T in steps (default 10)");
  cmd->add_option("--iterations,--lqr-iter", args->iterations,
                  "Per-tick budget: iLQR iterations (lqr_iter), CEM/MPPI iterations or NLopt "
                  "evaluations (default: the solver's)");
  cmd->add_option("--samples", args->samples, "Samples per iteration for cem, mppi, random");
  cmd->add_option("--eps", args->eps,
                  "ilqr: converged when the control step is below eps (default 1e-6; the "
                  "homework's mpc.pytorch setting is 1e-2)");
  cmd->add_option("--seed", args->seed, "Seed of the sampling planners (default 0)");
  cmd->add_option("--threads", args->threads,
                  "Threads: across the batch when --batch > 1, else inside the sampling planners "
                  "(default 1)");
  cmd->add_option("--steps", args->steps, "Closed-loop steps (default 200, Pendulum-v1's limit)");
  cmd->add_option("--init", args->init,
                  "Start state theta,thetadot (default 3.141592653589793,0: hanging down)");
  cmd->add_option("--out,--csv", args->out,
                  "Write the closed-loop trajectory CSV here (episode 0 of a batch)");
  cmd->add_option("--model", args->model,
                  "Model inside the controller: true (the Gym step, default) or cvode (the "
                  "continuous pendulum integrated by CVODE: no speed clip, exact integration)");
  cmd->add_option("--fill", args->fill,
                  "Warm start: the shifted plan's last control repeats the previous one (repeat, "
                  "default) or is zero (zero, as the homework)");
  cmd->add_option("--batch", args->batch,
                  "Closed-loop episodes run in parallel (N_BATCH); episode 0 starts at --init, "
                  "episode i at reset(seed + i)");
  cmd->add_option("--json", args->json, "Write a JSON summary (timings, settings) here");
  cmd->add_flag("--quiet", args->quiet, "Do not print the summary");
  return [args, command_line] { return run_mpc(*args, command_line); };
}

}  // namespace lookahead::cli
