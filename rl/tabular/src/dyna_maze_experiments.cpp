// The Dyna-Q experiments on Sutton & Barto's chapter 8 mazes: Figure 8.2
// (dyna-maze), Example 8.4 (dyna-ps-maze) and Figures 8.4/8.5
// (dyna-changing-maze), each with findings generated from its numbers.
#include <cmath>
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

#include "dyna_experiments.hpp"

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

// Real steps until the first optimal episode (nullopt if never).
std::vector<std::optional<double>> steps_to_optimal(const std::vector<TrainingResult>& rs) {
  std::vector<std::optional<double>> out;
  for (const auto& r : rs) {
    if (!r.first_optimal_episode) {
      out.push_back(std::nullopt);
      continue;
    }
    double steps = 0.0;
    for (int ep = 0; ep < *r.first_optimal_episode; ++ep)
      steps += r.episodes[std::size_t(ep)].steps;
    out.push_back(steps);
  }
  return out;
}

std::string num_or_never(FindingBuilder& f, const std::string& name, double v) {
  return std::isnan(v) ? std::string("never") : f.num(name, v);
}

}  // namespace

ExperimentResult dyna_maze_experiment(const ExperimentSettings& s) {
  const std::vector<int> budgets{0, 5, 50};
  const std::vector<double> book{25, 5, 3};  // read off Figure 8.2
  const int runs = seeds_for(s, 5, 30, 30);
  const int episodes = static_cast<int>(s.number("episodes", 50));
  const Maze maze = load_maze("dyna-maze");
  // "Near-optimal" as a number: mean steps within 25% of the shortest path
  // (epsilon 0.1 keeps even the optimal policy's mean near 16, not 14).
  const double near = 1.25 * maze.shortest;

  std::vector<std::vector<TrainingResult>> results(budgets.size());
  for (std::size_t k = 0; k < budgets.size(); ++k) {
    results[k].resize(static_cast<std::size_t>(runs));
    parallel_for(runs, s.threads, [&](int i) {
      const auto seed = s.seed + static_cast<std::uint64_t>(i);
      DynaQAgent agent(maze.mdp.num_states(), maze.mdp.num_actions(),
                       textbook_dyna(budgets[k], 0.1), seed);
      results[k][static_cast<std::size_t>(i)] = train_on_maze(maze, agent, episodes, seed, false);
    });
    if (s.progress) s.progress(static_cast<int>(k + 1), static_cast<int>(budgets.size()));
  }

  ExperimentResult e;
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
  std::vector<double> near_ep(budgets.size());
  for (std::size_t k = 0; k < budgets.size(); ++k) {
    // The first episode whose mean steps are near-optimal.
    int first_near = -1;
    for (int ep = 0; ep < episodes && first_near < 0; ++ep)
      if (mean_steps[k][std::size_t(ep)] <= near) first_near = ep + 1;
    near_ep[k] = first_near > 0 ? double(first_near) : std::nan("");
    std::vector<std::optional<double>> opt;
    for (const auto& r : results[k]) opt.push_back(as_double(r.first_optimal_episode));
    double tail = 0.0;
    for (int ep = episodes - 10; ep < episodes; ++ep) tail += mean_steps[k][std::size_t(ep)];
    per_n.rows.push_back(
        {double(budgets[k]), near_ep[k], book[k], nan_if_never(median_or_never(opt)),
         nan_if_never(quantile_or_never(opt, 0.25)), nan_if_never(quantile_or_never(opt, 0.75)),
         mean_steps[k][0], mean_steps[k][1], tail / 10.0});
  }
  {
    FindingBuilder f;
    f << "Mean steps per episode are within 25% of the 14-step path from episode "
      << num_or_never(f, "near_optimal_n0", near_ep[0]) << " (n = 0), "
      << num_or_never(f, "near_optimal_n5", near_ep[1]) << " (n = 5) and "
      << num_or_never(f, "near_optimal_n50", near_ep[2])
      << " (n = 50); the book reads about 25, 5 and 3 off Figure 8.2.";
    bool close = true;
    for (std::size_t k = 0; k < budgets.size(); ++k)
      close = close && !std::isnan(near_ep[k]) && near_ep[k] <= 2 * book[k] + 2 &&
              near_ep[k] >= 0.5 * book[k] - 2;
    const bool ordered = !std::isnan(near_ep[0]) && !std::isnan(near_ep[1]) &&
                         !std::isnan(near_ep[2]) && near_ep[2] <= near_ep[1] &&
                         near_ep[1] < near_ep[0];
    e.findings.push_back(f.done(close     ? "confirms"
                                : ordered ? "partly"
                                          : "refutes",
                                "Figure 8.2: near-optimal after ~25 (n=0), ~5 (n=5), ~3 (n=50) "
                                "episodes"));
  }
  {
    FindingBuilder f;
    f << "The first episode takes " << f.num("steps_ep1_n0", mean_steps[0][0])
      << " steps for n = 0 and " << f.num("steps_ep1_n50", mean_steps[2][0])
      << " for n = 50 (Q is 0 until the first goal and acting has its own random stream); the "
      << "second takes " << f.num("steps_ep2_n0", mean_steps[0][1]) << " against "
      << f.num("steps_ep2_n50", mean_steps[2][1]) << ", a factor "
      << f.num("episode2_ratio", mean_steps[0][1] / mean_steps[2][1]) << " where n + 1 = 51.";
    const double ratio = mean_steps[0][1] / mean_steps[2][1];
    e.findings.push_back(f.done(ratio >= 0.5 * 51 ? "confirms"
                                : ratio > 2       ? "partly"
                                                  : "refutes",
                                "sample efficiency improves roughly by (n+1)"));
  }
  e.tables.push_back({"", "per episode: mean steps and the fraction of runs with a 14-step policy",
                      std::move(curves)});
  e.tables.push_back(
      {"n", "per n: first near-optimal episode (ours and the book's), steps", std::move(per_n)});
  return e;
}

