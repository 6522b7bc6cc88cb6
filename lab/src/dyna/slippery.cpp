// dyna-slippery: the slippery 8x8 (200-step limit, gamma 0.99, n = 10 (key
// planning), epsilon 0.1) with the deterministic model (dyna), the count
// model with sample (dyna-stoch) and expected updates (dyna-stoch-expected),
// stochastic prioritized sweeping (ps-stoch), n by model confidence
// (dyna-confidence) and the tuned agent (expected updates, gamma 0.995, Q0
// 0.5, n 50) and the time-aware agent (finite-horizon DP over (state, steps
// left) on its count model after every episode, Q0 1), episodes (key
// episodes) x seeds 2000 x 10 / 2000 x 5 / 300 x 2
// (full / quick / tiny). Main table: the median exact greedy success per
// episode; table "summary": per agent the final success (median, quartiles),
// updates and wall time; table "gamma": the exact optimal policy's success
// per discount, the ceiling a perfect model puts on each.
#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/frozen_lake.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using dyna_common::nan_if_never;

// The agents compared, in the order the findings index them.
std::vector<dyna_common::Variant> agents(int planning) {
  tabular::ConfidencePlanning confidence;
  confidence.max_steps = planning;
  return {
      {"dyna", [](tabular::DynaRunConfig& c) { c.agent = tabular::DynaAgent::Dyna; }},
      {"dyna-stoch",
       [](tabular::DynaRunConfig& c) { c.agent = tabular::DynaAgent::DynaStochastic; }},
      {"dyna-stoch-expected",
       [](tabular::DynaRunConfig& c) { c.agent = tabular::DynaAgent::DynaStochasticExpected; }},
      {"ps-stoch",
       [](tabular::DynaRunConfig& c) {
         c.agent = tabular::DynaAgent::PrioritizedSweepingStochastic;
       }},
      {"dyna-confidence",
       [confidence](tabular::DynaRunConfig& c) {
         c.agent = tabular::DynaAgent::Dyna;
         c.planning_confidence = confidence;
       }},
      // The 0.89 target: the discount that best stands in for the
      // 200-step limit, a baseline that makes the agent try every pair,
      // enough planning.
      {"tuned",
       [](tabular::DynaRunConfig& c) {
         c.agent = tabular::DynaAgent::DynaStochasticExpected;
         c.gamma = 0.995;
         c.initial_q = 0.5;
         c.planning = 50;
       }},
      // The limit asks for a policy that knows the steps left: plan backwards
      // over (state, steps left) on the learned counts; Q0 1 has every pair tried.
      {"time-aware",
       [](tabular::DynaRunConfig& c) {
         c.agent = tabular::DynaAgent::TimeAware;
         c.initial_q = 1.0;
       }},
  };
}

// The ceiling a perfect model puts on each discount: the greedy policy of
// the exact Q* at gamma, evaluated within the 200-step limit and without one.
struct Ceiling {
  std::vector<double> gammas{0.95, 0.99, 0.993, 0.995, 0.997, 0.999, 1.0};
  std::vector<double> within_200;
  CsvTable table;
};

Ceiling ceilings() {
  FrozenLakeOptions lake;
  lake.slippery = true;
  const tabular::TabularMdp mdp =
      tabular::TabularMdp::from_frozen_lake(FrozenLakeEnv(FrozenLakeMap::named("8x8"), lake));
  Ceiling c;
  c.table.header = {"gamma", "exact_greedy_success_200", "exact_greedy_success_no_limit"};
  for (const double g : c.gammas) {
    tabular::ValueIterationOptions vo;
    vo.gamma = g;
    vo.tolerance = 1e-12;
    const tabular::ValueIterationResult vi = tabular::value_iteration(mdp, vo);
    c.within_200.push_back(tabular::policy_success_probability(mdp, vi.policy, 200));
    c.table.rows.push_back({g, c.within_200.back(),
                            tabular::policy_success_probability(mdp, vi.policy, std::nullopt)});
  }
  return c;
}

