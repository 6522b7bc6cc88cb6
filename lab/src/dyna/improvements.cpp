// dyna-improvements: each improvement against plain Dyna-Q (n = 10 (key
// planning), epsilon 0.1, Q0 = 0) on the non-slippery 8x8, episodes (key
// episodes) x seeds 1000 x 20 / 1000 x 20 / 800 x 5 (full / quick / tiny): a Q
// baseline, epsilon schedules, Boltzmann, the count bonus, optimism, n over
// time (by episode and by model confidence), shaping and prioritized
// sweeping. One labelled row per variant: N1, N2, first optimal episode,
// updates to optimal (all; those that changed a value; both from the first
// goal on), optimal seeds.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/rl/tabular/exploration.hpp>
#include <lookahead/rl/tabular/shaping.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using dyna_common::nan_if_never;
using dyna_common::num_or_never;
using dyna_common::optional_of;

constexpr double inf = std::numeric_limits<double>::infinity();

// A median that never came (more than half the seeds) as +inf.
double val(const std::optional<double>& v) {
  return v.value_or(inf);
}

std::vector<dyna_common::Variant> variants() {
  tabular::Schedule grow;
  grow.shape = tabular::ScheduleShape::Linear;
  grow.start = 0.0;
  grow.end = 50.0;
  grow.time = 200.0;
  tabular::Schedule shrink;
  shrink.shape = tabular::ScheduleShape::Exponential;
  shrink.start = 50.0;
  shrink.end = 5.0;
  shrink.time = 100.0;
  tabular::ConfidencePlanning confidence;
  confidence.min_steps = 0;
  confidence.max_steps = 10;
  confidence.confirmations = 3;
  using C = tabular::DynaRunConfig;
  return {
      {"dyna (plain)", [](C&) {}},
      {"q (n = 0)", [](C& c) { c.agent = tabular::DynaAgent::QLearning; }},
      {"baseline Q0 = 0.5", [](C& c) { c.initial_q = 0.5; }},
      {"optimistic (greedy Q0 = 1)", [](C& c) { c.explore = "optimistic"; }},
      {"epsilon-linear", [](C& c) { c.explore = "epsilon-linear"; }},
      {"epsilon-exp", [](C& c) { c.explore = "epsilon-exp"; }},
      {"epsilon-inverse-step", [](C& c) { c.explore = "epsilon-inverse-step"; }},
      {"boltzmann", [](C& c) { c.explore = "boltzmann"; }},
      {"ucb", [](C& c) { c.explore = "ucb"; }},
      {"n grows 0 to 50", [grow](C& c) { c.planning_schedule = grow; }},
      {"n shrinks 50 to 5", [shrink](C& c) { c.planning_schedule = shrink; }},
      {"n by model confidence 0 to 10", [confidence](C& c) { c.planning_confidence = confidence; }},
      {"potential shaping", [](C& c) { c.shaping = tabular::ShapingKind::Potential; }},
      {"potential shaping by grid distance (blind to holes)",
       [](C& c) { c.shaping = tabular::ShapingKind::PotentialGrid; }},
      {"hole penalty (changes task)", [](C& c) { c.shaping = tabular::ShapingKind::HolePenalty; }},
      {"step penalty (changes task)", [](C& c) { c.shaping = tabular::ShapingKind::StepPenalty; }},
      {"notebook reward (changes task)",
       [](C& c) { c.shaping = tabular::ShapingKind::StepTerminal; }},
      {"ps", [](C& c) { c.agent = tabular::DynaAgent::PrioritizedSweeping; }},
      {"ps optimistic",
       [](C& c) {
         c.agent = tabular::DynaAgent::PrioritizedSweeping;
         c.explore = "optimistic";
       }},
  };
}

