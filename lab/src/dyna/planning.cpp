// dyna-planning: Dyna-Q with n in {0, 5, 10, 50} (key planning) on the
// non-slippery 8x8 (epsilon 0.1, Q0 = 0: the homework's setting), seeds x
// episodes (key episodes) 20 x 1500 / 10 x 1200 / 5 x 1000 (full / quick /
// tiny). A sweep without some of 0, 5, 10, 50 quotes its own smallest, second
// and largest n, and the textbook's 80% claim only for the n it names that
// were run. Main table: per episode, the fraction of seeds that reached the
// goal (moving average over 20 episodes) and the mean greedy success for each
// n; table "n": N1, N2, first optimal episode, updates to optimal (median and
// quartiles), episodes to 80% success, cost per step; table "q_map": the
// first seed's max_a Q and greedy action per cell for the smallest and the
// largest n, 10 episodes after its first goal and at the end (heat maps,
// dyna_common::q_map_table in q_map.cpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/random.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using dyna_common::nan_if_never;
using dyna_common::num_or_never;
using dyna_common::optional_of;

// "a, b and c".
std::string and_list(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i)
    out += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
  return out;
}

// First episode (1-based) whose value is >= level, or nullopt.
std::optional<double> first_at_least(const std::vector<double>& v, double level) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] >= level) return static_cast<double>(i + 1);
  return std::nullopt;
}

// The sweep as run, and its per-n table the findings read.
struct Sweep {
  std::vector<int> budgets;
  std::vector<std::string> labels;  // every n as printed
  // The seed's "episodes to 80% success", for the n it names (NaN elsewhere).
  std::vector<double> book;
  std::vector<std::size_t> in_book;  // the budgets the claim names
  tabular::DynaRunConfig base;
  CsvTable per_n;
  /// Per n: the standard error of ln(episodes to 80% greedy success), by a
  /// bootstrap over the seeds.
  std::vector<double> e80_log_se;
  std::vector<double> col(const std::string& name) const { return per_n.column_values(name); }
  std::size_t last() const { return budgets.size() - 1; }
};

