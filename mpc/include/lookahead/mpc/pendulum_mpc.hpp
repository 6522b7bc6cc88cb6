#pragma once
/// \file
/// The homework's MPC task as one call: Pendulum-v1 as the plant, the
/// homework's cost and torque box, any solver by name, a model inside the
/// controller (the Gym step or the CVODE pendulum), closed-loop episodes
/// (one, or a parallel batch) and the metrics every experiment reports.

#include <cstdint>
#include <string>
#include <vector>

#include <lookahead/mpc/batch.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/solvers/solver_registry.hpp>

namespace lookahead {

struct PendulumMpcConfig {
  SolverSpec solver;
  int horizon = 10;
  int steps = 200;  ///< closed-loop steps (the plant's time limit is set to this)
  Vec init = Vec{{3.14159265358979323846, 0.0}};  ///< episode 0's start (hanging down)
  /// "true": the Gym step; "cvode": Gymnasium's continuous pendulum
  /// integrated by CVODE (no speed clip, exact integration: a model mismatch).
  std::string model = "true";
  ShiftFill fill = ShiftFill::RepeatLast;
  /// Episodes run in parallel; episode i > 0 starts at PendulumEnv::reset(seed + i).
  int batch = 1;
  int threads = 1;  ///< across the batch when batch > 1, else given to the solver
  std::uint64_t seed = 0;
  /// Throws Error naming the field.
  void validate() const;
};

/// What the experiments and the CLI report about one closed-loop episode.
struct EpisodeMetrics {
  double total_reward = 0.0;
  int steps = 0;
  double step_us_median = 0.0;  ///< solve time per control step
  double step_us_p90 = 0.0;
  double step_us_mean = 0.0;
  /// First step from which |angle| < 0.1 holds to the end; -1 if never.
  int swing_up_step = -1;
  bool held_upright = false;  ///< |angle| < 0.1 over the last 50 steps
  double final_angle = 0.0;   ///< wrapped to [-pi, pi)
  double iterations_mean = 0.0;
  int iterations_max = 0;
  int unconverged = 0;
  int solver_failures = 0;
};

EpisodeMetrics episode_metrics(const ClosedLoopResult& r);

struct PendulumMpcRun {
  std::string solver_name;
  std::vector<ClosedLoopResult> episodes;
  EpisodeMetrics metrics;  ///< of episode 0
  double batch_reward_mean = 0.0;
  double problems_per_second = 0.0;  ///< control steps of the whole batch per wall second
  double wall_seconds = 0.0;
};

PendulumMpcRun run_pendulum_mpc(const PendulumMpcConfig& config);

/// Quantile q in [0, 1] by linear interpolation between order statistics.
double quantile(std::vector<double> values, double q);

}  // namespace lookahead
