#include <lookahead/solvers/sampling.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <thread>
#include <utility>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

using Clock = std::chrono::steady_clock;
using Controls = std::vector<Vec>;
constexpr double kInf = std::numeric_limits<double>::infinity();

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void require_count(const char* who, const char* field, int value) {
  if (value < 1) throw make_error(who, ": ", field, " = ", value, " must be >= 1");
}

void require_positive(const char* who, const char* field, double value) {
  if (!(std::isfinite(value) && value > 0.0))
    throw make_error(who, ": ", field, " = ", value, " must be finite and > 0");
}

void require_nonnegative(const char* who, const char* field, double value) {
  if (!(std::isfinite(value) && value >= 0.0))
    throw make_error(who, ": ", field, " = ", value, " must be finite and >= 0");
}

bool finite_box(const ShootingProblem& problem, Eigen::Index d) {
  return problem.bounded() && std::isfinite(problem.u_min()(d)) &&
         std::isfinite(problem.u_max()(d));
}

// `fraction` of the box width per dimension, or `fallback` where a bound is infinite.
Vec box_spread(const ShootingProblem& problem, double fraction, double fallback) {
  Vec s(problem.nu());
  for (Eigen::Index d = 0; d < s.size(); ++d)
    s(d) = finite_box(problem, d) ? fraction * (problem.u_max()(d) - problem.u_min()(d)) : fallback;
  return s;
}

void shape_candidates(std::vector<Controls>& c, std::size_t count, int horizon, int nu) {
  c.resize(count);
  for (Controls& u : c) {
    u.resize(static_cast<std::size_t>(horizon));
    for (Vec& uk : u)
      if (uk.size() != nu) uk.resize(nu);
  }
}

// A sample whose model fails (Error) or whose cost is not finite ranks last.
double safe_rollout(const ShootingProblem& problem, const Vec& x0, const Controls& u,
                    Trajectory& scratch) {
  try {
    const double c = problem.rollout(x0, u, scratch);
    return std::isfinite(c) ? c : kInf;
  } catch (const Error&) {
    return kInf;
  }
}

// Each candidate's cost depends only on its controls, and each thread has its
// own scratch, so the costs are the same for any number of threads.
void evaluate(const ShootingProblem& problem, const Vec& x0,
              const std::vector<Controls>& candidates, std::vector<double>& costs,
              std::vector<Trajectory>& scratch, int threads) {
  const std::size_t n = candidates.size();
  costs.assign(n, kInf);
  if (n == 0) return;
  const std::size_t workers = std::clamp<std::size_t>(static_cast<std::size_t>(threads), 1, n);
  if (scratch.size() < workers) scratch.resize(workers);
  const std::size_t chunk = (n + workers - 1) / workers;
  auto work = [&](std::size_t t) {
    const std::size_t end = std::min(n, (t + 1) * chunk);
    for (std::size_t i = t * chunk; i < end; ++i)
      costs[i] = safe_rollout(problem, x0, candidates[i], scratch[t]);
  };
  if (workers == 1) {
    work(0);
    return;
  }
  std::vector<std::exception_ptr> errors(workers);
  {
    // jthread joins on destruction, also when starting a later thread throws.
    std::vector<std::jthread> pool;
    pool.reserve(workers - 1);
    for (std::size_t t = 1; t < workers; ++t)
      pool.emplace_back([&, t] {
        try {
          work(t);
        } catch (...) {
          errors[t] = std::current_exception();
        }
      });
    try {
      work(0);
    } catch (...) {
      errors[0] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// Indices of the candidates in increasing cost, ties by index (deterministic).
std::vector<std::size_t> ranking(const std::vector<double>& costs) {
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] < costs[b]; });
  return order;
}

std::string budget_message(int iterations) {
  return "sampling planner: fixed budget of " + std::to_string(iterations) +
         (iterations == 1 ? " iteration" : " iterations");
}

