#pragma once
/// \file
/// Sampling trajectory planners that need no model derivatives: random
/// shooting, the cross-entropy method (CEM) and model predictive path
/// integral control (MPPI, Williams et al.). They only call
/// ShootingProblem::rollout, never a Jacobian, so they work with any
/// DiscreteDynamics, including learned or non-smooth ones.
///
/// Common behaviour:
/// * Randomness comes from lookahead::Rng seeded with the options' `seed` at
///   construction; the generator advances across solves, so two solvers built
///   with the same options and called with the same sequence of problems give
///   bit-identical results. Gaussian draws are Rng::normal (the polar method;
///   std::normal_distribution is implementation-defined).
/// * Samples are evaluated in batches: all noise of an iteration is drawn
///   first, sequentially, then the rollouts run in `threads` std::threads over
///   contiguous chunks. The result does not depend on `threads`.
/// * A rollout that throws lookahead::Error (wrong input to a model, an
///   integrator failure) or returns a non-finite cost counts as cost +inf.
///   An iteration in which every sample is +inf ends the solve with
///   SolveStatus::NumericalFailure; the result then holds the answer so far
///   (CEM's best sample, MPPI's nominal) simulated again, with NaN states and
///   cost +inf where that rollout fails too.
/// * There is no convergence test: a solve returns SolveStatus::MaxIterations
///   ("sampling planner: fixed budget of N iterations") unless the optional
///   `cost_tolerance` early stop triggers, which returns Converged.
/// * A bound entry that is infinite makes that control dimension unbounded:
///   where a box width is needed for a default spread, 1 is used instead.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead {

/// Options of RandomShooting.
struct RandomShootingOptions {
  /// Random control sequences drawn per solve (the warm start is one more).
  int samples = 1000;
  /// Seed of the solver's Rng.
  std::uint64_t seed = 0;
  /// A control dimension with finite bounds is drawn uniformly in the box;
  /// one with an infinite bound is drawn from N(nominal, sigma_unbounded^2)
  /// and clipped, where nominal is the warm start (else zero clamped).
  double sigma_unbounded = 1.0;
  /// Threads that evaluate the rollouts.
  int threads = 1;
  /// Throws Error naming the first invalid field and its value.
  void validate() const;
};

/// Draws `samples` control sequences, adds the warm start's sequence as one
/// more candidate, and returns the best. One iteration.
class RandomShooting final : public TrajectorySolver {
 public:
  /// Throws Error when the options are invalid.
  explicit RandomShooting(RandomShootingOptions options = {});
  std::string name() const override { return "random_shooting"; }
  SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                    const Trajectory* warm_start) override;
  const RandomShootingOptions& options() const { return options_; }

 private:
  RandomShootingOptions options_;
  Rng rng_;
  std::vector<std::vector<Vec>> candidates_;
  std::vector<double> costs_;
  std::vector<Trajectory> scratch_;
};

/// Options of Cem.
struct CemOptions {
  /// Sampling rounds; each refits the Gaussian to its elites.
  int iterations = 5;
  /// Control sequences drawn per iteration (the current mean is evaluated too).
  int samples = 500;
  /// Fraction of `samples` kept as elites, rounded to nearest, at least one.
  double elite_fraction = 0.1;
  /// alpha in mean = alpha * old + (1 - alpha) * elite mean (same for std).
  /// 0.1 keeps a little memory against one unlucky elite set while still
  /// moving almost all the way each iteration; must be in [0, 1).
  double smoothing = 0.1;
  /// Initial std of every control entry. Unset: half the box width per
  /// dimension, 1 where the dimension is unbounded.
  std::optional<double> init_std;
  /// Floor of the std after each update, so the search never collapses to a point.
  double min_std = 1e-3;
  /// Seed of the solver's Rng.
  std::uint64_t seed = 0;
  /// Threads that evaluate the rollouts.
  int threads = 1;
  /// When > 0: stop with Converged after an iteration (the second or later)
  /// that lowered the best cost found by at most this much. 0 disables.
  double cost_tolerance = 0.0;
  /// Throws Error naming the first invalid field and its value.
  void validate() const;
};

/// Cross-entropy method over the whole control sequence: an independent
/// Gaussian per stage and control dimension, samples clipped into the box,
/// refitted to the elite samples with smoothing. The mean starts at the warm
/// start's controls (else zero clamped). Returns the best sample ever
/// evaluated (the current mean is one candidate in every iteration, and the
/// final mean is evaluated too), which may be better than the final mean.
/// The log's cost is the best elite cost of each iteration.
class Cem final : public TrajectorySolver {
 public:
  /// Throws Error when the options are invalid.
  explicit Cem(CemOptions options = {});
  std::string name() const override { return "cem"; }
  SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                    const Trajectory* warm_start) override;
  const CemOptions& options() const { return options_; }

 private:
  CemOptions options_;
  Rng rng_;
  std::vector<std::vector<Vec>> candidates_;
  std::vector<double> costs_;
  std::vector<Trajectory> scratch_;
};

/// Options of Mppi.
struct MppiOptions {
  /// Perturbed control sequences per iteration.
  int samples = 500;
  /// Temperature of the weights exp(-(S_i - min S) / lambda), in cost units:
  /// small lambda approaches "take the best sample", large lambda averages.
  double lambda = 1.0;
  /// Noise std of every control entry. Unset: 0.5 times the box half-width
  /// per dimension, 1 where the dimension is unbounded.
  std::optional<double> sigma;
  /// Updates of the nominal sequence within one solve (MPC typically uses 1
  /// per tick and relies on warm starting).
  int iterations = 1;
  /// Seed of the solver's Rng.
  std::uint64_t seed = 0;
  /// Threads that evaluate the rollouts.
  int threads = 1;
  /// When > 0: stop with Converged after an iteration (the second or later)
  /// that changed the nominal's cost by at most this much. 0 disables.
  double cost_tolerance = 0.0;
  /// Throws Error naming the first invalid field and its value.
  void validate() const;
};

/// Model predictive path integral control. Each iteration draws eps_i ~
/// N(0, sigma^2) per stage and dimension, evaluates u_i = clamp(mean + eps_i),
/// and moves the nominal by sum_i w_i (u_i - mean) with w_i proportional to
/// exp(-(S_i - min S) / lambda): the perturbation actually applied after
/// clipping, so the nominal stays in the box. The control-cost cross term of
/// the original paper is omitted; the stage cost already prices the controls.
/// Returns the final nominal's rollout and cost (it is evaluated, not
/// estimated); the log's cost is the nominal's cost after each update.
class Mppi final : public TrajectorySolver {
 public:
  /// Throws Error when the options are invalid.
  explicit Mppi(MppiOptions options = {});
  std::string name() const override { return "mppi"; }
  SolveResult solve(const ShootingProblem& problem, const Vec& x0,
                    const Trajectory* warm_start) override;
  const MppiOptions& options() const { return options_; }

 private:
  MppiOptions options_;
  Rng rng_;
  std::vector<std::vector<Vec>> candidates_;
  std::vector<double> costs_;
  std::vector<Trajectory> scratch_;
};

}  // namespace lookahead