ExperimentResult run(const ExperimentSettings& s) {
  tabular::DynaRunConfig base = dyna_common::lake_runs(
      s, static_cast<int>(s.number("episodes", by_profile(s, 300, 2000, 2000))),
      s.seeds_or(by_profile(s, 2, 5, 10)));
  base.slippery = true;
  base.gamma = 0.99;
  base.planning = static_cast<int>(s.number("planning", 10));
  const std::string n_text = dyna_common::label_of(base.planning);
  const std::vector<dyna_common::Variant> variants = agents(base.planning);
  const std::vector<tabular::DynaRun> runs = dyna_common::run_variants(s, base, variants);

  CsvTable curves = dyna_common::median_greedy_success_curves(variants, runs, base.episodes);
  CsvTable sum;
  sum.header = {"final_success_median", "final_success_q1", "final_success_q3", "n1_median",
                "total_updates",        "wall_seconds"};
  const std::size_t nv = variants.size();
  std::vector<double> q1(nv), q3(nv), med(nv), lowest(nv);
  for (std::size_t k = 0; k < nv; ++k) {
    std::vector<std::optional<double>> f;
    lowest[k] = 1.0;
    for (const auto& t : runs[k].results) {
      f.push_back(t.episodes.back().greedy_success);
      lowest[k] = std::min(lowest[k], t.episodes.back().greedy_success);
    }
    med[k] = runs[k].summary.final_success_probability_median;
    q1[k] = nan_if_never(tabular::quantile_or_never(f, 0.25));
    q3[k] = nan_if_never(tabular::quantile_or_never(f, 0.75));
    sum.labels.push_back(variants[k].label);
    sum.rows.push_back({med[k], q1[k], q3[k], nan_if_never(runs[k].summary.n1_median),
                        double(runs[k].summary.total_updates), runs[k].summary.wall_seconds});
  }
  // Every seed's final exact greedy success, per agent: the evidence of the
  // verdicts below.
  std::vector<std::vector<double>> finals(nv);
  for (std::size_t k = 0; k < nv; ++k)
    for (const auto& t : runs[k].results) finals[k].push_back(t.episodes.back().greedy_success);
  // Every seed's final success minus a fixed level.
  const auto above = [&](std::size_t k, double level, std::string name, std::string what) {
    return mean_difference(std::move(name), std::move(what), finals[k],
                           std::vector<double>(finals[k].size(), level));
  };
  Ceiling ceiling = ceilings();
  const std::vector<double>& ceil200 = ceiling.within_200;
  // The time-dependent optimum within the limit (finite-horizon DP of the
  // true lake), which no stationary policy reaches.
  const double optimum = runs[0].summary.optimal_success_probability;

  ExperimentResult e;
  {
    FindingBuilder f;
    f << "With the deterministic model (last outcome only) the greedy policy succeeds with "
      << f.num("det_success", med[0]) << " (quartiles " << f.num("det_q1", q1[0]) << " to "
      << f.num("det_q3", q3[0]) << "), against " << f.num("expected_success", med[2])
      << " for the count model with expected updates (optimum " << f.num("optimum", optimum)
      << "): planning "
      << (med[0] < med[2] ? "propagates moves that happen a third of the time"
                          : "does not suffer from the wrong model here")
      << ". Sampling successors from the counts gives " << f.num("sample_success", med[1]) << ".";
    f.add(mean_difference("expected_vs_det",
                          "final success, expected-update model minus "
                          "deterministic model (seed mean)",
                          finals[2], finals[0]));
    e.findings.push_back(f.judged("slippery-model-wrong"));
  }
  {
    FindingBuilder f;
    f << "Scheduling n by model confidence (0 to " << n_text
      << ") keeps the deterministic model's planning "
         "small while its outcomes keep changing: success "
      << f.num("confidence_success", med[4]) << " against " << f.num("det_success", med[0])
      << " with n fixed at " << n_text << ", using "
      << f.num("confidence_update_share_percent", 100.0 * double(runs[4].summary.total_updates) /
                                                      double(runs[0].summary.total_updates))
      << "% of its value updates: "
      << (med[4] > med[0] + 0.02    ? "less planning with a wrong model does less harm."
          : med[4] >= med[0] - 0.02 ? "about the same success for fewer updates."
                                    : "planning less leaves the values less propagated, and "
                                      "that costs more than the wrong model does.");
    f.add(mean_difference("confidence_vs_det",
                          "final success, n by model confidence minus n fixed (seed mean)",
                          finals[4], finals[0]));
    e.findings.push_back(f.judged("slippery-shrink-n"));
  }
  {
    const double du = double(runs[2].summary.total_updates);
    const double pu = double(runs[3].summary.total_updates);
    const std::size_t best = static_cast<std::size_t>(
        std::max_element(ceil200.begin(), ceil200.end()) - ceil200.begin());
    FindingBuilder f;
    f << "What limits the learners is first the discount: the exact optimal policy at gamma 0.99 "
         "succeeds within 200 steps with only "
      << f.num("ceiling_g099", ceil200[1]) << ", at 0.995 with "
      << f.num("ceiling_g0995", ceil200[3]) << ", at 0.999 with "
      << f.num("ceiling_g0999", ceil200[5])
      << " (it plays safe for a success that may come after the limit; the best of these "
         "discounts, gamma "
      << f.num("best_gamma", ceiling.gammas[best]) << ", gives "
      << f.num("best_ceiling", ceil200[best]) << " against the time-dependent optimum "
      << f.num("optimum", optimum)
      << "). With gamma 0.995, Q0 = 0.5 (every pair gets tried) and n = 50 the median is "
      << f.num("tuned_success", med[5]) << " (lowest seed " << f.num("tuned_lowest", lowest[5])
      << "); stochastic prioritized sweeping at gamma 0.99 reaches " << f.num("ps_success", med[3])
      << " with " << f.num("ps_update_share_percent", 100.0 * pu / du)
      << "% of the expected-update Dyna-Q's updates.";
    f.add(above(5, 0.89, "tuned_vs_target",
                "final success of the tuned agent minus the target 0.89 (seed mean)"));
    e.findings.push_back(f.judged("slippery-target"));
  }
  {
    const std::size_t best = static_cast<std::size_t>(
        std::max_element(ceil200.begin(), ceil200.end()) - ceil200.begin());
    FindingBuilder f;
    f << "Planning backwards over (state, steps left) on the count model after every episode "
         "(time-aware, Q0 = 1) gives a greedy policy that succeeds within the limit with "
      << f.num("time_success", med[6]) << " (lowest seed " << f.num("time_lowest", lowest[6])
      << "), against " << f.num("best_ceiling", ceil200[best])
      << " for the best stationary policy (the exact optimal one at gamma "
      << f.num("best_gamma", ceiling.gammas[best]) << ") and the optimum "
      << f.num("optimum", optimum) << ". It pays with "
      << f.num("time_update_ratio",
               double(runs[6].summary.total_updates) / double(runs[5].summary.total_updates))
      << " times the tuned agent's value updates: one sweep of every (state, action, steps "
         "left) per episode.";
    // Two parts: past the best stationary policy, and at the target 0.905.
    f.add(above(6, ceil200[best], "time_vs_stationary",
                "final success minus the best stationary policy's (seed mean)"));
    f.add(above(6, 0.905, "time_vs_target", "final success minus the target 0.905 (seed mean)"));
    e.findings.push_back(f.judged("slippery-time-aware"));
  }
  const std::string setup = std::to_string(base.seeds) + " seeds x " +
                            std::to_string(base.episodes) + " episodes, n = " + n_text;
  e.tables.push_back(
      {"", "per episode: median exact greedy success within 200 steps per agent (" + setup + ")",
       std::move(curves)});
  e.tables.push_back({"summary",
                      "per agent: final greedy success (median, quartiles), cost (" + setup + ")",
                      std::move(sum)});
  e.tables.push_back({"gamma",
                      "exact optimal policy per discount: success within 200 steps and "
                      "without a limit (the ceiling of a perfect model)",
                      std::move(ceiling.table)});
  return e;
}

