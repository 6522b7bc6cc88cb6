#include <lookahead/rl/tabular/training.hpp>

#include <chrono>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/interrupt.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>

namespace lookahead::tabular {

void TrainOptions::validate() const {
  if (episodes < 0) throw make_error("TrainOptions: episodes = ", episodes, " must be >= 0");
  if (eval_horizon && *eval_horizon < 0) {
    throw make_error("TrainOptions: eval_horizon = ", *eval_horizon, " must be >= 0");
  }
  if (!(optimality_tolerance >= 0.0)) {
    throw make_error("TrainOptions: optimality_tolerance = ", optimality_tolerance,
                     " must be >= 0");
  }
  if (stop_when_optimal && oracle == nullptr) {
    throw make_error("TrainOptions: stop_when_optimal = true needs an oracle");
  }
}

TrainingResult train(TabularAgent& agent, Environment& env, const TrainOptions& options) {
  options.validate();
  if (!env.action_space().is_discrete() || env.action_space().n != agent.q().num_actions()) {
    throw make_error("train: environment ", env.name(), " has action space ",
                     env.action_space().describe(), ", agent has ", agent.q().num_actions(),
                     " actions");
  }
  if (options.oracle != nullptr && (options.oracle->num_states() != agent.q().num_states() ||
                                    options.oracle->num_actions() != agent.q().num_actions())) {
    throw make_error("train: oracle has ", options.oracle->num_states(), " states and ",
                     options.oracle->num_actions(), " actions, agent has ", agent.q().num_states(),
                     " and ", agent.q().num_actions());
  }
  if (options.shaping != nullptr &&
      options.shaping->potential().size() != static_cast<std::size_t>(agent.q().num_states())) {
    throw make_error("train: shaping has ", options.shaping->potential().size(),
                     " states, agent has ", agent.q().num_states());
  }
  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  double eval_seconds = 0.0;
  TrainingResult result;
  const std::optional<int> optimality_horizon =
      options.optimality_horizon ? *options.optimality_horizon : options.eval_horizon;
  const bool separate_check = options.optimality_horizon.has_value();
  if (options.oracle != nullptr) {
    result.optimal_value = optimal_success_probability(*options.oracle, optimality_horizon);
  }
  // The greedy policy often stays the same for many episodes: evaluate it only
  // when it changes.
  StepPolicy last_policy;
  double last_success = 0.0;
  bool last_optimal = false;
  const int num_states = agent.q().num_states();
  std::optional<int> first_goal;
  Vec action(1);
  for (int episode = 1; episode <= options.episodes; ++episode) {
    poll_interrupt();
    EpisodeRecord record;
    record.episode = episode;
    int s = static_cast<int>(
        env.reset(derived_seed(options.seed, static_cast<std::uint64_t>(episode)))(0));
    for (;;) {
      const int a = agent.act(s);
      action(0) = a;
      const Step step = env.step(action);
      const int next = static_cast<int>(step.observation(0));
      if (next < 0 || next >= num_states) {
        throw make_error("train: environment ", env.name(), " returned state ", next,
                         " outside [0, ", num_states, ")");
      }
      Experience e{s, a, step.reward, next, step.terminated};
      if (options.shaping != nullptr) e.reward = options.shaping->reward(e);
      agent.observe(e);
      ++record.steps;
      record.episode_return += step.reward;
      s = next;
      if (step.terminated) {
        record.reached_goal =
            options.oracle != nullptr ? options.oracle->is_goal(next) : step.reward > 0.0;
        break;
      }
      if (step.truncated) {
        record.truncated = true;
        break;
      }
    }
    agent.end_episode();
    record.cumulative_updates = agent.value_updates();
    record.cumulative_changing_updates = agent.changing_updates();
    if (options.oracle != nullptr) {
      const auto eval_start = Clock::now();
      StepPolicy policy = agent.greedy_step_policy();
      if (policy != last_policy) {
        last_success =
            step_policy_success_probability(*options.oracle, policy, options.eval_horizon);
        const double check = separate_check ? step_policy_success_probability(
                                                  *options.oracle, policy, optimality_horizon)
                                            : last_success;
        last_optimal = check >= result.optimal_value - options.optimality_tolerance;
        last_policy = std::move(policy);
      }
      record.greedy_success = last_success;
      record.greedy_optimal = last_optimal;
      eval_seconds += std::chrono::duration<double>(Clock::now() - eval_start).count();
    } else {
      record.greedy_success = std::numeric_limits<double>::quiet_NaN();
    }
    if (record.reached_goal) {
      if (!first_goal) {
        first_goal = episode;
        result.n1 = episode;
        result.updates_at_first_goal = record.cumulative_updates;
        result.changing_updates_at_first_goal = record.cumulative_changing_updates;
      } else if (!result.n2) {
        result.n2 = episode - *first_goal;
      }
    }
    if (record.greedy_optimal && !result.first_optimal_episode) {
      result.first_optimal_episode = episode;
      result.updates_to_optimal = record.cumulative_updates;
      result.changing_updates_to_optimal = record.cumulative_changing_updates;
    }
    result.episodes.push_back(record);
    if (options.stop_when_optimal && record.greedy_optimal) break;
  }
  result.learning_seconds =
      std::chrono::duration<double>(Clock::now() - started).count() - eval_seconds;
  return result;
}

TrainingResult train(TabularAgent& agent, Environment& env, int episodes, std::uint64_t seed) {
  TrainOptions options;
  options.episodes = episodes;
  options.seed = seed;
  return train(agent, env, options);
}

}  // namespace lookahead::tabular