// Simulates `u` into the result. When the model fails there, the states are
// NaN and the cost +inf, and the caller reports NumericalFailure.
bool fill_trajectory(const ShootingProblem& problem, const Vec& x0, const Controls& u,
                     SolveResult& result) {
  result.cost = safe_rollout(problem, x0, u, result.trajectory);
  if (std::isfinite(result.cost)) return true;
  result.trajectory.u = u;
  result.trajectory.x.assign(u.size() + 1,
                             Vec::Constant(problem.nx(), std::numeric_limits<double>::quiet_NaN()));
  return false;
}

void set_failure(SolveResult& result, const std::string& what) {
  result.status = SolveStatus::NumericalFailure;
  result.message = "sampling planner: " + what;
}

}  // namespace

// ---- RandomShooting ---------------------------------------------------------

void RandomShootingOptions::validate() const {
  const char* who = "RandomShootingOptions";
  require_count(who, "samples", samples);
  require_positive(who, "sigma_unbounded", sigma_unbounded);
  require_count(who, "threads", threads);
}

RandomShooting::RandomShooting(RandomShootingOptions options)
    : options_(std::move(options)), rng_(options_.seed) {
  options_.validate();
}

SolveResult RandomShooting::solve(const ShootingProblem& problem, const Vec& x0,
                                  const Trajectory* warm_start) {
  const auto start = Clock::now();
  // Misuse is reported before any sampling, so that an Error thrown inside a
  // rollout can only mean the model failed on that sample.
  const Controls nominal = problem.start_controls(x0, warm_start, "RandomShooting::solve");
  const int horizon = problem.horizon(), nu = problem.nu();
  const std::size_t samples = static_cast<std::size_t>(options_.samples);
  shape_candidates(candidates_, samples + (warm_start ? 1 : 0), horizon, nu);

  for (std::size_t i = 0; i < samples; ++i)
    for (int k = 0; k < horizon; ++k) {
      Vec& u = candidates_[i][k];
      for (Eigen::Index d = 0; d < nu; ++d)
        u(d) = finite_box(problem, d) ? rng_.uniform(problem.u_min()(d), problem.u_max()(d))
                                      : nominal[k](d) + options_.sigma_unbounded * rng_.normal();
      u = problem.clamp(u);
    }
  if (warm_start) candidates_[samples] = nominal;
  evaluate(problem, x0, candidates_, costs_, scratch_, options_.threads);

  const auto best =
      static_cast<std::size_t>(std::min_element(costs_.begin(), costs_.end()) - costs_.begin());
  SolveResult result;
  result.iterations = 1;
  if (!fill_trajectory(problem, x0, candidates_[best], result)) {
    set_failure(result, "every sample has a non-finite cost or a failed rollout");
  } else {
    result.status = SolveStatus::MaxIterations;
    result.message = budget_message(1);
  }
  IterationLog log;
  log.iteration = 1;
  log.cost = result.cost;
  log.seconds = seconds_since(start);
  result.log.push_back(log);
  return result;
}

// ---- Cem --------------------------------------------------------------------

void CemOptions::validate() const {
  const char* who = "CemOptions";
  require_count(who, "iterations", iterations);
  require_count(who, "samples", samples);
  if (!(elite_fraction > 0.0 && elite_fraction <= 1.0))
    throw make_error(who, ": elite_fraction = ", elite_fraction, " must be in (0, 1]");
  if (!(smoothing >= 0.0 && smoothing < 1.0))
    throw make_error(who, ": smoothing = ", smoothing, " must be in [0, 1)");
  if (init_std) require_positive(who, "init_std", *init_std);
  require_nonnegative(who, "min_std", min_std);
  require_count(who, "threads", threads);
  require_nonnegative(who, "cost_tolerance", cost_tolerance);
}

Cem::Cem(CemOptions options) : options_(std::move(options)), rng_(options_.seed) {
  options_.validate();
}