// The summaries by variant label, with plain Dyna-Q's numbers every finding
// compares against.
struct Compared {
  std::map<std::string, tabular::DynaSummary> by;
  const tabular::DynaSummary& plain;
  double plain_first, plain_updates;
  int seeds;
  double gamma = 0.95;  // the agents' discount
  std::string n_text;
  /// Per variant and seed: ln(first optimal episode), a seed that never got
  /// there at ln(episodes + 1); ln(updates to optimal), NaN when never.
  std::map<std::string, std::vector<double>> log_first, log_updates;
  /// ln(the backups that changed a value, from the first goal to optimal),
  /// NaN when never: the fair count across agents that plan differently.
  std::map<std::string, std::vector<double>> log_changing_after_goal;
  /// Evidence that `ours` is optimal earlier than plain Dyna-Q: the mean
  /// over seeds of ln(plain's first optimal episode) minus of ours.
  Evidence earlier(const std::string& name, const std::string& what,
                   const std::string& ours) const {
    return mean_difference(name, what, log_first.at("dyna (plain)"), log_first.at(ours));
  }
  /// The same for the updates to optimal, over the seeds that got there.
  Evidence fewer_updates(const std::string& name, const std::string& what,
                         const std::string& ours) const {
    return fewer(log_updates, name, what, ours);
  }
  /// The same for the changing backups after the first goal.
  Evidence fewer_changing_updates(const std::string& name, const std::string& what,
                                  const std::string& ours) const {
    return fewer(log_changing_after_goal, name, what, ours);
  }
  /// Plain Dyna-Q's per-seed logs minus ours, over the seeds that got there.
  static Evidence fewer(const std::map<std::string, std::vector<double>>& logs,
                        const std::string& name, const std::string& what, const std::string& ours) {
    const auto got = [](const std::vector<double>& v) {
      std::vector<double> out;
      for (const double x : v)
        if (!std::isnan(x)) out.push_back(x);
      return out;
    };
    return mean_difference(name, what, got(logs.at("dyna (plain)")), got(logs.at(ours)));
  }
  Compared(std::map<std::string, tabular::DynaSummary> summaries, int seeds_, std::string n)
      : by(std::move(summaries)),
        plain(by.at("dyna (plain)")),
        plain_first(val(plain.first_optimal_episode_median)),
        plain_updates(val(plain.updates_to_optimal_median)),
        seeds(seeds_),
        n_text(std::move(n)) {}
};

Finding baseline(const Compared& c) {
  const tabular::DynaSummary& plain = c.plain;
  const tabular::DynaSummary& b = c.by.at("baseline Q0 = 0.5");
  const tabular::DynaSummary& o = c.by.at("optimistic (greedy Q0 = 1)");
  FindingBuilder f;
  f << "A Q baseline of 0.5 (every untried action looks better than a tried one) brings N1 from "
    << num_or_never(f, "n1_plain", plain.n1_median) << " to "
    << num_or_never(f, "n1_baseline", b.n1_median) << " and the first optimal episode from "
    << num_or_never(f, "first_optimal_plain", plain.first_optimal_episode_median) << " to "
    << num_or_never(f, "first_optimal_baseline", b.first_optimal_episode_median)
    << "; greedy with Q0 = 1 gets N1 = " << num_or_never(f, "n1_optimistic", o.n1_median)
    << ". It works as optimism: planning spreads the baseline through the model.";
  f.add(c.earlier("log_first_gain", "ln(first optimal episode), plain minus baseline (seed mean)",
                  "baseline Q0 = 0.5"));
  return f.judged("improve-baseline");
}

Finding exploration(const Compared& c) {
  std::string best;
  double best_first = inf;
  double lo_n1 = inf, hi_n1 = 0.0;
  for (const char* name :
       {"epsilon-linear", "epsilon-exp", "epsilon-inverse-step", "boltzmann", "ucb"}) {
    const tabular::DynaSummary& m = c.by.at(name);
    const double fo = val(m.first_optimal_episode_median);
    if (fo < best_first || best.empty()) {
      best_first = fo;
      best = name;
    }
    lo_n1 = std::min(lo_n1, val(m.n1_median));
    hi_n1 = std::max(hi_n1, val(m.n1_median));
  }
  FindingBuilder f;
  f << "Over " << f.num("seeds", c.seeds)
    << " seeds, epsilon schedules, Boltzmann and the count bonus leave median N1 between "
    << num_or_never(f, "n1_min", optional_of(lo_n1 == inf ? std::nan("") : lo_n1)) << " and "
    << num_or_never(f, "n1_max", optional_of(hi_n1 == inf ? std::nan("") : hi_n1)) << " (plain "
    << num_or_never(f, "n1_plain", c.plain.n1_median)
    << "): with all Q at 0 every one of them is a random walk until the first goal. The best, "
    << best << ", is optimal from episode "
    << num_or_never(f, "first_optimal_best",
                    optional_of(best_first == inf ? std::nan("") : best_first))
    << " against " << num_or_never(f, "first_optimal_plain", c.plain.first_optimal_episode_median)
    << ".";
  f.add(c.earlier("log_first_gain",
                  "ln(first optimal episode), plain minus " + best + " (seed mean)", best));
  return f.judged("improve-epsilon");
}

