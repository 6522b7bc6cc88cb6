#pragma once
// What the MuZero experiments share: the profile's training budget, the
// default CartPole-v1 trainer under that budget, training runs over
// (setting, seed) pairs with parallel_for, and the statistics over seeds.
// Every number except the wall times is the same for any thread count.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/statistics.hpp>
#include <lookahead/lab/experiment.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

namespace lookahead::lab::muzero_common {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Budget {
  int seeds = 1;
  std::int64_t env_steps = 0;
  std::int64_t eval_interval = 0;
  int eval_episodes = 0;
  int batch_size = 128;
  int simulations = 50;  ///< the default agent's; ablated values scale with it
};

/// The profile's budget (the ablation's is smaller) with the settings'
/// overrides; Error naming "<experiment>.eval_interval" when no evaluation
/// would fall in the run.
Budget budget_for(const ExperimentSettings& s, bool ablation, const char* experiment);
/// default_trainer_options("cartpole") under the budget.
muzero::TrainerOptions base_options(const Budget& b);
/// The settings both experiments take: env_steps, eval_interval,
/// eval_episodes, simulations.
std::vector<ExperimentParam> budget_params();

/// A value as labels and findings print it ("0.25", "50").
std::string label_of(double v);

/// One training run's greedy evaluations.
struct Curve {
  std::vector<double> env_steps;  ///< at each evaluation
  std::vector<double> wall;
  std::vector<double> eval;
  /// Training losses at each evaluation: the mean over the episodes since the
  /// previous one (NaN when none of them trained).
  std::vector<double> loss_policy, loss_value, loss_reward;
  double final_eval = kNaN;
  double auc = kNaN;  ///< mean evaluation return over the run's evaluations
  std::optional<std::int64_t> steps_to_solve;
  /// With eval.keep_best: the kept network's final evaluation on held-out
  /// episodes (TrainerSummary::final_eval_mean_return); NaN otherwise.
  double kept_final_eval = kNaN;
  double wall_seconds = 0.0;
  std::int64_t training_steps = 0;
};

/// One cell per (setting, seed) training run on CartPole-v1, setting i's
/// seeds at [i * seeds, (i + 1) * seeds), id "<names[i]>/seed-<k>", the
/// experiment's `cell_seconds` (its expected seconds times the threads they
/// were measured with) spread evenly over them.
std::vector<Cell> training_cells(const std::vector<std::string>& names, int seeds,
                                 double cell_seconds);
/// Trains cell `cell` of training_cells: setting cell.index / seeds with the
/// seed derived from (s.seed, cell.index % seeds). Its output is the run's
/// Curve as two tables (curve_of reads them back).
ExperimentResult run_training_cell(const std::vector<muzero::TrainerOptions>& settings, int seeds,
                                   const ExperimentSettings& s, const Cell& cell);
/// The Curve of a cell's output, exactly as run_training_cell measured it.
Curve curve_of(const ExperimentResult& part);
/// curve_of of every part, in cell order.
std::vector<Curve> curves_of(const std::vector<ExperimentResult>& parts);
/// The curves of setting `setting`.
std::vector<Curve> slice(const std::vector<Curve>& all, std::size_t setting, int seeds);
/// The k-th value of `field` of every run (NaN where a run had fewer).
std::vector<double> at_eval(const std::vector<Curve>& runs, std::size_t k,
                            const std::vector<double> Curve::*field);

struct SettingStats {
  double final_median, final_q1, final_q3, auc_median, solved_fraction, steps_to_solve_median,
      wall_median;
};
SettingStats stats_of(const std::vector<Curve>& runs);

/// A figure panel of column `column` of a labelled table, one point per row.
Panel labelled_panel(const std::string& column, const std::string& ylabel);

}  // namespace lookahead::lab::muzero_common