Finding sample_efficiency(const Sweep& w) {
  const auto n1 = w.col("n1_median"), first = w.col("first_optimal_median");
  const auto& budgets = w.budgets;
  const auto& labels = w.labels;
  const auto last = w.last();
  const std::string& lo_n = labels.front();
  const std::string& hi_n = labels.back();
  FindingBuilder f;
  const auto after = [&](std::size_t k) {
    return std::isnan(first[k]) || std::isnan(n1[k]) ? std::nan("") : first[k] - n1[k];
  };
  f << "Over " << f.num("episodes", w.base.episodes)
    << " episodes, the first episode whose greedy policy is the 14-step path falls from "
    << num_or_never(f, "first_optimal_n" + lo_n, optional_of(first[0])) << " (n = " << lo_n
    << ") to ";
  if (budgets.size() > 2)
    f << num_or_never(f, "first_optimal_n" + labels[1], optional_of(first[1]))
      << " (n = " << labels[1] << ") and ";
  f << num_or_never(f, "first_optimal_n" + hi_n, optional_of(first[last])) << " (n = " << hi_n
    << ", medians)";
  bool total_like = !std::isnan(first[0]);
  bool after_like = !std::isnan(after(0));
  // The gain (n + 1) predicts, relative to the smallest n of the sweep.
  const double base_np1 = budgets[0] + 1.0;
  for (std::size_t k = 1; k < budgets.size(); ++k) {
    const double np1 = (budgets[k] + 1.0) / base_np1;
    const double tr = first[0] / first[k];
    const double ar = after(0) / std::max(after(k), 1.0);
    total_like = total_like && !std::isnan(tr) && tr >= 0.5 * np1 && tr <= 2.0 * np1;
    after_like = after_like && !std::isnan(ar) && ar >= 0.5 * np1;
  }
  if (!std::isnan(first[0]) && !std::isnan(first[last])) {
    f << ", a factor " << f.num("total_ratio_n" + hi_n, first[0] / first[last]);
    if (budgets[0] == 0)
      f << " where n + 1 = " << dyna_common::label_of(budgets[last] + 1.0);
    else
      f << " where n + 1 grows by a factor "
        << f.num("n_plus_1_ratio", (budgets[last] + 1.0) / base_np1);
  }
  f << ".";
  if (!std::isnan(after(0)) && !std::isnan(after(last))) {
    f << " Counted from the first goal (" << f.num("after_goal_n" + lo_n, after(0)) << " against "
      << f.num("after_goal_n" + hi_n, after(last)) << " episodes) the gain is "
      << (after_like ? "at least" : "below") << (budgets[0] == 0 ? " n + 1" : " the ratio of n + 1")
      << ": before the first goal Q is all 0 and planning has nothing to spread.";
  }
  // Per n beyond the first: ln(gain) against ln(ratio of n + 1), a tie
  // within a factor 2 (the claim says "roughly"), the medians' errors from
  // their quartiles.
  const auto q1 = w.col("first_optimal_q1"), q3 = w.col("first_optimal_q3");
  const auto rel_se = [&](std::size_t k) {
    return median_standard_error(q1[k], q3[k], w.base.seeds) / first[k];
  };
  for (std::size_t k = 1; k < budgets.size(); ++k)
    f.add({.name = "log_gain_vs_n_plus_1_n" + labels[k],
           .what = (k == 1 ? "ln(gain / ratio of n + 1) at n = " : "at n = ") + labels[k],
           .effect = std::log(first[0] / first[k]) - std::log((budgets[k] + 1.0) / base_np1),
           .standard_error = std::hypot(rel_se(0), rel_se(k)),
           .tolerance = std::log(2.0),
           .n = w.base.seeds,
           .predicts = Evidence::Predicts::Same});
  return f.judged("dyna-n-plus-1");
}

Finding time_per_step(const Sweep& w) {
  const auto us = w.col("us_per_real_step"), ms = w.col("ms_per_episode");
  const auto& budgets = w.budgets;
  const auto last = w.last();
  const std::string& lo_n = w.labels.front();
  const std::string& hi_n = w.labels.back();
  // Least squares of the cost per real step against n over the budgets from
  // `from` on; returns (slope, largest relative residual).
  const auto fit = [&](std::size_t from) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double m = double(budgets.size() - from);
    for (std::size_t k = from; k < budgets.size(); ++k) {
      sx += budgets[k];
      sy += us[k];
      sxx += double(budgets[k]) * budgets[k];
      sxy += budgets[k] * us[k];
    }
    const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    const double icpt = (sy - slope * sx) / m;
    double worst = 0.0;
    for (std::size_t k = from; k < budgets.size(); ++k)
      worst = std::max(worst, std::abs(us[k] - (icpt + slope * budgets[k])) / us[k]);
    return std::make_pair(slope, worst);
  };
  // A line through two points says nothing: fit only three or more, and
  // the model-keeping runs (n > 0) apart when n = 0 is among them.
  const bool fits = budgets.size() >= 3;
  const bool model_fit = fits && budgets[0] == 0 && budgets.size() >= 4;
  const auto [slope, worst] = fits ? fit(0) : std::make_pair(0.0, 0.0);
  const auto [slope_model, worst_model] = model_fit ? fit(1) : std::make_pair(0.0, 0.0);
  FindingBuilder f;
  f << "A real step costs " << f.num("us_per_step_n" + lo_n, us[0]) << " us at n = " << lo_n
    << " and " << f.num("us_per_step_n" + hi_n, us[last]) << " us at n = " << hi_n;
  if (fits) {
    f << "; a line a + b n fits every n "
      << "within " << f.num("linear_fit_worst_percent", 100.0 * worst)
      << "% (b = " << f.num("us_per_planning_step", slope) << " us per planning step)";
    if (model_fit)
      f << ", and the n > 0 runs, "
        << "which also keep a model, within "
        << f.num("linear_fit_model_percent", 100.0 * worst_model)
        << "% (b = " << f.num("us_per_planning_step_model", slope_model) << " us)";
  }
  f << ". Per episode it is " << f.num("ms_per_episode_n" + lo_n, ms[0]) << " against "
    << f.num("ms_per_episode_n" + hi_n, ms[last]) << " ms: episode lengths change with n as well.";
  if (!fits) return f.done();  // two budgets: no test of linearity
  // The fit's residuals, against a stated tolerance of 25%.
  f.add({.name = "fit_residual",
         .what = "the line's largest relative residual",
         .effect = worst,
         .tolerance = 0.25,
         .deterministic = true,
         .predicts = Evidence::Predicts::Same});
  if (model_fit)
    f.add({.name = "fit_residual_model",
           .what = "over n > 0",
           .effect = worst_model,
           .tolerance = 0.25,
           .deterministic = true,
           .predicts = Evidence::Predicts::Same});
  return f.judged("dyna-time-linear");
}

