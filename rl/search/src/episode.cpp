#include <lookahead/rl/search/episode.hpp>

#include <algorithm>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::search {

EpisodeResult run_episode(TreeSearch& search, SearchModel& model, Environment& env,
                          std::uint64_t seed, int max_steps) {
  if (max_steps < 1) throw make_error("run_episode: max_steps = ", max_steps, " must be >= 1");
  EpisodeResult out;
  env.reset(seed);
  double value_sum = 0.0;
  Vec action(1);
  while (out.steps < max_steps) {
    const SearchResult r = search.search(model, env);
    value_sum += r.root_value;
    out.max_depth = std::max(out.max_depth, r.max_depth);
    action(0) = r.action;
    const Step step = env.step(action);
    ++out.steps;
    out.total_reward += step.reward;
    out.terminated = step.terminated;
    out.truncated = step.truncated;
    if (step.terminated || step.truncated) break;
  }
  out.mean_root_value = value_sum / out.steps;
  return out;
}

}  // namespace lookahead::search