// The greedy-success curves of some agents, smoothed over 10 episodes.
Panel curves(const std::vector<std::string>& labels, const std::string& xlabel) {
  Panel p{"episode (" + xlabel + ")", "greedy success probability", {}};
  for (const std::string& l : labels) {
    Series c = dyna_common::series("episode", "greedy_success_" + l, l, Series::Style::Lines);
    c.smooth = 10;
    p.series.push_back(c);
  }
  return p;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "dyna-slippery";
  s.family = "dyna";
  s.title =
      "Slippery FrozenLake8x8 (200-step limit): what happens to Dyna-Q with the deterministic "
      "model (last seen outcome), and do a stochastic model (sample or expected updates), "
      "stochastic prioritized sweeping or a planning budget by model confidence fix it? gamma "
      "0.99, n = 10 unless set, epsilon 0.1, 10 seeds x 2000 episodes (quick 5 x 2000, tiny 2 x "
      "300); exact success probability of the greedy policy within 200 steps, against the "
      "time-dependent optimum and the exact optimal policies of the true lake per discount. "
      "'tuned': expected updates with gamma 0.995, Q0 = 0.5, n = 50; 'time-aware': finite-horizon "
      "DP over (state, steps left) on the count model after every episode, Q0 = 1.";
  s.questions = {"2.2"};
  s.params = {{"planning",
               "planning steps n of the Dyna-Q agents and prioritized sweeping (the top of the "
               "confidence schedule; 'tuned' keeps 50)",
               1, 1000, true, false},
              {"episodes", "episodes per seed", 1, 100000, true, false}};
  using dyna_common::series;
  s.figures = {
      {"",
       "Slippery 8x8: exact greedy success within 200 steps (median over seeds, 10-episode "
       "moving average)",
       {curves({"dyna", "dyna-stoch", "dyna-stoch-expected", "ps-stoch", "dyna-confidence"},
               "n fixed, epsilon-greedy"),
        curves({"dyna", "tuned", "time-aware"}, "tuned agents (dyna for reference)")}},
      {"summary",
       "Slippery 8x8: final greedy success and cost per agent",
       {dyna_common::labelled_panel("final_success_median", "final greedy success"),
        dyna_common::labelled_panel("total_updates", "value updates (all seeds)", true)}},
      {"gamma",
       "Slippery 8x8: the exact optimal policy per discount (a perfect model's ceiling)",
       {{"gamma",
         "success probability",
         {series("gamma", "exact_greedy_success_200", "within 200 steps"),
          series("gamma", "exact_greedy_success_no_limit", "without a limit")}}}}};
  s.expected_seconds = {1, 22, 70};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