Finding final_performance(const Sweep& w) {
  const auto fin = w.col("final_success_median"), seeds_opt = w.col("optimal_seeds");
  const double lo = *std::min_element(fin.begin(), fin.end());
  const double hi = *std::max_element(fin.begin(), fin.end());
  const double so_lo = *std::min_element(seeds_opt.begin(), seeds_opt.end());
  const double so_hi = *std::max_element(seeds_opt.begin(), seeds_opt.end());
  FindingBuilder f;
  f << "After " << f.num("episodes", w.base.episodes)
    << " episodes the median final greedy success is between " << f.num("final_min", lo) << " and "
    << f.num("final_max", hi) << " for every n, and " << f.num("optimal_seeds_min", so_lo) << " to "
    << f.num("optimal_seeds_max", so_hi) << " of " << f.num("seeds", w.base.seeds)
    << " seeds have the 14-step policy.";
  // Equal within 0.05 of success, and within a fifth of the seeds having
  // the optimal policy (its error that of a proportion).
  const int n = w.base.seeds;
  f.add({.name = "final_range",
         .what = "the range of the median final success",
         .effect = hi - lo,
         .tolerance = 0.05,
         .n = n,
         .predicts = Evidence::Predicts::Same});
  const double p_lo = so_lo / n, p_hi = so_hi / n;
  f.add({.name = "optimal_share_range",
         .what = "the range of the share of seeds with the 14-step policy",
         .effect = p_hi - p_lo,
         .standard_error =
             std::hypot(std::sqrt(p_lo * (1 - p_lo) / n), std::sqrt(p_hi * (1 - p_hi) / n)),
         .tolerance = 0.2,
         .n = n,
         .predicts = Evidence::Predicts::Same});
  return f.judged("dyna-same-final");
}