ExperimentResult dyna_ps_maze_experiment(const ExperimentSettings& s) {
  const int max_k = static_cast<int>(s.number("max_k", by_profile(s, 2, 3, 5)));
  const int seeds = seeds_for(s, 2, 5, 10);
  const int n = 5;
  // alpha 0.1 is the chapter's, 0.5 a well-known reimplementation's, 1 is
  // exact on a deterministic maze.
  const std::vector<double> alphas{0.1, 0.5, 1.0};
  ExperimentResult e;
  e.name = "dyna-ps-maze";
  e.question =
      "Sutton & Barto Example 8.4: value updates until the greedy policy reaches the goal within "
      "20% of the shortest path, Dyna-Q against prioritized sweeping (both n = 5, alpha 0.1, 0.5 "
      "and 1, gamma 0.95, epsilon 0.1, theta 1e-4), on the Dyna maze with each cell replaced by "
      "k x k cells; median over " +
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
              "ps_optimal_seeds",
              "dyna_steps_median",
              "ps_steps_median",
              "ps_updates_per_step"};
  int done = 0;
  for (const double alpha : alphas)
    for (int k = 1; k <= max_k; ++k) {
      const Maze maze = load_maze("dyna-maze-k" + std::to_string(k));
      const int episodes = 1000;
      std::vector<TrainingResult> dyna(static_cast<std::size_t>(seeds));
      std::vector<TrainingResult> ps(static_cast<std::size_t>(seeds));
      parallel_for(seeds, s.threads, [&](int i) {
        const auto seed = s.seed + static_cast<std::uint64_t>(i);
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
      const auto ds = steps_to_optimal(dyna);
      const auto pst = steps_to_optimal(ps);
      const auto dm = median_or_never(du);
      const auto pm = median_or_never(pu);
      // Planning budget used: PS's updates per real step over the whole run.
      std::vector<std::optional<double>> per_step;
      for (const auto& r : ps) {
        double steps = 0.0;
        for (const auto& ep : r.episodes) steps += ep.steps;
        per_step.push_back(double(r.episodes.back().cumulative_updates) / std::max(steps, 1.0));
      }
      int d_ok = 0;
      int p_ok = 0;
      for (const auto& v : du) d_ok += v ? 1 : 0;
      for (const auto& v : pu) p_ok += v ? 1 : 0;
      t.rows.push_back(
          {alpha, double(k), double(maze.mdp.num_states()), double(maze.shortest), nan_if_never(dm),
           nan_if_never(quantile_or_never(du, 0.25)), nan_if_never(quantile_or_never(du, 0.75)),
           nan_if_never(pm), nan_if_never(quantile_or_never(pu, 0.25)),
           nan_if_never(quantile_or_never(pu, 0.75)), dm && pm ? *dm / *pm : std::nan(""),
           double(d_ok), double(p_ok), nan_if_never(median_or_never(ds)),
           nan_if_never(median_or_never(pst)), nan_if_never(median_or_never(per_step))});
    }
  // Findings per alpha: the range of the ratio of medians over k.
  const auto alpha_col = t.column_values("alpha");
  const auto ratio_col = t.column_values("ratio");
  const auto per_step_col = t.column_values("ps_updates_per_step");
  const auto dsteps = t.column_values("dyna_steps_median");
  const auto psteps = t.column_values("ps_steps_median");
  for (const double alpha : alphas) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0, used = 0.0, steps_ratio = 0.0;
    int rows = 0, missing = 0;
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      if (alpha_col[r] != alpha) continue;
      if (std::isnan(ratio_col[r])) {
        ++missing;
        continue;
      }
      lo = std::min(lo, ratio_col[r]);
      hi = std::max(hi, ratio_col[r]);
      used += per_step_col[r];
      steps_ratio += dsteps[r] / psteps[r];
      ++rows;
    }
    FindingBuilder f;
    const std::string a = format_quoted(alpha);
    if (rows == 0) {
      f << "With alpha " << f.num("alpha", alpha)
        << " more than half the seeds never reached a near-shortest policy for one of the agents.";
      e.findings.push_back(f.done("refutes",
                                  "prioritized sweeping needs 5 to 10 times fewer "
                                  "updates than Dyna-Q (Example 8.4)"));
      continue;
    }
    f << "With alpha " << f.num("alpha", alpha) << " Dyna-Q needs " << f.num("ratio_min_a" + a, lo)
      << " to " << f.num("ratio_max_a" + a, hi)
      << " times the value updates of prioritized sweeping over k = 1.." << f.num("max_k", max_k);
    if (missing > 0) f << " (" << f.num("sizes_missing_a" + a, missing) << " sizes undecided)";
    f << "; prioritized sweeping uses " << f.num("ps_updates_per_step_a" + a, used / rows)
      << " of its 5 updates per real step, and Dyna-Q's real steps to get there are "
      << f.num("steps_ratio_a" + a, steps_ratio / rows) << " times its (mean over k).";
    if (steps_ratio / rows < 1.0) {
      f << " Each backup removes only " << f.num("removed_a" + a, alpha)
        << " of a pair's error, so the largest errors stay near the goal and the queue re-backs "
           "them, while the frontier pairs that would turn the greedy policy wait at small "
           "priorities; uniform Dyna-Q extends the frontier regardless.";
    }
    const std::string v = lo >= 5.0 ? "confirms" : hi > 1.0 ? "partly" : "refutes";
    e.findings.push_back(
        f.done(v,
               "prioritized sweeping needs 5 to 10 times fewer updates than Dyna-Q (Example "
               "8.4)"));
  }
  e.tables.push_back(
      {"", "per (alpha, k): value updates and real steps to a near-shortest policy, and the ratio",
       std::move(t)});
  return e;
}

