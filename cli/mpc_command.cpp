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
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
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
  std::uint64_t seed = 0;
  int threads = 1;
  int steps = 200;
  std::string init = "3.141592653589793,0";
  std::string out;
  std::string json;
  bool quiet = false;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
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
  spec.seed = a.seed;
  spec.threads = a.threads;
  const Vec x0 = parse_vector(a.init, "--init");

  auto env_inner = std::make_unique<PendulumEnv>();
  const PendulumParams params = env_inner->params();
  TimeLimit env(std::move(env_inner), a.steps);
  env.reset(a.seed);
  env.set_state(x0);
  ShootingProblem problem(std::make_shared<GymPendulumDynamics>(params),
                          std::make_shared<QuadraticCost>(pendulum_swingup_cost()), nullptr,
                          a.horizon, Vec::Constant(1, -params.max_torque),
                          Vec::Constant(1, params.max_torque));
  MpcController controller(std::move(problem), make_solver(spec));
  const ClosedLoopResult r = run_closed_loop(env, controller, a.steps);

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

  double total_solve = 0.0, max_solve = 0.0, mean_iter = 0.0;
  int max_iter = 0;
  for (int k = 0; k < r.steps; ++k) {
    total_solve += r.solve_seconds[k];
    max_solve = std::max(max_solve, r.solve_seconds[k]);
    mean_iter += r.iterations[k];
    max_iter = std::max(max_iter, r.iterations[k]);
  }
  mean_iter /= r.steps;
  double late_angle = 0.0;
  for (int k = std::max(0, r.steps - 20); k <= r.steps; ++k)
    late_angle = std::max(late_angle, std::abs(angle_normalize(r.states[k](0))));
  const double median_ms = 1e3 * median(r.solve_seconds);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!a.json.empty()) {
    nlohmann::json j;
    j["command"] = command_line;
    j["version"] = LOOKAHEAD_VERSION;
    j["env"] = "Pendulum-v1";
    j["solver"] = controller.solver().name();
    j["horizon"] = a.horizon;
    j["iterations_option"] = a.iterations;
    j["samples_option"] = a.samples;
    j["seed"] = a.seed;
    j["init"] = {x0(0), x0(1)};
    j["steps"] = r.steps;
    j["total_reward"] = r.total_reward;
    j["final_state"] = {r.states.back()(0), r.states.back()(1)};
    j["max_abs_angle_last_20_steps"] = late_angle;
    j["solve_seconds"] = {{"median", median(r.solve_seconds)},
                          {"mean", total_solve / r.steps},
                          {"max", max_solve},
                          {"total", total_solve}};
    j["iterations"] = {{"mean", mean_iter}, {"max", max_iter}};
    j["unconverged_ticks"] = r.unconverged;
    j["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()}};
    j["wall_seconds"] = wall;
    write_output(a.json, j.dump(2) + "\n");
  }
  if (!a.quiet) {
    std::ostringstream os;
    os.precision(6);
    os << "mpc " << controller.solver().name() << " T=" << a.horizon << ": total reward "
       << r.total_reward << " over " << r.steps << " steps\n"
       << "  solve time per step  median " << median_ms << " ms, max " << 1e3 * max_solve << " ms\n"
       << "  iterations per step  mean " << mean_iter << ", max " << max_iter << "; "
       << r.unconverged << " of " << r.steps << " ticks unconverged\n"
       << "  largest |angle| over the last 20 steps " << late_angle << " rad\n";
    if (!a.out.empty()) os << "  trajectory " << a.out << "\n";
    if (!a.json.empty()) os << "  summary    " << a.json << "\n";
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
  cmd->add_option("--solver", args->solver, "Trajectory solver")
      ->check(CLI::IsMember(solver_names()));
  cmd->add_option("--algorithm", args->algorithm,
                  "NLopt algorithm for --solver nlopt, e.g. LD_LBFGS, LN_BOBYQA, GN_CRS2_LM");
  cmd->add_option("--horizon", args->horizon, "Planning horizon T in steps (default 10)");
  cmd->add_option("--iterations,--lqr-iter", args->iterations,
                  "Per-tick budget: iLQR iterations (lqr_iter), CEM/MPPI iterations or NLopt "
                  "evaluations (default: the solver's)");
  cmd->add_option("--samples", args->samples, "Samples per iteration for cem, mppi, random");
  cmd->add_option("--seed", args->seed, "Seed of the sampling planners (default 0)");
  cmd->add_option("--threads", args->threads, "Threads for the sampling planners (default 1)");
  cmd->add_option("--steps", args->steps, "Closed-loop steps (default 200, Pendulum-v1's limit)");
  cmd->add_option("--init", args->init,
                  "Start state theta,thetadot (default 3.141592653589793,0: hanging down)");
  cmd->add_option("--out", args->out, "Write the closed-loop trajectory CSV here");
  cmd->add_option("--json", args->json, "Write a JSON summary (timings, settings) here");
  cmd->add_flag("--quiet", args->quiet, "Do not print the summary");
  return [args, command_line] { return run_mpc(*args, command_line); };
}

}  // namespace lookahead::cli