Finding episodes_to_80(const Sweep& w) {
  const auto n1 = w.col("n1_median"), e80 = w.col("episode_80_greedy");
  const auto rate80 = w.col("episode_80_rate");
  const auto& labels = w.labels;
  const auto last = w.last();
  const std::string& hi_n = labels.back();
  FindingBuilder f;
  f << "Over " << f.num("episodes", w.base.episodes)
    << " episodes the greedy policy succeeds in 80% of the seeds from episode ";
  std::vector<std::string> firsts;
  for (std::size_t k = 0; k < w.budgets.size(); ++k)
    firsts.push_back(num_or_never(f, "episode80_n" + labels[k], optional_of(e80[k])));
  f << and_list(firsts) << " for n = " << join(labels);
  // The claim, for the n it names that were run.
  std::vector<std::string> claimed_n, claimed;
  for (const std::size_t k : w.in_book) {
    claimed_n.push_back(labels[k]);
    claimed.push_back(dyna_common::label_of(w.book[k]));
  }
  if (w.in_book.size() == w.budgets.size())
    f << " (the claim: " << join(claimed) << ")";
  else if (!w.in_book.empty())
    f << " (the claim for n = " << join(claimed_n) << ": " << join(claimed) << ")";
  f << "; ";
  if (std::isnan(rate80[0]) && std::isnan(rate80[last])) {
    f << "the epsilon-greedy behaviour itself never reaches 80% (at most "
      << f.num("max_rate_n" + hi_n, w.col("max_success_rate")[last])
      << " over 20 episodes), since epsilon 0.1 keeps stepping into holes.";
  } else {
    f << "the epsilon-greedy behaviour reaches 80% at episode "
      << num_or_never(f, "rate80_n" + hi_n, optional_of(rate80[last])) << " for n = " << hi_n
      << ".";
  }
  double fastest = std::numeric_limits<double>::infinity();
  for (const double v : e80) fastest = std::isnan(v) ? fastest : std::min(fastest, v);
  if (!std::isnan(n1[last]) && std::isfinite(fastest) && fastest >= n1[last])
    f << " No n gets below N1 = " << f.num("n1_n" + hi_n, n1[last])
      << ": exploration, not planning, bounds the first success.";
  if (w.in_book.empty()) return f.done();  // none of the claim's n was run: no verdict on it
  // Per n the claim names: ln(measured / the book's), a tie within a factor
  // 1.25, its error by a bootstrap over the seeds. Never reaching 80% is
  // further than any factor: the run's length stands in for the episode.
  bool first_part = true;
  for (const std::size_t k : w.in_book) {
    const double measured = std::isnan(e80[k]) ? w.base.episodes + 1.0 : e80[k];
    f.add(
        {.name = "log_ratio_80_n" + labels[k],
         .what = (first_part ? "ln(episodes to 80% / the book's) at n = " : "at n = ") + labels[k],
         .effect = std::log(measured / w.book[k]),
         .standard_error = w.e80_log_se[k],
         .tolerance = std::log(1.25),
         .n = w.base.seeds,
         .predicts = Evidence::Predicts::Same});
    first_part = false;
  }
  return f.judged("dyna-episodes-to-80");
}

Finding n1_and_n2(const Sweep& w) {
  const auto n1 = w.col("n1_median"), n2 = w.col("n2_median");
  const std::string& lo_n = w.labels.front();
  const std::string& hi_n = w.labels.back();
  double n1_lo = std::numeric_limits<double>::infinity(), n1_hi = -n1_lo;
  for (const double v : n1) {
    n1_lo = std::min(n1_lo, std::isnan(v) ? n1_lo : v);
    n1_hi = std::isnan(v) ? std::numeric_limits<double>::infinity() : std::max(n1_hi, v);
  }
  const auto finite = [](double v) { return std::isfinite(v) ? v : std::nan(""); };
  FindingBuilder f;
  f << "Over " << f.num("seeds", w.base.seeds) << " seeds, median N1 is "
    << num_or_never(f, "n1_min", optional_of(finite(n1_lo))) << " to "
    << num_or_never(f, "n1_max", optional_of(finite(n1_hi)))
    << (std::isfinite(n1_hi) && n1_hi <= 1.1 * n1_lo
            ? " episodes whatever n is (Q stays 0 until the first goal: the reward is sparse)"
            : " episodes, depending on n")
    << ", while N2 "
    << "falls from " << num_or_never(f, "n2_n" + lo_n, optional_of(n2[0])) << " (n = " << lo_n
    << ") to " << num_or_never(f, "n2_n" + hi_n, optional_of(n2[w.last()])) << " (n = " << hi_n
    << "): planning helps only once there is a reward to propagate: the model carries "
       "the one success back along the path.";
  // Without planning the second goal still comes sooner than the first.
  if (lo_n == "0" && std::isfinite(n1[0]) && std::isfinite(n2[0]))
    f << " Even at n = 0 N2 is " << f.num("n2_over_n1_n0", n2[0] / n1[0])
      << " of N1: the one backup of the first success makes stepping into the goal the greedy "
         "action at the cell before it, where random tie-breaking chose it 1 time in 4.";
  // N1 flat: ln(N1 at the last n / at the first) within ln 1.1; N2 cut:
  // ln(N2 first / N2 last) above ln 5. Medians' errors from their quartiles.
  const int seeds = w.base.seeds;
  const auto rel = [&](const char* q, std::size_t k, double median) {
    const std::string c(q);
    return median_standard_error(w.col(c + "_q1")[k], w.col(c + "_q3")[k], seeds) / median;
  };
  const std::size_t L = w.last();
  f.add({.name = "log_n1_change",
         .what = "ln(N1 at the largest n / at the smallest)",
         .effect = std::log(n1[L] / n1[0]),
         .standard_error = std::hypot(rel("n1", 0, n1[0]), rel("n1", L, n1[L])),
         .tolerance = std::log(1.1),
         .n = seeds,
         .predicts = Evidence::Predicts::Same});
  f.add({.name = "log_n2_cut_vs_5",
         .what = "ln(N2 at the smallest n / at the largest) minus ln 5",
         .effect = std::log(n2[0] / n2[L]) - std::log(5.0),
         .standard_error = std::hypot(rel("n2", 0, n2[0]), rel("n2", L, n2[L])),
         .n = seeds});
  return f.judged("dyna-n1-n2");
}