Finding n_over_time(const Compared& c) {
  const tabular::DynaSummary& plain = c.plain;
  const tabular::DynaSummary& g = c.by.at("n grows 0 to 50");
  std::optional<double> lo_n1, hi_n1;
  for (const char* name :
       {"dyna (plain)", "n grows 0 to 50", "n shrinks 50 to 5", "n by model confidence 0 to 10"}) {
    const auto v = c.by.at(name).n1_median;
    lo_n1 = !lo_n1 ? v : v ? std::min(*lo_n1, *v) : lo_n1;
    hi_n1 = !hi_n1 ? v : v ? std::max(*hi_n1, *v) : hi_n1;
  }
  const tabular::DynaSummary& sh = c.by.at("n shrinks 50 to 5");
  const tabular::DynaSummary& conf = c.by.at("n by model confidence 0 to 10");
  FindingBuilder f;
  f << "Median updates to the optimal policy over " << f.num("seeds", c.seeds)
    << " seeds: plain n = " << c.n_text << " "
    << num_or_never(f, "updates_plain", plain.updates_to_optimal_median) << ", n growing 0 to 50 "
    << num_or_never(f, "updates_grow", g.updates_to_optimal_median) << ", shrinking 50 to 5 "
    << num_or_never(f, "updates_shrink", sh.updates_to_optimal_median)
    << ", by model confidence (0 to 10) "
    << num_or_never(f, "updates_confidence", conf.updates_to_optimal_median)
    << "; first optimal episodes "
    << num_or_never(f, "first_plain", plain.first_optimal_episode_median) << ", "
    << num_or_never(f, "first_grow", g.first_optimal_episode_median) << ", "
    << num_or_never(f, "first_shrink", sh.first_optimal_episode_median) << ", "
    << num_or_never(f, "first_confidence", conf.first_optimal_episode_median)
    << ". N1 stays between " << num_or_never(f, "n1_min", lo_n1) << " and "
    << num_or_never(f, "n1_max", hi_n1)
    << ": n over time can only trade updates against the episodes after the first goal.";
  // The schedule with the fewest median updates, against plain Dyna-Q on
  // updates and on the first optimal episode.
  std::string pick = "n grows 0 to 50";
  for (const char* name : {"n shrinks 50 to 5", "n by model confidence 0 to 10"})
    if (val(c.by.at(name).updates_to_optimal_median) < val(c.by.at(pick).updates_to_optimal_median))
      pick = name;
  f.add(c.fewer_updates("log_updates_gain",
                        "ln(updates to optimal), plain minus " + pick + " (seed mean)", pick));
  f.add(c.earlier("log_first_gain", "ln(first optimal episode), the same", pick));
  return f.judged("improve-n-schedule");
}

// The exact success probability of the optimal policy of the lake's task
// with the shaping `kind` (the shaped MDP solved by value iteration at the
// agents' gamma): whether the new rewards change what is optimal, or only
// what is learned.
double shaped_task_optimum(tabular::ShapingKind kind, double gamma) {
  FrozenLakeOptions lake;
  lake.slippery = false;  // the experiment's lake
  const tabular::TabularMdp mdp =
      tabular::TabularMdp::from_frozen_lake(FrozenLakeEnv(FrozenLakeMap::named("8x8"), lake));
  tabular::ShapingOptions so;
  so.kind = kind;
  so.gamma = gamma;
  const tabular::RewardShaping penalty(mdp, so);
  tabular::ValueIterationOptions vo;
  vo.gamma = gamma;
  const auto shaped = tabular::value_iteration(tabular::shaped_mdp(mdp, penalty), vo);
  return tabular::policy_success_probability(mdp, shaped.policy, 200);
}

