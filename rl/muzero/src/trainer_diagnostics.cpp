// The trainer's diagnostics (issue 20): one DiagnosticsRow per
// diagnostics_interval training steps, and the table diagnostics.csv holds.
#include <lookahead/rl/muzero/trainer.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/csv.hpp>

namespace lookahead::muzero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

CsvTable diagnostics_table(const std::vector<DiagnosticsRow>& rows) {
  CsvTable t;
  t.header = {"training_step",       "env_steps",        "episode",         "learning_rate",
              "loss_total",          "loss_policy",      "loss_value",      "loss_reward",
              "gradient_norm",       "value_error_mean", "value_error_max", "root_error_mean",
              "target_mean",         "root_value_mean",  "weight_min",      "priority_min",
              "priority_q1",         "priority_median",  "priority_q3",     "priority_max",
              "priority_top10_mass", "visit_entropy",    "visit_max_share", "loss_afterstate_value",
              "loss_chance",         "loss_commitment",  "code_perplexity"};
  for (const DiagnosticsRow& r : rows)
    t.rows.push_back({static_cast<double>(r.training_step),
                      static_cast<double>(r.env_steps),
                      static_cast<double>(r.episode),
                      r.learning_rate,
                      r.loss_total,
                      r.loss_policy,
                      r.loss_value,
                      r.loss_reward,
                      r.gradient_norm,
                      r.value_error_mean,
                      r.value_error_max,
                      r.root_error_mean,
                      r.target_mean,
                      r.root_value_mean,
                      r.weight_min,
                      r.priority_min,
                      r.priority_q1,
                      r.priority_median,
                      r.priority_q3,
                      r.priority_max,
                      r.priority_top10_mass,
                      r.visit_entropy,
                      r.visit_max_share,
                      r.loss_afterstate_value,
                      r.loss_chance,
                      r.loss_commitment,
                      r.code_perplexity});
  return t;
}

DiagnosticsRow Trainer::diagnose(const Batch& batch, const LossParts& parts, double rate) const {
  DiagnosticsRow d;
  d.training_step = learner_.steps();
  d.env_steps = summary_.env_steps;
  d.episode = summary_.episodes;
  d.learning_rate = rate;
  d.loss_total = parts.total;
  d.loss_policy = parts.policy;
  d.loss_value = parts.value;
  d.loss_reward = parts.reward;
  d.gradient_norm = parts.gradient_norm;
  d.loss_afterstate_value = parts.afterstate_value;
  d.loss_chance = parts.chance;
  d.loss_commitment = parts.commitment;
  d.code_perplexity = kNaN;
  if (parts.code_counts.size() > 0 && parts.code_counts.sum() > 0.0) {
    const Vec p = parts.code_counts / parts.code_counts.sum();
    double entropy = 0.0;
    for (Eigen::Index c = 0; c < p.size(); ++c)
      if (p(c) > 0.0) entropy -= p(c) * std::log(p(c));
    d.code_perplexity = std::exp(entropy);
  }
  const auto b = static_cast<double>(batch.batch_size());
  d.value_error_mean = parts.value_errors.size() ? parts.value_errors.mean() : kNaN;
  d.value_error_max = parts.value_errors.size() ? parts.value_errors.maxCoeff() : kNaN;
  double root_error = 0.0, target = 0.0, root = 0.0;
  for (std::size_t i = 0; i < batch.positions.size(); ++i) {
    const SamplePosition& p = batch.positions[i];
    const double v = replay_.trajectory(p.trajectory).root_values.at(p.step);
    const double z = batch.target_values(0, static_cast<Eigen::Index>(i));
    root_error += std::abs(v - z);
    target += z;
    root += v;
  }
  d.root_error_mean = root_error / b;
  d.target_mean = target / b;
  d.root_value_mean = root / b;
  d.weight_min = batch.weights.size() ? batch.weights.minCoeff() : 1.0;
  std::vector<double> pr;
  pr.reserve(static_cast<std::size_t>(replay_.num_steps()));
  for (std::size_t i = 0; i < replay_.num_trajectories(); ++i)
    for (double p : replay_.priorities(i)) pr.push_back(p);
  std::sort(pr.begin(), pr.end());
  // Linear interpolation between order statistics.
  const auto quantile = [&pr](double q) {
    const double h = q * static_cast<double>(pr.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, pr.size() - 1);
    return pr[lo] + (h - static_cast<double>(lo)) * (pr[hi] - pr[lo]);
  };
  d.priority_min = pr.front();
  d.priority_q1 = quantile(0.25);
  d.priority_median = quantile(0.5);
  d.priority_q3 = quantile(0.75);
  d.priority_max = pr.back();
  // The sampling mass P(i) = p^alpha / sum p^alpha on the top 10% of steps.
  const double alpha = options_.replay.priority_alpha;
  const std::size_t top = std::max<std::size_t>(1, pr.size() / 10);
  double all = 0.0, high = 0.0;
  for (std::size_t i = 0; i < pr.size(); ++i) {
    const double m = alpha > 0.0 ? std::pow(pr[i], alpha) : 1.0;
    all += m;
    if (i >= pr.size() - top) high += m;
  }
  d.priority_top10_mass = high / all;
  const Trajectory& newest = replay_.trajectory(replay_.num_trajectories() - 1);
  double entropy = 0.0, share = 0.0;
  for (const Vec& pi : newest.policies) {
    for (Eigen::Index a = 0; a < pi.size(); ++a)
      if (pi(a) > 0.0) entropy -= pi(a) * std::log(pi(a));
    share += pi.maxCoeff();
  }
  const auto moves = static_cast<double>(std::max<std::size_t>(1, newest.policies.size()));
  d.visit_entropy = entropy / moves;
  d.visit_max_share = share / moves;
  return d;
}

}  // namespace lookahead::muzero