ExperimentResult run(const ExperimentSettings& s) {
  const MachineLoad load = machine_load();
  Sweep w;
  w.budgets = s.int_sweep("dyna-planning", "planning", {0, 5, 10, 50}, 2);
  const std::map<int, double> book_of{{0, 800}, {5, 300}, {10, 150}, {50, 80}};
  for (std::size_t k = 0; k < w.budgets.size(); ++k) {
    const auto it = book_of.find(w.budgets[k]);
    w.book.push_back(it == book_of.end() ? std::numeric_limits<double>::quiet_NaN() : it->second);
    if (it != book_of.end()) w.in_book.push_back(k);
    w.labels.push_back(dyna_common::label_of(w.budgets[k]));
  }
  w.base = dyna_common::lake_runs(
      s, static_cast<int>(s.number("episodes", by_profile(s, 1000, 1200, 1500))),
      s.seeds_or(by_profile(s, 5, 10, 20)));
  const auto& budgets = w.budgets;
  const tabular::DynaRunConfig& base = w.base;
  const int window = 20;

  std::vector<dyna_common::Variant> variants;
  for (const int n : budgets)
    variants.push_back({"n" + std::to_string(n), [n](tabular::DynaRunConfig& c) {
                          c.agent =
                              n == 0 ? tabular::DynaAgent::QLearning : tabular::DynaAgent::Dyna;
                          c.planning = n;
                        }});
  const std::vector<tabular::DynaRun> runs = dyna_common::run_variants(s, base, variants);

  CsvTable curves;
  curves.header.push_back("episode");
  for (const int n : budgets) {
    curves.header.push_back("success_rate_n" + std::to_string(n));
    curves.header.push_back("greedy_success_n" + std::to_string(n));
  }
  // Per episode: the success rate (fraction of seeds reaching the goal,
  // averaged over the last `window` episodes) and the mean greedy success.
  std::vector<std::vector<double>> rate(budgets.size()), greedy_mean(budgets.size());
  for (int ep = 0; ep < base.episodes; ++ep) {
    std::vector<double> row{double(ep + 1)};
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const tabular::DynaRun& r = runs[k];
      double hits = 0.0;
      const int from = std::max(0, ep - window + 1);
      for (const auto& t : r.results)
        for (int j = from; j <= ep; ++j) hits += t.episodes[std::size_t(j)].reached_goal ? 1 : 0;
      rate[k].push_back(hits / (double(r.results.size()) * double(ep - from + 1)));
      double g = 0.0;
      for (const auto& t : r.results) g += t.episodes[std::size_t(ep)].greedy_success;
      greedy_mean[k].push_back(g / double(r.results.size()));
      row.push_back(rate[k].back());
      row.push_back(greedy_mean[k].back());
    }
    curves.rows.push_back(std::move(row));
  }
  // The bootstrap of episode_80_greedy: resample the seeds, redo the curve
  // of mean greedy success and its first episode at 0.8 (never: the run's
  // length + 1), and take the spread of the logarithm.
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto& res = runs[k].results;
    const std::size_t m = res.size();
    Rng rng(s.seed * 1000003 + 91 + k);
    std::vector<double> logs;
    std::vector<std::size_t> pick(m);
    for (int b = 0; b < 200; ++b) {
      for (auto& i : pick) i = static_cast<std::size_t>(rng.uniform() * double(m)) % m;
      double at = base.episodes + 1.0;
      for (int ep = 0; ep < base.episodes; ++ep) {
        double g = 0.0;
        for (const std::size_t i : pick) g += res[i].episodes[std::size_t(ep)].greedy_success;
        if (g >= 0.8 * double(m)) {
          at = ep + 1.0;
          break;
        }
      }
      logs.push_back(std::log(at));
    }
    w.e80_log_se.push_back(standard_error(logs) * std::sqrt(double(logs.size())));
  }
  CsvTable& per_n = w.per_n;
  per_n.header = {"n",
                  "n1_median",
                  "n1_q1",
                  "n1_q3",
                  "n2_median",
                  "n2_q1",
                  "n2_q3",
                  "first_optimal_median",
                  "first_optimal_q1",
                  "first_optimal_q3",
                  "updates_to_optimal_median",
                  "optimal_seeds",
                  "final_success_median",
                  "episode_80_rate",
                  "episode_80_greedy",
                  "book_episode_80",
                  "max_success_rate",
                  "ms_per_episode",
                  "us_per_real_step",
                  "updates_per_second"};
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const tabular::DynaRun& r = runs[k];
    std::vector<std::optional<double>> n1, n2, opt;
    double seconds = 0.0;
    double steps = 0.0;
    for (const auto& t : r.results) {
      n1.push_back(dyna_common::as_double(t.n1));
      n2.push_back(dyna_common::as_double(t.n2));
      opt.push_back(dyna_common::as_double(t.first_optimal_episode));
      seconds += t.learning_seconds;
      for (const auto& ep : t.episodes) steps += ep.steps;
    }
    const double episodes = double(base.episodes) * double(r.results.size());
    per_n.rows.push_back({double(budgets[k]),
                          nan_if_never(r.summary.n1_median),
                          nan_if_never(tabular::quantile_or_never(n1, 0.25)),
                          nan_if_never(tabular::quantile_or_never(n1, 0.75)),
                          nan_if_never(r.summary.n2_median),
                          nan_if_never(tabular::quantile_or_never(n2, 0.25)),
                          nan_if_never(tabular::quantile_or_never(n2, 0.75)),
                          nan_if_never(r.summary.first_optimal_episode_median),
                          nan_if_never(tabular::quantile_or_never(opt, 0.25)),
                          nan_if_never(tabular::quantile_or_never(opt, 0.75)),
                          nan_if_never(r.summary.updates_to_optimal_median),
                          double(r.summary.optimal_reached),
                          r.summary.final_success_probability_median,
                          nan_if_never(first_at_least(rate[k], 0.8)),
                          nan_if_never(first_at_least(greedy_mean[k], 0.8)),
                          w.book[k],
                          *std::max_element(rate[k].begin(), rate[k].end()),
                          1e3 * seconds / episodes,
                          steps > 0 ? 1e6 * seconds / steps : 0.0,
                          r.summary.updates_per_second});
  }

  ExperimentResult e;
  e.findings = {sample_efficiency(w), time_per_step(w), final_performance(w), episodes_to_80(w),
                n1_and_n2(w)};
  for (Finding& f : e.findings)
    if (f.claim == "dyna-time-linear") add_load_note(f, load);
  const std::string setup = std::to_string(base.seeds) + " seeds x " +
                            std::to_string(base.episodes) + " episodes, n = " + join(w.labels);
  e.tables.push_back(
      {"", "per episode: success rate (20-episode average) and mean greedy success (" + setup + ")",
       std::move(curves)});
  e.tables.push_back(
      {"n",
       "per n: N1, N2, first optimal episode, updates, cost (medians, quartiles; " + setup + ")",
       std::move(per_n)});
  e.tables.push_back({"q_map",
                      "the first seed's max_a Q and greedy action per cell, n = " +
                          w.labels.front() + " and n = " + w.labels.back() +
                          ", 10 episodes after its first goal and after the last (map = 2 x (0 "
                          "smallest n, 1 largest) + (0 after the first goal, 1 end))",
                      dyna_common::q_map_table(w.base.map, {{w.budgets.front(), &runs.front()},
                                                            {w.budgets.back(), &runs.back()}})});
  return e;
}