SolveResult Cem::solve(const ShootingProblem& problem, const Vec& x0,
                       const Trajectory* warm_start) {
  const auto start = Clock::now();
  Controls mean = problem.start_controls(x0, warm_start, "Cem::solve");
  const int horizon = problem.horizon(), nu = problem.nu();
  const std::size_t samples = static_cast<std::size_t>(options_.samples);
  const std::size_t n_elite = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::lround(options_.elite_fraction * options_.samples)), 1,
      samples);
  const double alpha = options_.smoothing;

  const Vec std0 =
      options_.init_std ? Vec::Constant(nu, *options_.init_std) : box_spread(problem, 0.5, 1.0);
  Controls stdev(static_cast<std::size_t>(horizon), std0);
  // Candidate 0 is the current mean: a good warm start is never lost.
  shape_candidates(candidates_, samples + 1, horizon, nu);

  SolveResult result;
  result.status = SolveStatus::MaxIterations;
  Controls best;
  double best_cost = kInf;
  bool failed = false;
  for (int it = 1; it <= options_.iterations; ++it) {
    candidates_[0] = mean;
    for (std::size_t i = 1; i <= samples; ++i)
      for (int k = 0; k < horizon; ++k) {
        Vec& u = candidates_[i][k];
        for (Eigen::Index d = 0; d < nu; ++d) u(d) = mean[k](d) + stdev[k](d) * rng_.normal();
        u = problem.clamp(u);
      }
    evaluate(problem, x0, candidates_, costs_, scratch_, options_.threads);
    result.iterations = it;

    const std::vector<std::size_t> order = ranking(costs_);
    const auto finite = static_cast<std::size_t>(
        std::count_if(costs_.begin(), costs_.end(), [](double c) { return c < kInf; }));
    if (finite == 0) {
      failed = true;
      break;
    }
    const double previous_best = best_cost;
    if (costs_[order[0]] < best_cost) {
      best_cost = costs_[order[0]];
      best = candidates_[order[0]];
    }

    const std::size_t ne = std::min(n_elite, finite);
    for (int k = 0; k < horizon; ++k) {
      Vec m = Vec::Zero(nu);
      for (std::size_t e = 0; e < ne; ++e) m += candidates_[order[e]][k];
      m /= static_cast<double>(ne);
      Vec var = Vec::Zero(nu);
      for (std::size_t e = 0; e < ne; ++e) var += (candidates_[order[e]][k] - m).cwiseAbs2();
      var /= static_cast<double>(ne);
      mean[k] = problem.clamp(alpha * mean[k] + (1.0 - alpha) * m);
      stdev[k] = (alpha * stdev[k] + (1.0 - alpha) * var.cwiseSqrt()).cwiseMax(options_.min_std);
    }

    IterationLog log;
    log.iteration = it;
    log.cost = costs_[order[0]];
    log.seconds = seconds_since(start);
    result.log.push_back(log);
    if (options_.cost_tolerance > 0.0 && it >= 2 &&
        previous_best - best_cost <= options_.cost_tolerance) {
      result.status = SolveStatus::Converged;
      result.message = "sampling planner: best cost improved by at most cost_tolerance = " +
                       std::to_string(options_.cost_tolerance) + " in iteration " +
                       std::to_string(it);
      break;
    }
  }

  if (!failed) {
    // The last refit mean has not been sampled yet and is often the best point.
    if (scratch_.empty()) scratch_.resize(1);
    const double mean_cost = safe_rollout(problem, x0, mean, scratch_[0]);
    if (mean_cost < best_cost) {
      best_cost = mean_cost;
      best = mean;
    }
  }
  if (best.empty()) best = mean;  // nothing finite: report the mean's failure
  const bool ok = fill_trajectory(problem, x0, best, result);
  if (failed) {
    set_failure(result, "every sample of iteration " + std::to_string(result.iterations) +
                            " has a non-finite cost or a failed rollout");
  } else if (!ok) {
    set_failure(result, "the best sample's rollout failed when repeated");
  } else if (result.status == SolveStatus::MaxIterations) {
    result.message = budget_message(options_.iterations);
  }
  return result;
}

