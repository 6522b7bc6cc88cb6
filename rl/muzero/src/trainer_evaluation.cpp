// Greedy evaluation, the trainer's periodic evaluations and the kept
// network (eval.keep_best): what is deployed and its held-out score.
#include <lookahead/rl/muzero/trainer.hpp>

#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>

#include "selfplay.hpp"

namespace lookahead::muzero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? kNaN : s / static_cast<double>(v.size());
}

}  // namespace

EvaluationResult evaluate(MuZeroNetworks& networks, const Environment& prototype,
                          const AgentOptions& agent_options, int episodes, int stack_frames,
                          std::uint64_t seed) {
  if (episodes < 1) throw make_error("evaluate: episodes = ", episodes, " must be >= 1");
  if (stack_frames < 1)
    throw make_error("evaluate: stack_frames = ", stack_frames, " must be >= 1");
  detail::checked_discrete(prototype);
  Agent agent(agent_options);
  EvaluationResult result;
  for (int j = 0; j < episodes; ++j) {
    auto env = prototype.clone();
    Trajectory tr;
    tr.observations.push_back(env->reset(derive_seed(seed, 0, static_cast<std::uint64_t>(j))));
    agent.begin_episode(derive_seed(seed, 1, static_cast<std::uint64_t>(j)));
    double ret = 0.0;
    std::int64_t length = 0;
    for (;;) {
      const Vec input = stack_observations(tr, tr.observations.size() - 1, stack_frames);
      const Decision d = agent.act(networks, input, 0.0);
      const Step s = env->step(Vec::Constant(1, static_cast<double>(d.action)));
      ret += s.reward;
      ++length;
      if (s.terminated || s.truncated) break;
      tr.observations.push_back(s.observation);
      // Only the last `stack_frames` observations are ever read.
      if (tr.observations.size() > static_cast<std::size_t>(stack_frames) + 1)
        tr.observations.erase(tr.observations.begin());
    }
    result.returns.push_back(ret);
    result.lengths.push_back(length);
  }
  result.mean_return = mean_of(result.returns);
  double var = 0.0;
  for (double r : result.returns) var += (r - result.mean_return) * (r - result.mean_return);
  result.std_return = std::sqrt(var / static_cast<double>(result.returns.size()));
  return result;
}

void Trainer::maybe_evaluate(LogRow& row) {
  row.eval_mean_return = row.eval_std_return = kNaN;
  if (options_.eval_interval_steps == 0 || summary_.env_steps < next_eval_at_) return;
  while (next_eval_at_ <= summary_.env_steps) next_eval_at_ += options_.eval_interval_steps;
  const EvaluationResult e = evaluate(
      networks_, *env_, options_.agent, options_.eval_episodes, options_.replay.stack_frames,
      derive_seed(options_.seed, 5, static_cast<std::uint64_t>(summary_.evaluations)));
  ++summary_.evaluations;
  row.eval_mean_return = e.mean_return;
  row.eval_std_return = e.std_return;
  summary_.eval_mean_return = e.mean_return;
  // Ties keep the later network: it has trained on more.
  if (options_.keep_best &&
      (kept_parameters_.size() == 0 || e.mean_return >= summary_.best_eval_mean_return)) {
    kept_parameters_ = networks_.all_parameters();
    summary_.kept_at_env_steps = summary_.env_steps;
  }
  if (!(summary_.best_eval_mean_return >= e.mean_return))
    summary_.best_eval_mean_return = e.mean_return;
  if (!summary_.env_steps_to_solve && e.mean_return >= summary_.solve_threshold) {
    summary_.env_steps_to_solve = summary_.env_steps;
    summary_.episodes_to_solve = summary_.episodes;
    summary_.wall_seconds_to_solve = summary_.wall_seconds;
  }
}

Vec Trainer::deployed_parameters() const {
  return kept_parameters_.size() > 0 ? kept_parameters_ : networks_.all_parameters();
}

void Trainer::final_evaluation() {
  if (!options_.keep_best || kept_parameters_.size() == 0) return;
  // A copy of the networks with the kept weights: the trainer's own go on
  // training if run() is called again.
  MuZeroNetworks kept = networks_;
  kept.set_all_parameters(kept_parameters_);
  const EvaluationResult e = evaluate(kept, *env_, options_.agent, options_.eval_episodes,
                                      options_.replay.stack_frames, derive_seed(options_.seed, 9));
  summary_.final_eval_mean_return = e.mean_return;
  summary_.final_eval_std_return = e.std_return;
}

}  // namespace lookahead::muzero