Panel curve_panel(const std::string& pattern, const std::string& ylabel) {
  return Panel{
      "episode", ylabel, {dyna_common::series("episode", pattern, "n = {}", Series::Style::Lines)}};
}

Series quartile_bars(const std::string& stem, const std::string& title) {
  Series s = dyna_common::series("n", stem + "_median", title, Series::Style::ErrorBars);
  s.y_low = stem + "_q1";
  s.y_high = stem + "_q3";
  return s;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "dyna-planning";
  s.family = "dyna";
  s.title =
      "How does the number of planning steps n (0, 5, 10 and 50 unless set) change learning on "
      "the non-slippery 8x8 (epsilon 0.1, Q0 = 0, alpha 0.1, gamma 0.95): N1 (episodes to the "
      "first goal), N2 (from the first to the second), the first episode whose greedy policy is "
      "the 14-step path, and the cost per episode? Medians over 20 seeds x 1500 episodes (quick "
      "10 x 1200, tiny 5 x 1000).";
  s.questions = {"2.1", "2.3", "2.4"};
  s.params = {{"planning", "planning steps n per real step, one run per n (0: Q-learning)", 0, 1000,
               true, true},
              {"episodes", "episodes per seed", 1, 100000, true, false}};
  const Series updates = dyna_common::series("n", "updates_to_optimal_median",
                                             "updates to the optimal policy (median)");
  s.figures = {
      {"",
       "Dyna-Q learning curves on the non-slippery 8x8 (epsilon 0.1, Q0 = 0)",
       {curve_panel("success_rate_n*", "goal reached (20-episode avg)"),
        curve_panel("greedy_success_n*", "greedy success (mean over seeds)")}},
      {"n",
       "Dyna-Q on the non-slippery 8x8: episodes against planning steps n (median, quartiles as "
       "bars)",
       {{"planning steps n",
         "episodes (log scale)",
         {quartile_bars("n1", "N1 (first goal)"), quartile_bars("n2", "N2 (first to second goal)"),
          quartile_bars("first_optimal", "first optimal episode")},
         false,
         true},
        {"planning steps n", "value updates", {updates}, false, true}}},
      {"q_map",
       "Dyna-Q on the 8x8, first seed: max_a Q (colour) and greedy action (arrow; none where "
       "all actions tie)",
       {dyna_common::q_map_panel(0, "smallest n, 10 episodes after the first goal"),
        dyna_common::q_map_panel(1, "smallest n, after the last episode"),
        dyna_common::q_map_panel(2, "largest n, 10 episodes after the first goal"),
        dyna_common::q_map_panel(3, "largest n, after the last episode")},
       2}};
  s.expected_seconds = {1, 1, 2};
  s.measures_time = true;  // the cost per real step against n
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