// ---- Mppi -------------------------------------------------------------------

void MppiOptions::validate() const {
  const char* who = "MppiOptions";
  require_count(who, "samples", samples);
  require_positive(who, "lambda", lambda);
  if (sigma) require_positive(who, "sigma", *sigma);
  require_count(who, "iterations", iterations);
  require_count(who, "threads", threads);
  require_nonnegative(who, "cost_tolerance", cost_tolerance);
}

Mppi::Mppi(MppiOptions options) : options_(std::move(options)), rng_(options_.seed) {
  options_.validate();
}

SolveResult Mppi::solve(const ShootingProblem& problem, const Vec& x0,
                        const Trajectory* warm_start) {
  const auto start = Clock::now();
  Controls mean = problem.start_controls(x0, warm_start, "Mppi::solve");
  const int horizon = problem.horizon(), nu = problem.nu();
  const std::size_t samples = static_cast<std::size_t>(options_.samples);
  // 0.5 x half-width = a quarter of the full width.
  const Vec sigma =
      options_.sigma ? Vec::Constant(nu, *options_.sigma) : box_spread(problem, 0.25, 1.0);

  shape_candidates(candidates_, samples, horizon, nu);
  std::vector<double> weights(samples);

  SolveResult result;
  result.status = SolveStatus::MaxIterations;
  std::string failure;
  double previous_cost = kInf;
  for (int it = 1; it <= options_.iterations; ++it) {
    for (std::size_t i = 0; i < samples; ++i)
      for (int k = 0; k < horizon; ++k) {
        Vec& u = candidates_[i][k];
        for (Eigen::Index d = 0; d < nu; ++d) u(d) = mean[k](d) + sigma(d) * rng_.normal();
        u = problem.clamp(u);
      }
    evaluate(problem, x0, candidates_, costs_, scratch_, options_.threads);
    result.iterations = it;

    const double min_cost = *std::min_element(costs_.begin(), costs_.end());
    if (!std::isfinite(min_cost)) {
      failure = "every sample of iteration " + std::to_string(it) +
                " has a non-finite cost or a failed rollout";
      break;
    }
    // Shifting by the minimum keeps the best weight at exactly 1 (no underflow).
    double total = 0.0;
    for (std::size_t i = 0; i < samples; ++i) {
      weights[i] = std::exp(-(costs_[i] - min_cost) / options_.lambda);  // +inf -> 0
      total += weights[i];
    }
    for (int k = 0; k < horizon; ++k) {
      Vec delta = Vec::Zero(nu);
      for (std::size_t i = 0; i < samples; ++i)
        if (weights[i] > 0.0) delta += (weights[i] / total) * (candidates_[i][k] - mean[k]);
      // A convex combination of in-box samples; the clamp only removes rounding.
      mean[k] = problem.clamp(mean[k] + delta);
    }

    if (!fill_trajectory(problem, x0, mean, result)) {
      failure = "the nominal of iteration " + std::to_string(it) +
                " has a non-finite cost or a failed rollout";
      break;
    }
    IterationLog log;
    log.iteration = it;
    log.cost = result.cost;
    log.seconds = seconds_since(start);
    result.log.push_back(log);
    if (options_.cost_tolerance > 0.0 && it >= 2 &&
        std::abs(previous_cost - result.cost) <= options_.cost_tolerance) {
      result.status = SolveStatus::Converged;
      result.message = "sampling planner: nominal cost changed by at most cost_tolerance = " +
                       std::to_string(options_.cost_tolerance) + " in iteration " +
                       std::to_string(it);
      break;
    }
    previous_cost = result.cost;
  }

  if (!failure.empty()) {
    fill_trajectory(problem, x0, mean, result);
    set_failure(result, failure);
  } else if (result.status == SolveStatus::MaxIterations) {
    result.message = budget_message(options_.iterations);
  }
  return result;
}

}  // namespace lookahead
