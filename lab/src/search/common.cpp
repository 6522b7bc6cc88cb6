#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

namespace lookahead::lab::search_common {

using search::EpisodeResult;
using search::Puct;
using search::PuctOptions;
using search::SimulatorModel;
using search::Uct;

std::uint64_t run_seed(const ExperimentSettings& s, int i) {
  return s.seed * 1'000'003ULL + static_cast<std::uint64_t>(i) * 7919ULL + 1;
}

std::string label_of(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

int int_number(const ExperimentSettings& s, const std::string& key, int fallback) {
  return static_cast<int>(std::lround(s.number(key, fallback)));
}

std::size_t find_value(const std::vector<double>& v, double value, double tol) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::fabs(v[i] - value) <= tol) return i;
  return v.size();
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

std::unique_ptr<Environment> make_env(const std::string& name, const std::string& map,
                                      bool slippery) {
  EnvSpec spec;
  spec.name = name;
  spec.map = map;
  spec.slippery = slippery;
  return make_environment(spec);
}

ExperimentTable make_table(std::string suffix, std::string caption,
                           std::vector<std::string> header) {
  ExperimentTable t;
  t.suffix = std::move(suffix);
  t.caption = std::move(caption);
  t.table.header = std::move(header);
  return t;
}

Series lp(const std::string& x, const std::string& y, const std::string& title) {
  Series s;
  s.x = x;
  s.y = y;
  s.title = title;
  s.style = Series::Style::LinesPoints;
  return s;
}

Series pts(const std::string& x, const std::string& y, const std::string& title) {
  Series s = lp(x, y, title);
  s.style = Series::Style::Points;
  return s;
}

Series labelled(const std::string& y, const std::string& title) {
  Series s = pts("", y, title);
  s.xtics = {"label"};
  return s;
}

EpisodeStats episodes(const ExperimentSettings& s, int seeds, const EpisodeRunner& run,
                      int offset) {
  std::vector<EpisodeResult> r(static_cast<std::size_t>(seeds));
  parallel_for(seeds, s.threads,
               [&](int i) { r[static_cast<std::size_t>(i)] = run(run_seed(s, offset + i)); });
  std::vector<double> returns, steps, depth;
  double wins = 0;
  for (const EpisodeResult& e : r) {
    returns.push_back(e.total_reward);
    steps.push_back(e.steps);
    depth.push_back(e.max_depth);
    if (e.total_reward > 0) ++wins;
  }
  return {mean(returns), stddev(returns), mean(steps), wins / seeds,
          mean(depth),   stddev(steps),   seeds};
}

Evidence best_row_evidence(std::string name, std::string what, const std::vector<double>& values,
                           const std::vector<double>& se, std::size_t candidate, int n,
                           bool lower_is_better, double ceiling) {
  std::size_t other = candidate;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i == candidate || std::isnan(values[i])) continue;
    const bool better = lower_is_better ? values[i] < values[other] : values[i] > values[other];
    if (other == candidate || better) other = i;
  }
  Evidence e;
  e.name = std::move(name);
  e.what = std::move(what);
  e.n = n;
  e.predicts = lower_is_better ? Evidence::Predicts::Lower : Evidence::Predicts::Higher;
  if (other == candidate) {  // nothing to compare with
    e.effect = std::nan("");
    return e;
  }
  e.effect = values[candidate] - values[other];
  e.standard_error = std::hypot(se[candidate], se[other]);
  e.ceiling = values[candidate] == ceiling && values[other] == ceiling;
  return e;
}

double proportion_se(double p, int n) {
  return n > 0 ? std::sqrt(std::max(0.0, p * (1.0 - p)) / n) : 0.0;
}

EpisodeResult uct_cartpole(const CartPoleSearch& c, std::uint64_t seed) {
  auto env = make_env("cartpole");
  SimulatorModel model(*env, {.discount = 1.0,
                              .rollout_depth = c.rollout_depth,
                              .rollouts_per_leaf = c.rollouts_per_leaf,
                              .seed = seed + 11});
  Uct uct({.simulations = c.simulations, .exploration = c.c, .discount = 1.0, .seed = seed});
  return run_episode(uct, model, *env, seed, c.max_steps);
}

EpisodeResult puct_cartpole(const CartPoleSearch& c, double c1, double temperature,
                            std::uint64_t seed) {
  auto env = make_env("cartpole");
  SimulatorModel model(*env,
                       {.discount = 1.0, .rollout_depth = c.rollout_depth, .seed = seed + 11});
  PuctOptions o;
  o.simulations = c.simulations;
  o.discount = 1.0;
  o.c1 = c1;
  o.dirichlet_fraction = 0.0;
  o.temperature = temperature;
  o.seed = seed;
  Puct puct(o);
  return run_episode(puct, model, *env, seed, c.max_steps);
}

EpisodeResult uct_lake(const std::string& map, int simulations, double c, std::uint64_t seed,
                       int max_steps) {
  auto env = make_env("frozenlake", map, false);
  SimulatorModel model(*env, {.discount = 0.95, .rollout_depth = 30, .seed = seed + 11});
  Uct uct({.simulations = simulations, .exploration = c, .discount = 0.95, .seed = seed});
  return run_episode(uct, model, *env, seed, max_steps);
}

LakeTruth lake_truth(const std::string& map, double gamma, int depth) {
  FrozenLakeOptions o;
  o.slippery = false;
  const FrozenLakeEnv env(FrozenLakeMap::named(map), o);
  const int n = env.num_states();
  LakeTruth t;
  t.optimal.assign(static_cast<std::size_t>(n), 0.0);
  t.q.assign(static_cast<std::size_t>(n), {0, 0, 0, 0});
  auto backup = [&](const std::vector<double>& v, int s, int a) {
    double q = 0.0;
    for (const FrozenLakeTransition& tr : env.transitions(s, a))
      q += tr.prob *
           (tr.reward + (tr.terminated ? 0.0 : gamma * v[static_cast<std::size_t>(tr.next_state)]));
    return q;
  };
  for (int it = 0; it < 2000; ++it) {
    std::vector<double> next(static_cast<std::size_t>(n), 0.0);
    for (int s = 0; s < n; ++s) {
      if (env.map().is_terminal(s)) continue;
      double best = -1e300;
      for (int a = 0; a < 4; ++a) best = std::max(best, backup(t.optimal, s, a));
      next[static_cast<std::size_t>(s)] = best;
    }
    t.optimal = next;
  }
  for (int s = 0; s < n; ++s)
    for (int a = 0; a < 4; ++a)
      t.q[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)] =
          env.map().is_terminal(s) ? 0.0 : backup(t.optimal, s, a);
  std::vector<double> v(static_cast<std::size_t>(n), 0.0);
  for (int k = 0; k < depth; ++k) {
    std::vector<double> next(static_cast<std::size_t>(n), 0.0);
    for (int s = 0; s < n; ++s) {
      if (env.map().is_terminal(s)) continue;
      double m = 0.0;
      for (int a = 0; a < 4; ++a) m += 0.25 * backup(v, s, a);
      next[static_cast<std::size_t>(s)] = m;
    }
    v = next;
  }
  t.random_rollout = v;
  return t;
}

}  // namespace lookahead::lab::search_common
