// dyna-changing-maze: Sutton & Barto Figures 8.4 and 8.5. Dyna-Q against
// Dyna-Q+ (kappa 1e-3, alpha 1) on the blocking maze (3000 steps, n = 10, key
// blocking_planning) and the shortcut maze (6000 steps, n = 50, key
// shortcut_planning), 20 / 10 / 3 runs (full / quick / tiny). Tables ""
// (blocking) and "shortcut": mean cumulative reward every 20 steps; table
// "summary": rewards before and after the change and the runs that took the
// new shortest path.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

// One run of `steps` real steps (episodes restart at the goal): the
// cumulative reward after every step and when the agent first used the new
// layout's shortest path (within 2 steps) after the change.
struct StepRun {
  std::vector<double> cumulative;
  std::optional<double> adapted_step;  // steps after the change until then
  bool greedy_on_new_path = false;     // the final greedy policy's path is the new shortest
};

StepRun run_steps(const GridMazeEnv& proto, tabular::TabularAgent& agent, int steps,
                  std::uint64_t seed, const tabular::TabularMdp& after, int after_shortest) {
  GridMazeEnv env = proto;
  const int change = proto.change()->at_step;
  StepRun out;
  out.cumulative.reserve(static_cast<std::size_t>(steps));
  double total = 0.0;
  int episode = 0;
  int s = static_cast<int>(env.reset(tabular::derived_seed(seed, std::uint64_t(episode)))(0));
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
      s = static_cast<int>(env.reset(tabular::derived_seed(seed, std::uint64_t(++episode)))(0));
      length = 0;
    }
  }
  out.greedy_on_new_path =
      tabular::policy_success_probability(after, agent.greedy_policy(), after_shortest) > 0.5;
  return out;
}

struct Setup {
  std::string maze;
  int steps;
  int n;
};

// Mean rewards of Dyna-Q (index 0) and Dyna-Q+ (1) on one maze.
struct Outcome {
  int change = 0;
  std::vector<double> at_change, final_reward, on_new, adapted;
  /// Per agent and run: rewards collected after the change.
  std::vector<std::vector<double>> after_runs;
};

Finding maze_finding(const Setup& setup, const Outcome& o, int runs) {
  const bool blocking = setup.maze == "blocking-maze";
  const std::string m = blocking ? "blocking" : "shortcut";
  FindingBuilder f;
  const double after_q = o.final_reward[0] - o.at_change[0];
  const double after_plus = o.final_reward[1] - o.at_change[1];
  if (blocking) {
    f << "Blocking maze: after the short path closes at step " << f.num("change_" + m, o.change)
      << ", Dyna-Q+ collects " << f.num("after_plus_" + m, after_plus) << " rewards against "
      << f.num("after_q_" + m, after_q) << " for Dyna-Q (mean over " << f.num("runs", runs)
      << " runs) and ends " << f.num("lead_" + m, o.final_reward[1] - o.final_reward[0])
      << " ahead; " << f.num("adapted_plus_percent_" + m, 100 * o.adapted[1])
      << "% of its runs and " << f.num("adapted_q_percent_" + m, 100 * o.adapted[0])
      << "% of Dyna-Q's completed the new path.";
    f.add(mean_difference("after_lead", "rewards after the change, Dyna-Q+ minus Dyna-Q",
                          o.after_runs[1], o.after_runs[0]));
    return f.judged("dyna-plus-blocking");
  }
  f << "Shortcut maze: at the end " << f.num("plus_greedy_percent_" + m, 100 * o.on_new[1])
    << "% of the Dyna-Q+ runs have a greedy policy through the shortcut, against "
    << f.num("q_greedy_percent_" + m, 100 * o.on_new[0]) << "% for Dyna-Q; after the shortcut "
    << "opens at step " << f.num("change_" + m, o.change) << " Dyna-Q+ collects "
    << f.num("after_plus_" + m, after_plus) << " rewards against " << f.num("after_q_" + m, after_q)
    << " and ends " << f.num("lead_" + m, o.final_reward[1] - o.final_reward[0]) << " ahead.";
  // Dyna-Q+ takes the shortcut more often (proportions over the runs) and
  // collects more after it opens.
  const auto pse = [runs](double p) { return std::sqrt(std::max(0.0, p * (1 - p)) / runs); };
  f.add({.name = "shortcut_share_lead",
         .what = "the share of runs through the shortcut, Dyna-Q+ minus Dyna-Q",
         .effect = o.on_new[1] - o.on_new[0],
         .standard_error = std::hypot(pse(o.on_new[1]), pse(o.on_new[0])),
         .n = runs});
  f.add(mean_difference("after_lead", "rewards after the change, Dyna-Q+ minus Dyna-Q",
                        o.after_runs[1], o.after_runs[0]));
  return f.judged("dyna-plus-shortcut");
}

