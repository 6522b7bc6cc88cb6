#pragma once
/// \file
/// The MPC task's experiments, each answering one of the homework's
/// questions with a table of measured numbers (the CLI writes them as CSV and
/// plots them). Every run goes through run_pendulum_mpc, the same path as
/// `lookahead mpc`.

#include <functional>
#include <string>
#include <vector>

#include <lookahead/dynamics/csv.hpp>

namespace lookahead {

struct MpcExperimentSettings {
  bool quick = false;  ///< fewer points, for smoke tests and the quick report
  int threads = 1;     ///< threads for the batch experiment's largest setting
  /// Called after each run with (done, total); may be empty.
  std::function<void(int, int)> progress;
};

struct MpcExperiment {
  std::string name;      ///< e.g. "mpc-lqr-iter"
  std::string question;  ///< the homework question it answers
  CsvTable table;
};

/// Names accepted by run_mpc_experiment.
std::vector<std::string> mpc_experiment_names();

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
/// Throws Error for an unknown name (listing the valid ones).
MpcExperiment run_mpc_experiment(const std::string& name, const MpcExperimentSettings& settings);

}  // namespace lookahead
