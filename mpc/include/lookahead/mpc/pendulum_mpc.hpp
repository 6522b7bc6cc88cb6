#pragma once
/// \file
/// Pendulum-v1 swing-up MPC as one call: Pendulum-v1 as the plant, the
/// swing-up cost (Q = diag(1, 0.1), R = 0.001) and torque box [-2, 2], any
/// solver by name, a model inside the controller (the Gym step or the CVODE
/// pendulum), closed-loop episodes (one, or a parallel batch) and the
/// metrics of each episode (reward, solve time per step, swing-up).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/mpc/batch.hpp>
#include <lookahead/mpc/mpc_controller.hpp>
#include <lookahead/solvers/solver_registry.hpp>

namespace lookahead {

/// The model inside the controller.
enum class PendulumModel {
  /// "true": the Gym step itself (on the Gym plant, the plant's own model).
  GymStep,
  /// "cvode": Gymnasium's continuous pendulum integrated by CVODE (no speed
  /// clip, exact integration: a model mismatch).
  Cvode,
  /// "learned-params": the Gym step with g and l fitted to random-torque data
  /// from the plant.
  LearnedParams,
  /// "learned-features": the feature model fitted to that data (learned_model.hpp).
  LearnedFeatures,
};
/// "true", "cvode", "learned-params" or "learned-features".
std::string to_string(PendulumModel model);
/// The names of to_string, and "learned" for LearnedFeatures; otherwise
/// throws Error "<field>: '<text>' is not one of true, cvode, learned,
/// learned-params, learned-features".
PendulumModel parse_pendulum_model(const std::string& text, const std::string& field);
/// LearnedParams and LearnedFeatures: fitted to data collected on the plant.
bool is_learned(PendulumModel model);

/// The plant the closed loop runs on.
enum class PendulumPlant {
  /// "gym": Pendulum-v1.
  Gym,
  /// "cvode": its continuous-time ODE integrated by CVODE, with the same
  /// reward and torque box, no speed clip.
  Cvode,
};
/// "gym" or "cvode".
std::string to_string(PendulumPlant plant);
/// The names of to_string; otherwise throws Error "<field>: '<text>' is not
/// one of gym, cvode".
PendulumPlant parse_pendulum_plant(const std::string& text, const std::string& field);

struct PendulumMpcConfig {
  SolverSpec solver;
  int horizon = 10;
  int steps = 200;  ///< closed-loop steps (the plant's time limit is set to this)
  Vec init = Vec{{3.14159265358979323846, 0.0}};  ///< episode 0's start (hanging down)
  PendulumModel model = PendulumModel::GymStep;   ///< inside the controller
  PendulumPlant plant = PendulumPlant::Gym;       ///< what the closed loop acts on
  /// Terminal cost of the controller's problem (e.g. a fitted
  /// PeriodicValueFunction); null = none (the plain swing-up problem).
  std::shared_ptr<const TerminalCost> terminal_value;
  int learn_episodes = 10;  ///< random-torque episodes collected for a learned model
  int learn_steps = 200;    ///< steps per such episode
  /// Std of Gaussian noise added to the recorded states the model is fitted
  /// to (the plant itself stays exact); 0 = clean data.
  double learn_noise = 0.0;
  ShiftFill fill = ShiftFill::RepeatLast;
  /// MpcOptions::switch_restarts: bang-bang restarts per tick (0 = off).
  int switch_restarts = 0;
  /// MpcOptions::cold_start_iterations: the first tick's iteration cap
  /// (0 = solver.iterations like every tick).
  int cold_start_iterations = 0;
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

/// How a learned model was fitted and how well it predicts held-out data.
struct ModelReport {
  int samples = 0;        ///< transitions used by the fit
  double fit_cost = 0.0;  ///< 1/2 |r|^2 at the fit
  bool converged = false;
  double one_step_rmse = 0.0;    ///< on held-out transitions
  double multi_step_rmse = 0.0;  ///< after 20 open-loop steps
  double g = 0.0, l = 0.0;       ///< learned-params only
};

struct PendulumMpcRun {
  std::string solver_name;
  ModelReport model;  ///< filled for the learned models
  std::vector<ClosedLoopResult> episodes;
  EpisodeMetrics metrics;  ///< of episode 0
  double batch_reward_mean = 0.0;
  double problems_per_second = 0.0;  ///< control steps of the whole batch per wall second
  double wall_seconds = 0.0;
};

PendulumMpcRun run_pendulum_mpc(const PendulumMpcConfig& config);

/// The controller's problem for `config` (validated): its model — the Gym
/// step, the CVODE pendulum, or one fitted to random-torque data of the plant
/// (then described in `report` when given) — the swing-up cost, the terminal
/// value and the torque box, over `config.horizon` steps.
ShootingProblem pendulum_mpc_problem(const PendulumMpcConfig& config,
                                     ModelReport* report = nullptr);
/// A fresh plant of `config`: Pendulum-v1 or the CVODE pendulum, without a
/// time limit.
std::unique_ptr<Environment> make_pendulum_plant(const PendulumMpcConfig& config);

/// The best open-loop cost of the `steps`-step swing-up from `init` that
/// this library finds: closed loops at horizons 50, 55, 60 and 65 (which
/// start near the optimum's basin), each polished by BoxIlqr on the whole
/// problem; the minimum. For (pi, 0) and 200 steps it is 295.30, the value
/// multi-start search, bang-bang enumeration and grid DP agree on.
double reference_swingup_cost(const Vec& init, int steps);
/// The trajectory behind reference_swingup_cost (the best of the polished solves).
SolveResult best_swingup_trajectory(const Vec& init, int steps);

}  // namespace lookahead