ExperimentResult run(const ExperimentSettings& s) {
  const int runs = s.seeds_or(by_profile(s, 3, 10, 20));
  // Figures 8.4 and 8.5's horizons; n as in a well-known reimplementation.
  const std::vector<Setup> setups{
      {"blocking-maze", 3000, static_cast<int>(s.number("blocking_planning", 10))},
      {"shortcut-maze", 6000, static_cast<int>(s.number("shortcut_planning", 50))}};
  const double kappa = 1e-3;
  const int stride = 20;  // rows of the curves table
  ExperimentResult e;
  CsvTable summary;
  summary.header = {"change_step",         "reward_at_change",   "reward_final",
                    "reward_after_change", "greedy_on_new_path", "adapted_fraction",
                    "adapted_steps_median"};
  int done = 0;
  for (const Setup& setup : setups) {
    const GridMazeEnv proto = make_maze(setup.maze);
    const GridMazeEnv after_env(proto.change()->layout);
    const tabular::TabularMdp after =
        tabular::TabularMdp::from_environment(after_env, after_env.num_states());
    const int after_shortest = proto.change()->layout.shortest_path().value();
    std::vector<std::vector<StepRun>> results(2, std::vector<StepRun>(std::size_t(runs)));
    for (int plus = 0; plus < 2; ++plus) {
      parallel_for(runs, s.threads, [&](int i) {
        const auto seed = s.seed + static_cast<std::uint64_t>(i);
        tabular::DynaQOptions o = dyna_common::textbook_dyna(setup.n, 1.0);
        if (plus == 1) o.kappa = kappa;
        tabular::DynaQAgent agent(proto.num_states(), proto.num_actions(), o, seed);
        results[std::size_t(plus)][std::size_t(i)] =
            run_steps(proto, agent, setup.steps, seed, after, after_shortest);
      });
      s.report_progress(++done, 2 * static_cast<int>(setups.size()));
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
    Outcome o;
    o.change = proto.change()->at_step;
    for (int plus = 0; plus < 2; ++plus) {
      const auto p = std::size_t(plus);
      std::vector<std::optional<double>> steps;
      double on = 0.0, ad = 0.0;
      for (const StepRun& r : results[p]) {
        on += r.greedy_on_new_path ? 1.0 : 0.0;
        ad += r.adapted_step ? 1.0 : 0.0;
        steps.push_back(r.adapted_step);
      }
      o.at_change.push_back(mean[p][std::size_t(o.change - 1)]);
      o.after_runs.emplace_back();
      for (const StepRun& r : results[p])
        o.after_runs.back().push_back(r.cumulative.back() -
                                      r.cumulative[std::size_t(o.change - 1)]);
      o.final_reward.push_back(mean[p].back());
      o.on_new.push_back(on / runs);
      o.adapted.push_back(ad / runs);
      summary.labels.push_back(setup.maze + (plus ? " dyna-q+" : " dyna-q"));
      summary.rows.push_back({double(o.change), o.at_change[p], o.final_reward[p],
                              o.final_reward[p] - o.at_change[p], o.on_new[p], o.adapted[p],
                              dyna_common::nan_if_never(tabular::median_or_never(steps))});
    }
    e.findings.push_back(maze_finding(setup, o, runs));
    e.tables.push_back({setup.maze == "blocking-maze" ? "" : "shortcut",
                        setup.maze + ": mean cumulative reward against time step (n = " +
                            std::to_string(setup.n) + ", " + std::to_string(setup.steps) +
                            " steps, mean over " + std::to_string(runs) + " runs)",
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

Panel reward_panel() {
  using dyna_common::series;
  return {"time step",
          "cumulative reward",
          {series("step", "dyna_q", "Dyna-Q", Series::Style::Lines),
           series("step", "dyna_q_plus", "Dyna-Q+", Series::Style::Lines)}};
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "dyna-changing-maze";
  s.family = "dyna";
  s.title =
      "Sutton & Barto Figures 8.4 and 8.5: cumulative reward of Dyna-Q and Dyna-Q+ (kappa 1e-3) "
      "on the blocking maze (the short path closes after 1000 steps; n = 10 unless set, 3000 "
      "steps) and the shortcut maze (a shorter path opens after 3000 steps; n = 50 unless set, "
      "6000 steps), alpha 1, gamma 0.95, epsilon 0.1, mean over 20 runs (quick 10, tiny 3). Does "
      "Dyna-Q+ find the shortcut, and by how much does it lead?";
  s.questions = {"2.5"};
  s.params = {{"blocking_planning", "planning steps n on the blocking maze", 0, 1000, true, false},
              {"shortcut_planning", "planning steps n on the shortcut maze", 0, 1000, true, false}};
  s.figures = {
      {"",
       "Blocking maze (Sutton & Barto Figure 8.4): cumulative reward, mean over runs",
       {reward_panel()}},
      {"shortcut",
       "Shortcut maze (Sutton & Barto Figure 8.5): cumulative reward, mean over runs",
       {reward_panel()}},
      {"summary",
       "Changing mazes: rewards after the change and runs on the new shortest path",
       {dyna_common::labelled_panel("reward_after_change", "rewards after the change"),
        dyna_common::labelled_panel("greedy_on_new_path", "runs whose greedy path is shortest")}}};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
