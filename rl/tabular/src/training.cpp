#include <lookahead/rl/tabular/training.hpp>

#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>

namespace lookahead::rl {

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
  TrainingResult result;
  if (options.oracle != nullptr) {
    result.optimal_value = optimal_success_probability(*options.oracle, options.eval_horizon);
  }
  const int num_states = agent.q().num_states();
  std::optional<int> first_goal;
  Vec action(1);
  for (int episode = 1; episode <= options.episodes; ++episode) {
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
      agent.observe({s, a, step.reward, next, step.terminated});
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
    if (options.oracle != nullptr) {
      record.greedy_success =
          policy_success_probability(*options.oracle, agent.greedy_policy(), options.eval_horizon);
      record.greedy_optimal =
          record.greedy_success >= result.optimal_value - options.optimality_tolerance;
    } else {
      record.greedy_success = std::numeric_limits<double>::quiet_NaN();
    }
    if (record.reached_goal) {
      if (!first_goal) {
        first_goal = episode;
        result.n1 = episode;
      } else if (!result.n2) {
        result.n2 = episode - *first_goal;
      }
    }
    if (record.greedy_optimal && !result.first_optimal_episode) {
      result.first_optimal_episode = episode;
      result.updates_to_optimal = record.cumulative_updates;
    }
    result.episodes.push_back(record);
    if (options.stop_when_optimal && record.greedy_optimal) break;
  }
  return result;
}

TrainingResult train(TabularAgent& agent, Environment& env, int episodes, std::uint64_t seed) {
  TrainOptions options;
  options.episodes = episodes;
  options.seed = seed;
  return train(agent, env, options);
}

}  // namespace lookahead::rl