Finding shaping(const Compared& c) {
  const tabular::DynaSummary& p = c.by.at("potential shaping");
  const tabular::DynaSummary& grid = c.by.at("potential shaping by grid distance (blind to holes)");
  const tabular::DynaSummary& step = c.by.at("step penalty (changes task)");
  const tabular::DynaSummary& notebook = c.by.at("notebook reward (changes task)");
  FindingBuilder f;
  f << "Potential shaping (F = gamma Phi(s') - Phi(s), policy-preserving) with Phi = gamma^d, d "
       "the true shortest path around the holes (so Phi is V* of the lake: the answer given), "
       "brings N1 from "
    << num_or_never(f, "n1_plain", c.plain.n1_median) << " to "
    << num_or_never(f, "n1_potential", p.n1_median) << " and the first optimal episode to "
    << num_or_never(f, "first_optimal_potential", p.first_optimal_episode_median)
    << "; with d the grid distance, blind to the holes, N1 is "
    << num_or_never(f, "n1_grid", grid.n1_median) << " and the first optimal episode "
    << num_or_never(f, "first_optimal_grid", grid.first_optimal_episode_median)
    << ". A step penalty of 0.01 changes the rewards";
  const double optimum = shaped_task_optimum(tabular::ShapingKind::StepPenalty, c.gamma);
  if (optimum >= 1.0 - 1e-9)
    f << " but not what is optimal (its task's optimal policy still reaches the goal with "
         "probability "
      << f.num("step_penalty_optimum", optimum) << "), yet only ";
  else
    f << " and what is optimal (its task's optimal policy reaches the goal with probability "
      << f.num("step_penalty_optimum", optimum) << "), and ";
  f << f.num("optimal_seeds_step_penalty", step.optimal_reached) << " of "
    << f.num("seeds", c.seeds)
    << " seeds end optimal: every tried action now looks worse than an untried one, and an "
       "episode that ends in a hole costs less than a walk that has not yet found the goal. "
       "The homework notebook's rewards (-1 per step, +100 at the goal, -100 in a hole; the "
       "optimum of that task reaches the goal with probability "
    << f.num("notebook_optimum", shaped_task_optimum(tabular::ShapingKind::StepTerminal, c.gamma))
    << ") give N1 " << num_or_never(f, "n1_notebook", notebook.n1_median)
    << " and the first optimal episode "
    << num_or_never(f, "first_optimal_notebook", notebook.first_optimal_episode_median) << " ("
    << f.num("optimal_seeds_notebook", notebook.optimal_reached)
    << " seeds optimal): -1 per step makes untried actions look better than tried ones, and a "
       "hole now costs more than any walk.";
  f.add(c.earlier("log_first_gain",
                  "ln(first optimal episode), plain minus potential shaping (seed mean)",
                  "potential shaping"));
  f.add(c.earlier("log_first_gain_grid",
                  "ln(first optimal episode), plain minus the hole-blind potential (seed mean)",
                  "potential shaping by grid distance (blind to holes)"));
  return f.judged("improve-shaping");
}

Finding prioritized_sweeping(const Compared& c) {
  const tabular::DynaSummary& p = c.by.at("ps");
  const tabular::DynaSummary& d = c.plain;
  FindingBuilder f;
  // Dyna-Q backs up n pairs every real step from the first step on, and
  // before the first goal (Q = 0, no reward yet) those backups change
  // nothing; prioritized sweeping has nothing queued then. So all updates
  // from the start compare unlike things: the fair count is the backups that
  // changed a value, from the first goal on.
  f << "Counted as all updates from the start, prioritized sweeping reaches the optimal policy "
       "after "
    << num_or_never(f, "updates_ps", p.updates_to_optimal_median) << " against Dyna-Q's "
    << num_or_never(f, "updates_plain", d.updates_to_optimal_median) << ", but only "
    << num_or_never(f, "changing_plain", d.changing_updates_to_optimal_median)
    << " of Dyna-Q's changed a value (prioritized sweeping's "
    << num_or_never(f, "changing_ps", p.changing_updates_to_optimal_median)
    << "). Counting the backups that change a value from the first goal on, prioritized "
       "sweeping needs "
    << num_or_never(f, "changing_after_goal_ps", p.changing_updates_after_first_goal_median)
    << " against Dyna-Q's "
    << num_or_never(f, "changing_after_goal_plain", d.changing_updates_after_first_goal_median)
    << " (all backups from the first goal: "
    << num_or_never(f, "after_goal_ps", p.updates_after_first_goal_median) << " against "
    << num_or_never(f, "after_goal_plain", d.updates_after_first_goal_median)
    << "), and the optimal policy comes at episode "
    << num_or_never(f, "first_optimal_ps", p.first_optimal_episode_median) << " against "
    << num_or_never(f, "first_optimal_plain", d.first_optimal_episode_median) << " (N1 "
    << num_or_never(f, "n1_ps", p.n1_median) << " against "
    << num_or_never(f, "n1_plain", d.n1_median)
    << "). With optimistic Q0 = 1 (every backup moves a value from the start) it needs "
    << num_or_never(f, "changing_after_goal_ps_optimistic",
                    c.by.at("ps optimistic").changing_updates_after_first_goal_median)
    << " changing backups from the first goal against optimistic Dyna-Q's "
    << num_or_never(f, "changing_after_goal_optimistic",
                    c.by.at("optimistic (greedy Q0 = 1)").changing_updates_after_first_goal_median)
    << ".";
  f.add(c.fewer_changing_updates("log_changing_gain",
                                 "ln(changing backups from the first goal to optimal), Dyna-Q "
                                 "minus prioritized sweeping (seed mean)",
                                 "ps"));
  f.add(c.earlier("log_first_gain",
                  "ln(first optimal episode), Dyna-Q minus prioritized sweeping (seed mean)",
                  "ps"));
  return f.judged("improve-ps");
}