namespace {

// One run of `steps` real steps (episodes restart at the goal): the
// cumulative reward after every step and when the agent first used the new
// layout's shortest path (within 2 steps) after the change.
struct StepRun {
  std::vector<double> cumulative;
  std::optional<double> adapted_step;  ///< steps after the change until then
  bool greedy_on_new_path = false;     ///< the final greedy policy's path is the new shortest
};

StepRun run_steps(const GridMazeEnv& proto, TabularAgent& agent, int steps, std::uint64_t seed,
                  const TabularMdp& after, int after_shortest) {
  GridMazeEnv env = proto;
  const int change = proto.change()->at_step;
  StepRun out;
  out.cumulative.reserve(static_cast<std::size_t>(steps));
  double total = 0.0;
  int episode = 0;
  int s = static_cast<int>(env.reset(derived_seed(seed, std::uint64_t(episode)))(0));
  int length = 0;
  Vec action(1);
  for (int t = 1; t <= steps; ++t) {
    const int a = agent.act(s);
    action(0) = a;
    const Step step = env.step(action);
    const int next = static_cast<int>(step.observation(0));
    agent.observe({s, a, step.reward, next, step.terminated});
    total += step.reward;
    out.cumulative.push_back(total);
    ++length;
    s = next;
    if (step.terminated) {
      const int started = t - length;
      if (!out.adapted_step && started >= change && length <= after_shortest + 2)
        out.adapted_step = double(t - change);
      agent.end_episode();
      s = static_cast<int>(env.reset(derived_seed(seed, std::uint64_t(++episode)))(0));
      length = 0;
    }
  }
  out.greedy_on_new_path =
      policy_success_probability(after, agent.greedy_policy(), after_shortest) > 0.5;
  return out;
}

}  // namespace

