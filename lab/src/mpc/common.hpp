#pragma once
// What the MPC experiments share: the base closed loop (Pendulum-v1 from
// hanging down, T = 10, 200 steps, iLQR), the metric columns every episode
// table carries, table look-ups the findings use, and the settings several
// experiments take. Every run goes through run_pendulum_mpc, the same path
// as `lookahead mpc`.

#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

#include <lookahead/lab/experiment.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>

namespace lookahead::lab::mpc_common {

inline constexpr double kPi = std::numbers::pi;

/// T = 10, 200 steps from hanging down, iLQR with its default options.
PendulumMpcConfig base_config();

/// The columns metric_columns fills, in its order.
const std::vector<std::string>& metric_names();
/// total_reward, step_us_median, step_us_p90, iterations_mean,
/// iterations_max, unconverged_fraction, swing_up_step, held_upright.
std::vector<double> metric_columns(const EpisodeMetrics& m);
/// `head` followed by metric_names().
std::vector<std::string> with_metrics(std::vector<std::string> head);
/// `row` followed by metric_columns(m).
std::vector<double> with_metrics(std::vector<double> row, const EpisodeMetrics& m);

/// Column `col` of the first / last row.
double first(const CsvTable& t, const std::string& col);
double last(const CsvTable& t, const std::string& col);
/// The row index with the largest value of `col` (the first on ties).
std::size_t argmax(const CsvTable& t, const std::string& col);

/// Evidence that the median step time grew from run 0 to run 1 by more
/// than `factor`: effect ln(median1 / median0) - ln(factor), with the
/// standard error of each median from its run's spread (per step
/// σ ≈ (p90 - median) / 1.2816; the median's standard error 1.2533 σ / √steps),
/// relative, combined; n the steps timed per run.
Evidence step_time_evidence(std::string name, std::string what, double median0, double p90_0,
                            double median1, double p90_1, int steps, double factor = 1.0);

/// A result with one (main) table.
ExperimentResult single_table(std::string caption, CsvTable table);

/// The settings "horizon" (one T) and "lqr_iter" (one cap per tick).
ExperimentParam horizon_param();
ExperimentParam lqr_iter_param();

/// A linespoints series of `y` against `x`.
Series line(std::string x, std::string y, std::string title);
/// Points of `y` against the row number, ticks labelled by `xtics`.
Series points(std::string y, std::string title, std::vector<std::string> xtics);
/// `s` restricted to the rows whose `where` equals (or exceeds) `value`.
Series only(Series s, std::string where, double value,
            Series::Compare compare = Series::Compare::Equal);

}  // namespace lookahead::lab::mpc_common
