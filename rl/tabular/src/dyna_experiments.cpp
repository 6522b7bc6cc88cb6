#include "dyna_experiments.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/maze.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/prioritized_sweeping.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>
#include <lookahead/rl/tabular/training.hpp>

namespace lookahead::rl::detail {

namespace {

// A maze, its exact MDP (for the optimality check) and its shortest path.
struct Maze {
  GridMazeEnv env;
  TabularMdp mdp;
  int shortest;
};

Maze load_maze(const std::string& name) {
  GridMazeEnv env = make_maze(name);
  TabularMdp mdp = TabularMdp::from_environment(env, env.num_states());
  const int shortest = env.maze().shortest_path().value();
  return {std::move(env), std::move(mdp), shortest};
}

// Trains one agent on a fresh copy of the maze; "optimal" means the greedy
// policy reaches the goal within slack x the shortest path's length.
TrainingResult train_on_maze(const Maze& maze, TabularAgent& agent, int episodes,
                             std::uint64_t seed, bool stop_when_optimal, double slack = 1.0) {
  GridMazeEnv env = maze.env;
  TrainOptions t;
  t.episodes = episodes;
  t.seed = seed;
  t.oracle = &maze.mdp;
  t.eval_horizon = static_cast<int>(std::floor(slack * maze.shortest));
  t.stop_when_optimal = stop_when_optimal;
  return train(agent, env, t);
}

DynaQOptions textbook_dyna(int n, double alpha) {
  DynaQOptions o;
  o.alpha = alpha;
  o.gamma = 0.95;
  o.exploration = ExplorationOptions::epsilon_greedy(0.1);
  o.planning_steps = n;
  return o;
}

std::vector<std::optional<double>> updates_to_optimal(const std::vector<TrainingResult>& rs) {
  std::vector<std::optional<double>> out;
  for (const auto& r : rs) out.push_back(as_double(r.updates_to_optimal));
  return out;
}

}  // namespace

DynaExperiment dyna_maze_experiment(const DynaExperimentSettings& s) {
  const std::vector<int> budgets{0, 5, 50};
  const std::vector<double> book{25, 5, 3};  // read off Figure 8.2
  const int runs = s.quick ? 10 : 30;
  const int episodes = 50;
  const Maze maze = load_maze("dyna-maze");
  // "Near-optimal" as a number: mean steps within 25% of the shortest path
  // (epsilon 0.1 keeps even the optimal policy's mean near 16, not 14).
  const double near = 1.25 * maze.shortest;

  std::vector<std::vector<TrainingResult>> results(budgets.size());
  for (std::size_t k = 0; k < budgets.size(); ++k) {
    results[k].resize(static_cast<std::size_t>(runs));
    parallel_for(runs, s.threads, [&](int i) {
      DynaQAgent agent(maze.mdp.num_states(), maze.mdp.num_actions(),
                       textbook_dyna(budgets[k], 0.1), static_cast<std::uint64_t>(i));
      results[k][static_cast<std::size_t>(i)] =
          train_on_maze(maze, agent, episodes, static_cast<std::uint64_t>(i), false);
    });
    if (s.progress) s.progress(static_cast<int>(k + 1), static_cast<int>(budgets.size()));
  }

  DynaExperiment e;
  e.name = "dyna-maze";
  e.question =
      "Sutton & Barto Figure 8.2: steps per episode of Dyna-Q with n = 0, 5, 50 planning steps on "
      "the 6x9 Dyna maze (alpha 0.1, gamma 0.95, epsilon 0.1, Q0 = 0), mean over " +
      std::to_string(runs) +
      " runs. The book: near-optimal (14 steps) after about 25 episodes "
      "for n = 0, 5 for n = 5 and 3 for n = 50.";
  CsvTable curves;
  curves.header = {"episode"};
  for (const int n : budgets) curves.header.push_back("steps_n" + std::to_string(n));
  for (const int n : budgets) curves.header.push_back("optimal_fraction_n" + std::to_string(n));
  std::vector<std::vector<double>> mean_steps(budgets.size());
  for (int ep = 0; ep < episodes; ++ep) {
    std::vector<double> row{double(ep + 1)};
    std::vector<double> optimal;
    for (std::size_t k = 0; k < budgets.size(); ++k) {
      double steps = 0.0;
      double opt = 0.0;
      for (const auto& r : results[k]) {
        steps += r.episodes[std::size_t(ep)].steps;
        opt += r.episodes[std::size_t(ep)].greedy_optimal ? 1.0 : 0.0;
      }
      mean_steps[k].push_back(steps / runs);
      row.push_back(steps / runs);
      optimal.push_back(opt / runs);
    }
    row.insert(row.end(), optimal.begin(), optimal.end());
    curves.rows.push_back(std::move(row));
  }
  CsvTable per_n;
  per_n.header = {"n",
                  "near_optimal_episode",
                  "book_near_optimal_episode",
                  "first_optimal_median",
                  "first_optimal_q1",
                  "first_optimal_q3",
                  "steps_episode_1",
                  "steps_episode_2",
                  "steps_last_10_mean"};
  for (std::size_t k = 0; k < budgets.size(); ++k) {
    // The first episode whose mean steps are near-optimal.
    int first_near = -1;
    for (int ep = 0; ep < episodes && first_near < 0; ++ep)
      if (mean_steps[k][std::size_t(ep)] <= near) first_near = ep + 1;
    std::vector<std::optional<double>> opt;
    for (const auto& r : results[k]) opt.push_back(as_double(r.first_optimal_episode));
    double tail = 0.0;
    for (int ep = episodes - 10; ep < episodes; ++ep) tail += mean_steps[k][std::size_t(ep)];
    per_n.rows.push_back({double(budgets[k]), first_near > 0 ? double(first_near) : std::nan(""),
                          book[k], nan_if_never(median_or_never(opt)),
                          nan_if_never(quantile_or_never(opt, 0.25)),
                          nan_if_never(quantile_or_never(opt, 0.75)), mean_steps[k][0],
                          mean_steps[k][1], tail / 10.0});
  }
  e.tables.push_back({"", std::move(curves)});
  e.tables.push_back({"n", std::move(per_n)});
  return e;
}

DynaExperiment dyna_ps_maze_experiment(const DynaExperimentSettings& s) {
  const int max_k = s.quick ? 3 : 5;
  const int seeds = s.quick ? 3 : 10;
  const int n = 5;
  // alpha 0.1 is the chapter's; 1 is exact on a deterministic maze, and it
  // is where prioritized sweeping's ordering pays (with alpha < 1 a backed-up
  // pair keeps 90% of its error but leaves the queue until a successor changes).
  const std::vector<double> alphas{0.1, 1.0};
  DynaExperiment e;
  e.name = "dyna-ps-maze";
  e.question =
      "Sutton & Barto Example 8.4: value updates until the greedy policy reaches the goal within "
      "20% of the shortest path (the exact shortest path waits on epsilon finding its last "
      "pairs, which takes both agents thousands of episodes on the larger mazes), "
      "Dyna-Q against prioritized sweeping (both n = 5, alpha 0.1 and 1, gamma 0.95, epsilon 0.1, "
      "theta 1e-4), on the Dyna maze with each cell replaced by k x k cells; median over " +
      std::to_string(seeds) + " seeds. The book: prioritized sweeping needs 5 to 10 times fewer.";
  CsvTable t;
  t.header = {"alpha",
              "k",
              "states",
              "shortest_path",
              "dyna_updates_median",
              "dyna_updates_q1",
              "dyna_updates_q3",
              "ps_updates_median",
              "ps_updates_q1",
              "ps_updates_q3",
              "ratio",
              "dyna_optimal_seeds",
              "ps_optimal_seeds"};
  int done = 0;
  for (const double alpha : alphas)
    for (int k = 1; k <= max_k; ++k) {
      const Maze maze = load_maze("dyna-maze-k" + std::to_string(k));
      const int episodes = 1000;
      std::vector<TrainingResult> dyna(static_cast<std::size_t>(seeds));
      std::vector<TrainingResult> ps(static_cast<std::size_t>(seeds));
      parallel_for(seeds, s.threads, [&](int i) {
        const auto seed = static_cast<std::uint64_t>(i);
        DynaQAgent d(maze.mdp.num_states(), maze.mdp.num_actions(), textbook_dyna(n, alpha), seed);
        dyna[std::size_t(i)] = train_on_maze(maze, d, episodes, seed, true, 1.2);
        PrioritizedSweepingOptions o;
        o.alpha = alpha;
        o.gamma = 0.95;
        o.exploration = ExplorationOptions::epsilon_greedy(0.1);
        o.planning_steps = n;
        o.theta = 1e-4;
        PrioritizedSweepingAgent p(maze.mdp.num_states(), maze.mdp.num_actions(), o, seed);
        ps[std::size_t(i)] = train_on_maze(maze, p, episodes, seed, true, 1.2);
      });
      if (s.progress) s.progress(++done, max_k * static_cast<int>(alphas.size()));
      const auto du = updates_to_optimal(dyna);
      const auto pu = updates_to_optimal(ps);
      const auto dm = median_or_never(du);
      const auto pm = median_or_never(pu);
      int d_ok = 0;
      int p_ok = 0;
      for (const auto& v : du) d_ok += v ? 1 : 0;
      for (const auto& v : pu) p_ok += v ? 1 : 0;
      t.rows.push_back({alpha, double(k), double(maze.mdp.num_states()), double(maze.shortest),
                        nan_if_never(dm), nan_if_never(quantile_or_never(du, 0.25)),
                        nan_if_never(quantile_or_never(du, 0.75)), nan_if_never(pm),
                        nan_if_never(quantile_or_never(pu, 0.25)),
                        nan_if_never(quantile_or_never(pu, 0.75)),
                        dm && pm ? *dm / *pm : std::nan(""), double(d_ok), double(p_ok)});
    }
  e.tables.push_back({"", std::move(t)});
  return e;
}

DynaExperiment dyna_slippery_experiment(const DynaExperimentSettings& s) {
  const std::vector<std::string> agents{"dyna", "dyna-stoch", "dyna-stoch-expected", "ps-stoch"};
  DynaRunConfig base;
  base.map = "8x8";
  base.slippery = true;
  base.gamma = 0.99;
  base.planning = 10;
  base.explore = "epsilon";
  base.episodes = s.quick ? 300 : 2000;
  base.seeds = s.quick ? 3 : 10;
  base.threads = s.threads;
  DynaExperiment e;
  e.name = "dyna-slippery";
  e.question =
      "Slippery FrozenLake8x8 (200-step limit): what happens to Dyna-Q with the deterministic "
      "model (last seen outcome), and do a stochastic model (sample or expected updates) and "
      "stochastic prioritized sweeping fix it? gamma 0.99, n = 10, epsilon 0.1; exact success "
      "probability of the greedy policy within 200 steps (best possible 0.9132, best stationary "
      "about 0.894).";
  std::vector<DynaRun> runs;
  for (std::size_t k = 0; k < agents.size(); ++k) {
    DynaRunConfig c = base;
    c.agent = agents[k];
    runs.push_back(run_dyna(c));
    if (s.progress) s.progress(static_cast<int>(k + 1), static_cast<int>(agents.size()));
  }
  CsvTable curves;
  curves.header = {"episode"};
  for (const auto& a : agents) curves.header.push_back("greedy_success_" + a);
  for (int ep = 0; ep < base.episodes; ++ep) {
    std::vector<double> row{double(ep + 1)};
    for (const DynaRun& r : runs) {
      std::vector<std::optional<double>> g;
      for (const auto& t : r.results) g.push_back(t.episodes[std::size_t(ep)].greedy_success);
      row.push_back(median_or_never(g).value_or(0.0));
    }
    curves.rows.push_back(std::move(row));
  }
  CsvTable sum;
  sum.header = {"final_success_median", "final_success_q1", "final_success_q3", "n1_median",
                "total_updates",        "wall_seconds"};
  for (std::size_t k = 0; k < agents.size(); ++k) {
    std::vector<std::optional<double>> f;
    for (const auto& t : runs[k].results) f.push_back(t.episodes.back().greedy_success);
    sum.labels.push_back(agents[k]);
    sum.rows.push_back(
        {runs[k].summary.final_success_probability_median, nan_if_never(quantile_or_never(f, 0.25)),
         nan_if_never(quantile_or_never(f, 0.75)), nan_if_never(runs[k].summary.n1_median),
         double(runs[k].summary.total_updates), runs[k].summary.wall_seconds});
  }
  e.tables.push_back({"", std::move(curves)});
  e.tables.push_back({"summary", std::move(sum)});
  return e;
}

DynaExperiment dyna_improvements_experiment(const DynaExperimentSettings& s) {
  DynaRunConfig base;
  base.map = "8x8";
  base.slippery = false;
  base.agent = "dyna";
  base.planning = 10;
  base.explore = "epsilon";
  base.episodes = s.quick ? 300 : 1000;
  base.seeds = s.quick ? 5 : 20;
  base.threads = s.threads;
  struct Variant {
    std::string label;  // no commas: it is a CSV cell
    std::function<void(DynaRunConfig&)> change;
  };
  Schedule grow;
  grow.shape = ScheduleShape::Linear;
  grow.start = 0.0;
  grow.end = 50.0;
  grow.time = 200.0;
  Schedule shrink;
  shrink.shape = ScheduleShape::Exponential;
  shrink.start = 50.0;
  shrink.end = 5.0;
  shrink.time = 100.0;
  const std::vector<Variant> variants{
      {"dyna (plain)", [](DynaRunConfig&) {}},
      {"q (n = 0)", [](DynaRunConfig& c) { c.agent = "q"; }},
      {"baseline Q0 = 0.5", [](DynaRunConfig& c) { c.initial_q = 0.5; }},
      {"optimistic (greedy Q0 = 1)", [](DynaRunConfig& c) { c.explore = "optimistic"; }},
      {"epsilon-linear", [](DynaRunConfig& c) { c.explore = "epsilon-linear"; }},
      {"epsilon-exp", [](DynaRunConfig& c) { c.explore = "epsilon-exp"; }},
      {"epsilon-inverse-step", [](DynaRunConfig& c) { c.explore = "epsilon-inverse-step"; }},
      {"boltzmann", [](DynaRunConfig& c) { c.explore = "boltzmann"; }},
      {"ucb", [](DynaRunConfig& c) { c.explore = "ucb"; }},
      {"n grows 0 to 50", [grow](DynaRunConfig& c) { c.planning_schedule = grow; }},
      {"n shrinks 50 to 5", [shrink](DynaRunConfig& c) { c.planning_schedule = shrink; }},
      {"potential shaping", [](DynaRunConfig& c) { c.shaping = "potential"; }},
      {"hole penalty (changes task)", [](DynaRunConfig& c) { c.shaping = "hole-penalty"; }},
      {"step penalty (changes task)", [](DynaRunConfig& c) { c.shaping = "step-penalty"; }},
      {"ps", [](DynaRunConfig& c) { c.agent = "ps"; }},
      {"ps optimistic",
       [](DynaRunConfig& c) {
         c.agent = "ps";
         c.explore = "optimistic";
       }},
  };
  DynaExperiment e;
  e.name = "dyna-improvements";
  e.question =
      "How does each improvement compare with plain Dyna-Q (n = 10, epsilon 0.1, Q0 = 0) on the "
      "non-slippery 8x8: a Q baseline, epsilon schedules, Boltzmann, a count bonus, optimism, n "
      "over time, reward shaping, prioritized sweeping? Medians over " +
      std::to_string(base.seeds) + " seeds x " + std::to_string(base.episodes) + " episodes.";
  CsvTable t;
  t.header = {"changes_task",
              "n1_median",
              "n2_median",
              "first_optimal_median",
              "updates_to_optimal_median",
              "optimal_seeds",
              "final_success_median",
              "wall_seconds"};
  for (std::size_t k = 0; k < variants.size(); ++k) {
    DynaRunConfig c = base;
    variants[k].change(c);
    const DynaRun r = run_dyna(c);
    const DynaSummary& m = r.summary;
    t.labels.push_back(variants[k].label);
    t.rows.push_back({m.shaping_changes_task ? 1.0 : 0.0, nan_if_never(m.n1_median),
                      nan_if_never(m.n2_median), nan_if_never(m.first_optimal_episode_median),
                      nan_if_never(m.updates_to_optimal_median), double(m.optimal_reached),
                      m.final_success_probability_median, m.wall_seconds});
    if (s.progress) s.progress(static_cast<int>(k + 1), static_cast<int>(variants.size()));
  }
  e.tables.push_back({"", std::move(t)});
  return e;
}

}  // namespace lookahead::rl::detail