ExperimentResult run(const ExperimentSettings& s) {
  tabular::DynaRunConfig base = dyna_common::lake_runs(
      s, static_cast<int>(s.number("episodes", by_profile(s, 800, 1000, 1000))),
      s.seeds_or(by_profile(s, 5, 20, 20)));
  base.agent = tabular::DynaAgent::Dyna;
  base.planning = static_cast<int>(s.number("planning", 10));
  const std::vector<dyna_common::Variant> vs = variants();
  const std::vector<tabular::DynaRun> runs = dyna_common::run_variants(s, base, vs);
  CsvTable t;
  t.header = {"changes_task",
              "n1_median",
              "n2_median",
              "first_optimal_median",
              "updates_to_optimal_median",
              "changing_updates_to_optimal_median",
              "updates_after_first_goal_median",
              "changing_updates_after_first_goal_median",
              "optimal_seeds",
              "final_success_median",
              "wall_seconds"};
  std::map<std::string, tabular::DynaSummary> by;
  for (std::size_t k = 0; k < vs.size(); ++k) {
    const tabular::DynaSummary& m = runs[k].summary;
    by[vs[k].label] = m;
    t.labels.push_back(vs[k].label);
    t.rows.push_back(
        {m.shaping_changes_task ? 1.0 : 0.0, nan_if_never(m.n1_median), nan_if_never(m.n2_median),
         nan_if_never(m.first_optimal_episode_median), nan_if_never(m.updates_to_optimal_median),
         nan_if_never(m.changing_updates_to_optimal_median),
         nan_if_never(m.updates_after_first_goal_median),
         nan_if_never(m.changing_updates_after_first_goal_median), double(m.optimal_reached),
         m.final_success_probability_median, m.wall_seconds});
  }
  Compared c(std::move(by), base.seeds, dyna_common::label_of(base.planning));
  c.gamma = base.gamma;
  for (std::size_t k = 0; k < vs.size(); ++k)
    for (const tabular::TrainingResult& r : runs[k].results) {
      c.log_first[vs[k].label].push_back(std::log(r.first_optimal_episode
                                                      ? double(*r.first_optimal_episode)
                                                      : double(base.episodes) + 1.0));
      c.log_updates[vs[k].label].push_back(
          r.updates_to_optimal ? std::log(double(std::max<std::int64_t>(1, *r.updates_to_optimal)))
                               : std::nan(""));
      c.log_changing_after_goal[vs[k].label].push_back(
          r.changing_updates_to_optimal && r.changing_updates_at_first_goal
              ? std::log(double(std::max<std::int64_t>(
                    1, *r.changing_updates_to_optimal - *r.changing_updates_at_first_goal)))
              : std::nan(""));
    }
  ExperimentResult e;
  e.findings = {baseline(c), exploration(c), n_over_time(c), shaping(c), prioritized_sweeping(c)};
  e.tables.push_back({"",
                      "per variant: medians of N1, N2, first optimal episode, updates to it (" +
                          std::to_string(base.seeds) + " seeds x " + std::to_string(base.episodes) +
                          " episodes, n = " + c.n_text + ")",
                      std::move(t)});
  return e;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "dyna-improvements";
  s.family = "dyna";
  s.title =
      "How does each improvement compare with plain Dyna-Q (n = 10 unless set, epsilon 0.1, Q0 = "
      "0) on the non-slippery 8x8: a Q baseline, epsilon schedules, Boltzmann, a count bonus, "
      "optimism, n over time (by episode or by model confidence), reward shaping, prioritized "
      "sweeping? Medians over 20 seeds x 1000 episodes (tiny 5 x 800).";
  s.questions = {"2.5"};
  s.params = {{"planning", "planning steps n of plain Dyna-Q and the variants that keep it", 1,
               1000, true, false},
              {"episodes", "episodes per seed", 1, 100000, true, false}};
  s.figures = {
      {"",
       "Improvements against plain Dyna-Q on the non-slippery 8x8 (medians)",
       {dyna_common::labelled_panel(
            {{"n1_median", "N1 (first goal)"}, {"first_optimal_median", "first optimal episode"}},
            "episodes (log scale)", true),
        dyna_common::labelled_panel({{"updates_to_optimal_median", "to the optimal policy"}},
                                    "value updates (log scale)", true)}}};
  s.expected_seconds = {2, 4, 8};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
