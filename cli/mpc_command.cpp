// `lookahead mpc`: receding-horizon control of Pendulum-v1 from a start state
// with any trajectory solver; writes the closed-loop trajectory as CSV and a
// JSON summary with the per-tick solve times.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/mpc/terminal_value.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"

namespace lookahead::cli {

namespace {

struct MpcArgs {
  std::string solver = "ilqr";
  std::string algorithm = "LD_LBFGS";
  int horizon = 10;
  std::optional<int> iterations;
  std::optional<int> samples;
  std::optional<double> eps;
  std::uint64_t seed = 0;
  int threads = 1;
  int steps = 200;
  std::string init = "3.141592653589793,0";
  std::string out;
  std::string json;
  std::string model = "true";
  std::string plant = "gym";
  std::string terminal_value;
  std::string fill = "repeat";
  int switch_restarts = 0;
  int cold_start_iter = 0;
  int batch = 1;
  double max_memory_gib = 4.0;
  bool quiet = false;
};

// What the run holds at once, roughly and on the high side (measured: CEM
// ~47 bytes per sample and step, single-shooting Ceres ~130 bytes per
// horizon^2, ~120 bytes per recorded step of an episode): every solver that
// works at the same time, plus every episode's record.
void check_mpc_memory(const MpcArgs& a) {
  const bool sampling = a.solver == "cem" || a.solver == "mppi" || a.solver == "random";
  const double h = a.horizon;
  const int workers = a.batch > 1 ? std::min(a.batch, a.threads) : 1;
  std::ostringstream what;
  double per_solver = 4096.0 * h;
  if (sampling) {
    const int samples = a.samples.value_or(1000);
    per_solver = 64.0 * samples * h;
    what << "--samples " << samples << " x --horizon " << a.horizon;
  } else if (a.solver == "ceres") {
    per_solver = 160.0 * h * h;
    what << "--solver ceres (dense) at --horizon " << a.horizon;
  } else {
    what << "--horizon " << a.horizon;
  }
  if (workers > 1) what << " on " << workers << " parallel episodes";
  what << ", with --batch " << a.batch << " x --steps " << a.steps << " recorded";
  check_memory(workers * per_solver + 160.0 * a.batch * a.steps, a.max_memory_gib,
               "mpc: " + what.str(), "--max-memory");
}

int run_mpc(const MpcArgs& a, const std::string& command_line) {
  // Every output target is checked before any work.
  OutputSet outputs;
  const auto csv_out = add_optional_output(outputs, "--csv", a.out);
  const auto json_out = add_optional_output(outputs, "--json", a.json);
  const PendulumModel model = parse_pendulum_model(a.model, "--model");
  if (a.fill != "repeat" && a.fill != "zero")
    throw make_error("--fill: '", a.fill, "' is not one of repeat, zero");
  check_mpc_memory(a);
  PendulumMpcConfig c;
  if (a.cold_start_iter > 0 && a.solver != "ilqr")
    throw make_error("--cold-start-iter ", a.cold_start_iter, ": only with --solver ilqr (",
                     a.solver, " has no iteration cap to raise)");
  c.solver.name = a.solver;
  c.solver.algorithm = a.algorithm;
  c.solver.iterations = a.iterations;
  c.solver.samples = a.samples;
  c.solver.eps = a.eps;
  c.solver.seed = a.seed;
  c.horizon = a.horizon;
  c.steps = a.steps;
  c.init = parse_vector(a.init, "--init");
  if (c.init.size() != 2)
    throw make_error("--init: '", a.init, "' has ", c.init.size(),
                     " entries, expected 2 (theta, thetadot)");
  c.model = model;
  c.plant = parse_pendulum_plant(a.plant, "--plant");
  if (!a.terminal_value.empty())
    c.terminal_value = std::make_shared<PeriodicValueFunction>(
        PeriodicValueFunction::load(a.terminal_value, pendulum_dynamics_tag()));
  c.fill = a.fill == "zero" ? ShiftFill::Zero : ShiftFill::RepeatLast;
  c.switch_restarts = a.switch_restarts;
  c.cold_start_iterations = a.cold_start_iter;
  c.batch = a.batch;
  c.threads = a.threads;
  c.seed = a.seed;
  const PendulumMpcRun run = run_pendulum_mpc(c);
  const ClosedLoopResult& r = run.episodes.front();
  const EpisodeMetrics& m = run.metrics;

  if (csv_out != kNoOutput) {
    CsvTable table;
    table.header = {"step",   "theta",         "thetadot",   "action",
                    "reward", "solve_seconds", "iterations", "converged"};
    table.rows.push_back({0, r.states[0](0), r.states[0](1), std::nan(""), std::nan(""),
                          std::nan(""), std::nan(""), std::nan("")});
    for (int k = 0; k < r.steps; ++k)
      table.rows.push_back({double(k + 1), r.states[k + 1](0), r.states[k + 1](1), r.actions[k](0),
                            r.rewards[k], r.solve_seconds[k], double(r.iterations[k]),
                            r.statuses[k] == SolveStatus::Converged ? 1.0 : 0.0});
    outputs.set(csv_out, to_csv(table));
  }
  if (json_out != kNoOutput) {
    nlohmann::json j;
    j["command"] = command_line;
    j["version"] = LOOKAHEAD_VERSION;
    j["env"] = "Pendulum-v1";
    j["solver"] = run.solver_name;
    // The model as the flag named it: "learned" stays "learned", not its
    // canonical "learned-features".
    j["model"] = a.model;
    j["plant"] = to_string(c.plant);
    j["terminal_value"] =
        a.terminal_value.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.terminal_value);
    if (is_learned(c.model)) {
      j["learned_model"] = {{"samples", run.model.samples},
                            {"fit_cost", run.model.fit_cost},
                            {"converged", run.model.converged},
                            {"one_step_rmse", run.model.one_step_rmse},
                            {"multi_step_rmse_20", run.model.multi_step_rmse}};
      if (c.model == PendulumModel::LearnedParams) {
        j["learned_model"]["g"] = run.model.g;
        j["learned_model"]["l"] = run.model.l;
      }
    }
    j["horizon"] = a.horizon;
    // null: the solver's own default was used.
    j["lqr_iter"] = a.iterations ? nlohmann::json(*a.iterations) : nlohmann::json(nullptr);
    j["eps"] = a.eps ? nlohmann::json(*a.eps) : nlohmann::json(nullptr);
    j["samples"] = a.samples ? nlohmann::json(*a.samples) : nlohmann::json(nullptr);
    j["seed"] = a.seed;
    j["fill"] = a.fill;
    j["switch_restarts"] = a.switch_restarts;
    j["cold_start_iter"] = a.cold_start_iter;
    j["init"] = {c.init(0), c.init(1)};
    j["steps"] = m.steps;
    j["total_reward"] = m.total_reward;
    j["step_time_us_median"] = m.step_us_median;
    j["step_time_us_p90"] = m.step_us_p90;
    j["swing_up_step"] = m.swing_up_step;
    j["held_upright"] = m.held_upright;
    j["final_angle"] = m.final_angle;
    j["final_state"] = {r.states.back()(0), r.states.back()(1)};
    j["iterations_mean"] = m.iterations_mean;
    j["iterations_max"] = m.iterations_max;
    j["unconverged_ticks"] = m.unconverged;
    j["solver_failures"] = m.solver_failures;
    j["batch"] = a.batch;
    j["threads"] = a.threads;
    j["batch_total_reward_mean"] = run.batch_reward_mean;
    j["problems_per_second"] = run.problems_per_second;
    j["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()}};
    j["wall_seconds"] = run.wall_seconds;
    outputs.set(json_out, json_text(j));
  }
  outputs.commit();
  if (!a.quiet) {
    std::ostringstream os;
    os.precision(6);
    os << "mpc " << run.solver_name << " T=" << a.horizon << " (model " << a.model << ", plant "
       << to_string(c.plant) << "): total reward " << m.total_reward << " over " << m.steps
       << " steps\n"
       << "  solve time per step  median " << m.step_us_median << " us, p90 " << m.step_us_p90
       << " us\n"
       << "  iterations per step  mean " << m.iterations_mean << ", max " << m.iterations_max
       << "; " << m.unconverged << " of " << m.steps << " ticks unconverged, " << m.solver_failures
       << " solver failures\n"
       << "  swing-up             "
       << (m.swing_up_step >= 0
               ? "upright (|angle| < 0.1) from step " + std::to_string(m.swing_up_step)
               : std::string("not upright at the end"))
       << (m.held_upright ? ", held for the last 50 steps" : "") << "\n";
    if (is_learned(c.model)) {
      os << "  learned model        " << run.model.samples << " transitions, one-step RMSE "
         << run.model.one_step_rmse << ", 20-step RMSE " << run.model.multi_step_rmse;
      if (c.model == PendulumModel::LearnedParams)
        os << "; g = " << run.model.g << ", l = " << run.model.l;
      os << "\n";
    }
    if (a.batch > 1)
      os << "  batch                " << a.batch << " episodes on " << a.threads
         << " threads: mean total reward " << run.batch_reward_mean << ", "
         << run.problems_per_second << " problems/s\n";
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
                  "Trajectory solver: ilqr (default), ceres (single shooting), ceres-ms (multiple "
                  "shooting), cem, mppi, random, nlopt:<ALGORITHM> (e.g. "
                  "nlopt:LD_LBFGS, nlopt:LN_BOBYQA, nlopt:GN_CRS2_LM)")
      ->check(refuse_empty);
  cmd->add_option("--algorithm", args->algorithm, "NLopt algorithm for plain --solver nlopt")
      ->check(refuse_empty);
  add_number(cmd, "--horizon", args->horizon, "Planning horizon T in steps (default 10)", 1, 10000);
  add_number(cmd, "--iterations,--lqr-iter", args->iterations,
             "Per-tick budget: iLQR iterations (lqr_iter), CEM/MPPI iterations or NLopt "
             "evaluations (default: the solver's)",
             1, 1000000);
  add_number(cmd, "--samples", args->samples,
             "Samples per iteration for cem, mppi, random (default: the solver's, 500 or 1000)", 1,
             1000000);
  add_number(cmd, "--eps", args->eps,
             "ilqr: converged when the control step is below eps (default 1e-6; the "
             "homework's mpc.pytorch setting is 1e-2)",
             0.0, 10.0);
  add_number(cmd, "--seed", args->seed, "Seed of the sampling planners (default 0)",
             std::uint64_t{0}, kMaxFlagSeed);
  add_number(cmd, "--threads", args->threads,
             "Threads: across the batch when --batch > 1, else inside the sampling planners "
             "(default 1)",
             1, 256);
  add_number(cmd, "--steps", args->steps, "Closed-loop steps (default 200, Pendulum-v1's limit)", 1,
             1000000);
  cmd->add_option("--init", args->init,
                  "Start state theta,thetadot (default 3.141592653589793,0: hanging down)")
      ->check(refuse_empty);
  cmd->add_option("--out,--csv", args->out,
                  "Write the closed-loop trajectory CSV here (episode 0 of a batch)")
      ->check(refuse_empty);
  cmd->add_option("--model", args->model,
                  "Model inside the controller: true (the Gym step, default), cvode (the "
                  "continuous pendulum integrated by CVODE: no speed clip, exact integration), "
                  "learned-params (the Gym step with g and l fitted by Ceres to 2000 random-torque "
                  "transitions of the plant) or learned / learned-features (a quadratic feature "
                  "model fitted to the same data)")
      ->check(refuse_empty);
  cmd->add_option("--plant", args->plant,
                  "The plant: gym (Pendulum-v1, default) or cvode (its continuous-time ODE "
                  "integrated by CVODE, same reward and torque box, no speed clip)")
      ->check(CLI::IsMember({"gym", "cvode"}))
      ->check(refuse_empty);
  cmd->add_option("--terminal-value", args->terminal_value,
                  "Value file from `lookahead value-fit`: its V becomes the terminal cost of every "
                  "tick's problem")
      ->check(refuse_empty);
  cmd->add_option("--fill", args->fill,
                  "Warm start: the shifted plan's last control repeats the previous one (repeat, "
                  "default) or is zero (zero, as the homework)")
      ->check(refuse_empty);
  add_number(cmd, "--switch-restarts", args->switch_restarts,
             "Each tick, also solve from the cheapest of 2R one-switch bang-bang plans and "
             "keep the better plan (escapes plans stuck on a torque limit; default 0 = off)",
             0, 1000);
  add_number(cmd, "--cold-start-iter", args->cold_start_iter,
             "Iteration cap of the first tick (no plan to shift yet); later ticks use "
             "--lqr-iter (default 0 = --lqr-iter throughout; solvers with a cap: ilqr)",
             0, 100000);
  add_number(cmd, "--batch", args->batch,
             "Closed-loop episodes run in parallel (N_BATCH); episode 0 starts at --init, "
             "episode i at reset(seed + i)",
             1, 100000);
  add_number(cmd, "--max-memory", args->max_memory_gib,
             "GiB the run may hold by its pre-flight estimate (solvers at work x their "
             "samples and horizon, plus every episode's record); a larger run is refused "
             "before it starts (default 4)",
             0.001, 1024.0);
  cmd->add_option("--json", args->json, "Write a JSON summary (timings, settings) here")
      ->check(refuse_empty);
  cmd->add_flag("--quiet", args->quiet, "Do not print the summary");
  return [args, command_line] { return run_mpc(*args, command_line); };
}

}  // namespace lookahead::cli
