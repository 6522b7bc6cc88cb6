#include <lookahead/rl/search/episode.hpp>

#include <algorithm>
#include <chrono>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::search {

EpisodeResult run_episode(TreeSearch& search, SearchModel& model, Environment& env,
                          std::uint64_t seed, int max_steps, const Vec* init) {
  if (max_steps < 1) throw make_error("run_episode: max_steps = ", max_steps, " must be >= 1");
  EpisodeResult out;
  env.reset(seed);
  if (init != nullptr) env.set_state(*init);
  double value_sum = 0.0;
  Vec action(1);
  while (out.steps < max_steps) {
    const auto start = std::chrono::steady_clock::now();
    const SearchResult r = search.search(model, env);
    out.move_seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    out.simulations += r.simulations;
    value_sum += r.root_value;
    out.max_depth = std::max(out.max_depth, r.max_depth);
    action(0) = r.action;
    search.advance(r.action);  // a search that reuses its tree keeps this child's subtree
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