ExperimentResult dyna_changing_maze_experiment(const ExperimentSettings& s) {
  const int runs = seeds_for(s, 3, 10, 20);
  struct Setup {
    std::string maze;
    int steps;
    int n;
  };
  // Figures 8.4 and 8.5's horizons; n as in a well-known reimplementation.
  const std::vector<Setup> setups{
      {"blocking-maze", 3000, static_cast<int>(s.number("blocking_planning", 10))},
      {"shortcut-maze", 6000, static_cast<int>(s.number("shortcut_planning", 50))}};
  const double kappa = 1e-3;
  const int stride = 20;  // rows of the curves table
  ExperimentResult e;
  e.name = "dyna-changing-maze";
  e.question =
      "Sutton & Barto Figures 8.4 and 8.5: cumulative reward of Dyna-Q and Dyna-Q+ (kappa 1e-3) "
      "on the blocking maze (the short path closes after 1000 steps; n = " +
      std::to_string(setups[0].n) +
      ", 3000 steps) and the "
      "shortcut maze (a shorter path opens after 3000 steps; n = " +
      std::to_string(setups[1].n) +
      ", 6000 steps), alpha 1, "
      "gamma 0.95, epsilon 0.1, mean over " +
      std::to_string(runs) + " runs. Does Dyna-Q+ find the shortcut, and by how much does it lead?";
  CsvTable summary;
  summary.header = {"change_step",         "reward_at_change",   "reward_final",
                    "reward_after_change", "greedy_on_new_path", "adapted_fraction",
                    "adapted_steps_median"};
  int done = 0;
  for (const Setup& setup : setups) {
    const GridMazeEnv proto = make_maze(setup.maze);
    const GridMazeEnv after_env(proto.change()->layout);
    const TabularMdp after = TabularMdp::from_environment(after_env, after_env.num_states());
    const int after_shortest = proto.change()->layout.shortest_path().value();
    std::vector<std::vector<StepRun>> results(2, std::vector<StepRun>(std::size_t(runs)));
    for (int plus = 0; plus < 2; ++plus) {
      parallel_for(runs, s.threads, [&](int i) {
        const auto seed = s.seed + static_cast<std::uint64_t>(i);
        DynaQOptions o = textbook_dyna(setup.n, 1.0);
        if (plus == 1) o.kappa = kappa;
        DynaQAgent agent(proto.num_states(), proto.num_actions(), o, seed);
        results[std::size_t(plus)][std::size_t(i)] =
            run_steps(proto, agent, setup.steps, seed, after, after_shortest);
      });
      if (s.progress) s.progress(++done, 2 * static_cast<int>(setups.size()));
    }
    CsvTable curves;
    curves.header = {"step", "dyna_q", "dyna_q_plus"};
    std::vector<std::vector<double>> mean(2, std::vector<double>(std::size_t(setup.steps), 0.0));
    for (int plus = 0; plus < 2; ++plus)
      for (const StepRun& r : results[std::size_t(plus)])
        for (int t = 0; t < setup.steps; ++t)
          mean[std::size_t(plus)][std::size_t(t)] += r.cumulative[std::size_t(t)] / runs;
    for (int t = stride; t <= setup.steps; t += stride)
      curves.rows.push_back({double(t), mean[0][std::size_t(t - 1)], mean[1][std::size_t(t - 1)]});
    const int change = proto.change()->at_step;
    std::vector<double> at_change(2), final_reward(2), on_new(2), adapted(2), adapted_median(2);
    for (int plus = 0; plus < 2; ++plus) {
      const auto& rs = results[std::size_t(plus)];
      at_change[std::size_t(plus)] = mean[std::size_t(plus)][std::size_t(change - 1)];
      final_reward[std::size_t(plus)] = mean[std::size_t(plus)].back();
      std::vector<std::optional<double>> steps;
      double on = 0.0, ad = 0.0;
      for (const StepRun& r : rs) {
        on += r.greedy_on_new_path ? 1.0 : 0.0;
        ad += r.adapted_step ? 1.0 : 0.0;
        steps.push_back(r.adapted_step);
      }
      on_new[std::size_t(plus)] = on / runs;
      adapted[std::size_t(plus)] = ad / runs;
      adapted_median[std::size_t(plus)] = nan_if_never(median_or_never(steps));
      summary.labels.push_back(setup.maze + (plus ? " dyna-q+" : " dyna-q"));
      summary.rows.push_back({double(change), at_change[std::size_t(plus)],
                              final_reward[std::size_t(plus)],
                              final_reward[std::size_t(plus)] - at_change[std::size_t(plus)],
                              on_new[std::size_t(plus)], adapted[std::size_t(plus)],
                              adapted_median[std::size_t(plus)]});
    }
    const bool blocking = setup.maze == "blocking-maze";
    const std::string m = blocking ? "blocking" : "shortcut";
    FindingBuilder f;
    const double after_q = final_reward[0] - at_change[0];
    const double after_plus = final_reward[1] - at_change[1];
    if (blocking) {
      f << "Blocking maze: after the short path closes at step " << f.num("change_" + m, change)
        << ", Dyna-Q+ collects " << f.num("after_plus_" + m, after_plus) << " rewards against "
        << f.num("after_q_" + m, after_q) << " for Dyna-Q (mean over " << f.num("runs", runs)
        << " runs) and ends " << f.num("lead_" + m, final_reward[1] - final_reward[0]) << " ahead; "
        << f.num("adapted_plus_percent_" + m, 100 * adapted[1]) << "% of its runs and "
        << f.num("adapted_q_percent_" + m, 100 * adapted[0])
        << "% of Dyna-Q's completed the new path.";
      e.findings.push_back(f.done(after_plus > 1.05 * after_q ? "confirms"
                                  : after_plus >= after_q     ? "partly"
                                                              : "refutes",
                                  "Dyna-Q+ recovers faster when the path is blocked (Figure 8.4)"));
    } else {
      f << "Shortcut maze: at the end " << f.num("plus_greedy_percent_" + m, 100 * on_new[1])
        << "% of the Dyna-Q+ runs have a greedy policy through the shortcut, against "
        << f.num("q_greedy_percent_" + m, 100 * on_new[0]) << "% for Dyna-Q; after the shortcut "
        << "opens at step " << f.num("change_" + m, change) << " Dyna-Q+ collects "
        << f.num("after_plus_" + m, after_plus) << " rewards against "
        << f.num("after_q_" + m, after_q) << " and ends "
        << f.num("lead_" + m, final_reward[1] - final_reward[0]) << " ahead.";
      const bool found = on_new[1] >= 0.5;
      const bool q_misses = on_new[0] <= 0.2;
      e.findings.push_back(f.done(found && q_misses && after_plus > after_q ? "confirms"
                                  : on_new[1] > on_new[0]                   ? "partly"
                                                                            : "refutes",
                                  "Dyna-Q+ finds the shortcut and Dyna-Q does not (Figure 8.5)"));
    }
    e.tables.push_back({blocking ? "" : "shortcut",
                        setup.maze + ": mean cumulative reward against time step",
                        std::move(curves)});
  }
  {
    const auto before = summary.column_values("reward_at_change");
    FindingBuilder f;
    const bool costs = before[1] < before[0] || before[3] < before[2];
    f << (costs ? "Before any change Dyna-Q+'s exploration costs rewards: "
                : "Before any change Dyna-Q+'s bonus costs nothing here, it even leads (the bonus "
                  "also speeds up the first exploration): ")
      << f.num("before_plus_blocking", before[1]) << " against "
      << f.num("before_q_blocking", before[0]) << " rewards on the blocking maze and "
      << f.num("before_plus_shortcut", before[3]) << " against "
      << f.num("before_q_shortcut", before[2]) << " on the shortcut maze.";
    e.findings.push_back(f.done());
  }
  e.tables.push_back({"summary",
                      "per maze and agent: rewards before and after the change, "
                      "runs on the new shortest path",
                      std::move(summary)});
  return e;
}

}  // namespace lookahead::rl::detail
