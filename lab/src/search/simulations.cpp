// search-simulations: why many simulations from a node rather than one —
// the spread of UCT's root value over seeds from one CartPole state, and the
// closed-loop return, against the simulations per search.
#include <string>
#include <vector>

#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/rl/search/search_statistics.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace search_common;
using search::uct_root_value_spread;
using search::ValueSpread;

ExperimentResult run(const ExperimentSettings& s) {
  ExperimentResult out;
  const int seeds = s.seeds_or(by_profile(s, 8, 20, 40));
  const std::vector<int> counts = s.int_sweep(
      "search-simulations", "simulations",
      by_profile(s, std::vector<int>{1, 4, 16, 64}, std::vector<int>{1, 4, 16, 64, 256, 1024},
                 std::vector<int>{1, 4, 16, 64, 256, 1024, 4096}),
      2);
  auto spread = make_table("",
                           "UCT (c = 20, rollouts of 50) from one CartPole-v1 state: the root "
                           "value and the chosen action over seeds",
                           {"simulations", "root_value_mean", "root_value_std",
                            "root_value_variance", "action_agreement", "seeds"});
  auto env = make_env("cartpole");
  env->reset(run_seed(s, 5));
  std::vector<ValueSpread> v(counts.size());
  parallel_for(static_cast<int>(counts.size()), s.threads, [&](int k) {
    const std::vector<int> one{counts[static_cast<std::size_t>(k)]};
    v[static_cast<std::size_t>(k)] =
        uct_root_value_spread(*env, {.exploration = 20.0, .discount = 1.0, .seed = s.seed * 31},
                              {.discount = 1.0, .rollout_depth = 50, .seed = s.seed * 17}, one,
                              seeds)
            .front();
  });
  for (const ValueSpread& x : v)
    spread.table.rows.push_back(
        {double(x.simulations), x.mean, x.std_dev, x.variance, x.action_agreement, double(seeds)});
  out.tables.push_back(spread);
  s.report_progress(1, 2);

  auto ret = make_table("return", "UCT on CartPole-v1 episodes against simulations per move",
                        {"simulations", "mean_return", "return_std", "mean_max_depth"});
  const std::vector<int> per_move = s.int_sweep(
      "search-simulations", "episode_simulations",
      by_profile(s, std::vector<int>{2, 10, 40}, std::vector<int>{2, 5, 10, 25, 50, 100, 200},
                 std::vector<int>{2, 5, 10, 25, 50, 100, 200, 400}),
      2);
  const int ep_seeds = s.seeds_or(by_profile(s, 2, 5, 10));
  CartPoleSearch cp;
  cp.max_steps = by_profile(s, 60, 500, 500);
  for (std::size_t k = 0; k < per_move.size(); ++k) {
    CartPoleSearch x = cp;
    x.simulations = per_move[k];
    const EpisodeStats e = episodes(
        s, ep_seeds, [&](std::uint64_t seed) { return uct_cartpole(x, seed); },
        static_cast<int>(100 * k));
    ret.table.rows.push_back(
        {double(x.simulations), e.mean_return, e.std_return, e.mean_max_depth});
  }
  out.tables.push_back(ret);
  s.report_progress(2, 2);

  const auto& r = spread.table.rows;
  std::size_t lowest = 0;
  for (std::size_t i = 1; i < r.size(); ++i)
    if (r[i][2] < r[lowest][2]) lowest = i;
  FindingBuilder f;
  f << "Over " << f.num("seeds", seeds) << " seeds the root value's standard deviation was "
    << f.num("std_first", r.front()[2]) << " with " << f.num("sims_first", r.front()[0])
    << (r.front()[0] == 1 ? " simulation and " : " simulations and ")
    << f.num("std_last", r.back()[2]) << " with " << f.num("sims_last", r.back()[0])
    << "; the seeds agreed on the action " << f.num("agree_first", r.front()[4]) << " and "
    << f.num("agree_last", r.back()[4]) << " of the time; the smallest spread was "
    << f.num("std_lowest", r[lowest][2]) << " at " << f.num("sims_lowest", r[lowest][0])
    << ". The mean moves too (" << f.num("mean_first", r.front()[1]) << " to "
    << f.num("mean_last", r.back()[1])
    << "): more simulations also grow the tree deeper, so the estimate changes what it "
       "estimates, not only its noise.";
  // The standard error of a sample standard deviation σ over n seeds is
  // about σ / √(2 (n - 1)).
  const double k = 1.0 / std::sqrt(2.0 * std::max(1, seeds - 1));
  f.add({.name = "std_drop",
         .what = "the spread at the fewest simulations minus at the most",
         .effect = r.front()[2] - r.back()[2],
         .standard_error = std::hypot(r.front()[2], r.back()[2]) * k,
         .n = seeds});
  out.findings.push_back(f.judged("sims-variance-falls"));
  const auto& e = ret.table.rows;
  FindingBuilder g;
  g << "Closed loop, the return rose from " << g.num("return_few", e.front()[1]) << " at "
    << g.num("sims_few", e.front()[0]) << " simulations per move to "
    << g.num("return_many", e.back()[1]) << " at " << g.num("sims_many", e.back()[0]) << ".";
  Evidence gain =
      mean_difference("return_gain", "return at the most simulations minus at the fewest",
                      e.back()[1], e.back()[2], ep_seeds, e.front()[1], e.front()[2], ep_seeds);
  gain.ceiling = e.back()[1] == cp.max_steps && e.front()[1] == cp.max_steps;  // both at the cap
  g.add(gain);
  out.findings.push_back(g.judged("sims-better-decisions"));
  return out;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "search-simulations";
  s.family = "search";
  s.title = "Q3: why many simulations from a node rather than one";
  s.questions = {"1.3"};
  s.params = {
      {"simulations", "simulations per search of the root-value spread", 1, 100000, true, true},
      {"episode_simulations", "simulations per move of the closed-loop episodes", 1, 100000, true,
       true}};
  s.figures = {
      {"",
       "UCT root value over seeds against simulations (one CartPole-v1 state)",
       {{"simulations",
         "standard deviation of the root value",
         {lp("simulations", "root_value_std", "std over seeds")},
         true,
         true},
        {"simulations", "mean root value", {lp("simulations", "root_value_mean", "mean")}, true},
        {"simulations",
         "seeds agreeing on the action",
         {lp("simulations", "action_agreement", "agreement")},
         true}}},
      {"return",
       "UCT on CartPole-v1: return against simulations per move",
       {{"simulations per move",
         "mean return",
         {lp("simulations", "mean_return", "return")},
         true}}}};
  s.expected_seconds = {1, 2, 11};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
