#pragma once
/// \file
/// The MPC task's experiments, each answering one of the homework's
/// questions with tables of measured numbers and findings drawn from them
/// (the CLI writes the tables as CSV and plots them; `lookahead report`
/// quotes the findings). Every run goes through run_pendulum_mpc, the same
/// path as `lookahead mpc`.

#include <string>
#include <vector>

#include <lookahead/dynamics/experiment.hpp>

namespace lookahead {

/// Names accepted by run_mpc_experiment.
std::vector<std::string> mpc_experiment_names();

/// The settings each experiment lets a config override (ExperimentSettings::params).
std::vector<ExperimentParam> mpc_experiment_params(const std::string& name);

/// mpc-lqr-iter: iterations per tick K (T = 10, eps = 1e-6 so K binds) against
///   total reward, solve time per step and the iterations actually used.
/// mpc-horizon: horizon T against reward, time and the gap to the reference
///   optimum (reference_swingup_cost; K = 10).
/// mpc-batch: problems per second against batch size and threads.
/// mpc-init: start states (hanging, the homework's (pi, 1), horizontal, near
///   upright, upright) against reward and swing-up step.
/// mpc-episode: one episode's angle, action and reward at every step.
/// mpc-no-model: solvers that need no derivatives (and a mismatched model)
///   against iLQR with the true model, each with its gap to the optimum.
/// mpc-learned: MPC on a model fitted to random-torque data (physical
///   parameters; quadratic features) for several data sizes and noise levels,
///   against MPC on the true model.
/// mpc-terminal-value: closed-loop cost against horizon with and without a
///   fitted terminal cost-to-go, from (pi, 0) over 200 steps and (pi, 1) over
///   500, next to the reference optima.
/// Throws Error for an unknown name (listing the valid ones) or a bad
/// parameter (validate_params).
ExperimentResult run_mpc_experiment(const std::string& name, const ExperimentSettings& settings);

}  // namespace lookahead
