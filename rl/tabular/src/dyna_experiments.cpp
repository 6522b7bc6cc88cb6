// The Dyna-Q experiments on FrozenLake: planning steps (dyna-planning), the
// slippery lake (dyna-slippery) and the improvements (dyna-improvements),
// each with findings generated from its numbers.
#include "dyna_experiments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/rl/tabular/dyna_q.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>

namespace lookahead::rl::detail {

namespace {

// The number as a finding prints it, or "never".
std::string num_or_never(FindingBuilder& f, const std::string& name,
                         const std::optional<double>& v) {
  return v ? f.num(name, *v) : std::string("never");
}

std::optional<double> optional_of(double v) {
  if (std::isnan(v)) return std::nullopt;
  return v;
}

// A sweep value as labels and findings print it ("0.25", "50").
std::string label_of(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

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

}  // namespace

ExperimentResult dyna_planning_experiment(const ExperimentSettings& s) {
  const std::vector<int> budgets = s.int_sweep("dyna-planning", "planning", {0, 5, 10, 50}, 2);
  // The seed's "episodes to 80% success", for the n it names (NaN elsewhere).
  const std::map<int, double> book_of{{0, 800}, {5, 300}, {10, 150}, {50, 80}};
  std::vector<double> book;
  std::vector<std::size_t> in_book;  // the budgets the claim names
  std::vector<std::string> labels;   // every n as printed
  for (std::size_t k = 0; k < budgets.size(); ++k) {
    const auto it = book_of.find(budgets[k]);
    book.push_back(it == book_of.end() ? std::numeric_limits<double>::quiet_NaN() : it->second);
    if (it != book_of.end()) in_book.push_back(k);
    labels.push_back(label_of(budgets[k]));
  }
  DynaRunConfig base;
  base.map = "8x8";
  base.slippery = false;
  base.explore = "epsilon";
  base.episodes = static_cast<int>(s.number("episodes", by_profile(s, 1000, 1200, 1500)));
  base.seeds = seeds_for(s, 5, 10, 20);
  base.seed = s.seed;
  base.threads = s.threads;
  const int window = 20;

  ExperimentResult e;
  e.name = "dyna-planning";
  e.question =
      "How does the number of planning steps n (" + join(labels) +
      ") change learning on the non-slippery 8x8 (epsilon 0.1, Q0 = 0, alpha 0.1, gamma 0.95): N1 "
      "(episodes to the first "
      "goal), N2 (from the first to the second), the first episode whose greedy policy is the "
      "14-step path, and the cost per episode? Medians over " +
      std::to_string(base.seeds) + " seeds x " + std::to_string(base.episodes) + " episodes.";
  CsvTable curves;
  curves.header.push_back("episode");
  CsvTable per_n;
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
  std::vector<DynaRun> runs;
  for (std::size_t k = 0; k < budgets.size(); ++k) {
    DynaRunConfig c = base;
    c.agent = budgets[k] == 0 ? "q" : "dyna";
    c.planning = budgets[k];
    runs.push_back(run_dyna(c));
    if (s.progress) s.progress(static_cast<int>(k + 1), static_cast<int>(budgets.size()));
    const std::string n = std::to_string(budgets[k]);
    curves.header.push_back("success_rate_n" + n);
    curves.header.push_back("greedy_success_n" + n);
  }
  // Per episode: the success rate (fraction of seeds reaching the goal,
  // averaged over the last `window` episodes) and the mean greedy success.
  std::vector<std::vector<double>> rate(budgets.size()), greedy_mean(budgets.size());
  for (int ep = 0; ep < base.episodes; ++ep) {
    std::vector<double> row{double(ep + 1)};
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const DynaRun& r = runs[k];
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
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const DynaRun& r = runs[k];
    std::vector<std::optional<double>> n1, n2, opt;
    double seconds = 0.0;
    double steps = 0.0;
    for (const auto& t : r.results) {
      n1.push_back(as_double(t.n1));
      n2.push_back(as_double(t.n2));
      opt.push_back(as_double(t.first_optimal_episode));
      seconds += t.learning_seconds;
      for (const auto& ep : t.episodes) steps += ep.steps;
    }
    const double episodes = double(base.episodes) * double(r.results.size());
    per_n.rows.push_back({double(budgets[k]),
                          nan_if_never(r.summary.n1_median),
                          nan_if_never(quantile_or_never(n1, 0.25)),
                          nan_if_never(quantile_or_never(n1, 0.75)),
                          nan_if_never(r.summary.n2_median),
                          nan_if_never(quantile_or_never(n2, 0.25)),
                          nan_if_never(quantile_or_never(n2, 0.75)),
                          nan_if_never(r.summary.first_optimal_episode_median),
                          nan_if_never(quantile_or_never(opt, 0.25)),
                          nan_if_never(quantile_or_never(opt, 0.75)),
                          nan_if_never(r.summary.updates_to_optimal_median),
                          double(r.summary.optimal_reached),
                          r.summary.final_success_probability_median,
                          nan_if_never(first_at_least(rate[k], 0.8)),
                          nan_if_never(first_at_least(greedy_mean[k], 0.8)),
                          book[k],
                          *std::max_element(rate[k].begin(), rate[k].end()),
                          1e3 * seconds / episodes,
                          steps > 0 ? 1e6 * seconds / steps : 0.0,
                          r.summary.updates_per_second});
  }

  const CsvTable& t = per_n;
  const auto col = [&](const std::string& name) { return t.column_values(name); };
  const auto n1 = col("n1_median"), n2 = col("n2_median"), first = col("first_optimal_median");
  const auto e80 = col("episode_80_greedy"), rate80 = col("episode_80_rate");
  const auto us = col("us_per_real_step"), ms = col("ms_per_episode");
  const auto fin = col("final_success_median"), seeds_opt = col("optimal_seeds");
  const auto last = budgets.size() - 1;
  const std::string& lo_n = labels.front();
  const std::string& hi_n = labels.back();

  {  // Sample efficiency ~ (n + 1).
    FindingBuilder f;
    const auto after = [&](std::size_t k) {
      return std::isnan(first[k]) || std::isnan(n1[k]) ? std::nan("") : first[k] - n1[k];
    };
    f << "Over " << f.num("episodes", base.episodes)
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
        f << " where n + 1 = " << label_of(budgets[last] + 1.0);
      else
        f << " where n + 1 grows by a factor "
          << f.num("n_plus_1_ratio", (budgets[last] + 1.0) / base_np1);
    }
    f << ".";
    if (!std::isnan(after(0)) && !std::isnan(after(last))) {
      f << " Counted from the first goal (" << f.num("after_goal_n" + lo_n, after(0)) << " against "
        << f.num("after_goal_n" + hi_n, after(last)) << " episodes) the gain is "
        << (after_like ? "at least" : "below")
        << (budgets[0] == 0 ? " n + 1" : " the ratio of n + 1")
        << ": before the first goal Q is all 0 and planning has nothing to spread.";
    }
    const std::string verdict = total_like ? "confirms" : after_like ? "partly" : "refutes";
    e.findings.push_back(f.done(verdict, "sample efficiency improves roughly by (n+1)"));
  }
  {  // Time per episode linear in n.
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
      << f.num("ms_per_episode_n" + hi_n, ms[last])
      << " ms: episode lengths change with n as well.";
    if (!fits)
      e.findings.push_back(f.done());  // two budgets: no test of linearity
    else
      e.findings.push_back(f.done(worst < 0.25                      ? "confirms"
                                  : model_fit && worst_model < 0.25 ? "partly"
                                                                    : "refutes",
                                  "time per episode grows linearly in n"));
  }
  {  // Final performance.
    const double lo = *std::min_element(fin.begin(), fin.end());
    const double hi = *std::max_element(fin.begin(), fin.end());
    const double so_lo = *std::min_element(seeds_opt.begin(), seeds_opt.end());
    const double so_hi = *std::max_element(seeds_opt.begin(), seeds_opt.end());
    FindingBuilder f;
    f << "After " << f.num("episodes", base.episodes)
      << " episodes the median final greedy success is between " << f.num("final_min", lo)
      << " and " << f.num("final_max", hi) << " for every n, and "
      << f.num("optimal_seeds_min", so_lo) << " to " << f.num("optimal_seeds_max", so_hi) << " of "
      << f.num("seeds", base.seeds) << " seeds have the 14-step policy.";
    const bool same = hi - lo <= 0.05 && so_hi - so_lo <= 0.2 * base.seeds;
    e.findings.push_back(
        f.done(same ? "confirms" : "refutes", "all n converge to similar final performance"));
  }
  {  // The textbook's episodes to 80 % success.
    FindingBuilder f;
    f << "Over " << f.num("episodes", base.episodes)
      << " episodes the greedy policy succeeds in 80% of the seeds from episode ";
    std::vector<std::string> firsts;
    for (std::size_t k = 0; k < budgets.size(); ++k)
      firsts.push_back(num_or_never(f, "episode80_n" + labels[k], optional_of(e80[k])));
    f << and_list(firsts) << " for n = " << join(labels);
    // The claim, for the n it names that were run.
    std::vector<std::string> claimed_n, claimed;
    for (const std::size_t k : in_book) {
      claimed_n.push_back(labels[k]);
      claimed.push_back(label_of(book[k]));
    }
    if (in_book.size() == budgets.size())
      f << " (the claim: " << join(claimed) << ")";
    else if (!in_book.empty())
      f << " (the claim for n = " << join(claimed_n) << ": " << join(claimed) << ")";
    f << "; ";
    if (std::isnan(rate80[0]) && std::isnan(rate80[last])) {
      f << "the epsilon-greedy behaviour itself never reaches 80% (at most "
        << f.num("max_rate_n" + hi_n, t.column_values("max_success_rate")[last])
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
    bool close = true;
    bool decreasing = true;
    for (const std::size_t k : in_book)
      close = close && !std::isnan(e80[k]) && e80[k] <= 2 * book[k] && e80[k] >= 0.5 * book[k];
    for (std::size_t k = 1; k < budgets.size(); ++k)
      decreasing = decreasing && !std::isnan(e80[k]) && e80[k] <= e80[k - 1];
    if (in_book.empty())  // none of the claim's n was run: no verdict on it
      e.findings.push_back(f.done());
    else
      e.findings.push_back(
          f.done(close        ? "confirms"
                 : decreasing ? "partly"
                              : "refutes",
                 "n=0: 800 episodes to 80% success, n=5: 300, n=10: 150, n=50: 80"));
  }
  {  // N1 and N2.
    double n1_lo = std::numeric_limits<double>::infinity(), n1_hi = -n1_lo;
    for (const double v : n1) {
      n1_lo = std::min(n1_lo, std::isnan(v) ? n1_lo : v);
      n1_hi = std::isnan(v) ? std::numeric_limits<double>::infinity() : std::max(n1_hi, v);
    }
    const auto finite = [](double v) { return std::isfinite(v) ? v : std::nan(""); };
    FindingBuilder f;
    f << "Over " << f.num("seeds", base.seeds) << " seeds, median N1 is "
      << num_or_never(f, "n1_min", optional_of(finite(n1_lo))) << " to "
      << num_or_never(f, "n1_max", optional_of(finite(n1_hi)))
      << (std::isfinite(n1_hi) && n1_hi <= 1.1 * n1_lo
              ? " episodes whatever n is (Q stays 0 until the first goal: the reward is sparse)"
              : " episodes, depending on n")
      << ", while N2 "
      << "falls from " << num_or_never(f, "n2_n" + lo_n, optional_of(n2[0])) << " (n = " << lo_n
      << ") to " << num_or_never(f, "n2_n" + hi_n, optional_of(n2[last])) << " (n = " << hi_n
      << "): planning helps only once there is a reward to propagate: the model carries "
         "the one success back along the path.";
    const bool n1_flat = std::isfinite(n1_hi) && n1_hi <= 1.1 * n1_lo;
    const bool n2_cut = !std::isnan(n2[0]) && !std::isnan(n2[last]) && n2[last] * 5 <= n2[0];
    e.findings.push_back(f.done(n1_flat && n2_cut   ? "confirms"
                                : n1_flat || n2_cut ? "partly"
                                                    : "refutes",
                                "planning barely changes N1 and cuts N2 sharply"));
  }
  e.tables.push_back({"", "per episode: success rate (20-episode average) and mean greedy success",
                      std::move(curves)});
  e.tables.push_back({"n",
                      "per n: N1, N2, first optimal episode, updates, cost (medians, quartiles)",
                      std::move(per_n)});
  return e;
}

ExperimentResult dyna_slippery_experiment(const ExperimentSettings& s) {
  DynaRunConfig base;
  base.map = "8x8";
  base.slippery = true;
  base.gamma = 0.99;
  base.planning = static_cast<int>(s.number("planning", 10));
  const std::string n_text = label_of(base.planning);
  base.explore = "epsilon";
  base.episodes = static_cast<int>(s.number("episodes", by_profile(s, 300, 2000, 2000)));
  base.seeds = seeds_for(s, 2, 5, 10);
  base.seed = s.seed;
  base.threads = s.threads;
  struct Variant {
    std::string key;  // column suffix and row label
    std::function<void(DynaRunConfig&)> change;
  };
  ConfidencePlanning confidence;
  confidence.max_steps = base.planning;
  const std::vector<Variant> variants{
      {"dyna", [](DynaRunConfig& c) { c.agent = "dyna"; }},
      {"dyna-stoch", [](DynaRunConfig& c) { c.agent = "dyna-stoch"; }},
      {"dyna-stoch-expected", [](DynaRunConfig& c) { c.agent = "dyna-stoch-expected"; }},
      {"ps-stoch", [](DynaRunConfig& c) { c.agent = "ps-stoch"; }},
      {"dyna-confidence",
       [confidence](DynaRunConfig& c) {
         c.agent = "dyna";
         c.planning_confidence = confidence;
       }},
      // The 0.89 target: the discount that best stands in for the 200-step
      // limit, a baseline that makes the agent try every pair, enough planning.
      {"tuned",
       [](DynaRunConfig& c) {
         c.agent = "dyna-stoch-expected";
         c.gamma = 0.995;
         c.initial_q = 0.5;
         c.planning = 50;
       }},
  };
  ExperimentResult e;
  e.name = "dyna-slippery";
  e.question =
      "Slippery FrozenLake8x8 (200-step limit): what happens to Dyna-Q with the deterministic "
      "model (last seen outcome), and do a stochastic model (sample or expected updates), "
      "stochastic prioritized sweeping or a planning budget by model confidence fix it? gamma "
      "0.99, n = " +
      n_text + ", epsilon 0.1, " + std::to_string(base.seeds) + " seeds x " +
      std::to_string(base.episodes) +
      " episodes; exact success probability of the greedy policy within 200 steps (best "
      "possible 0.9132, best stationary about 0.894). 'tuned': expected updates with gamma "
      "0.995, Q0 = 0.5, n = 50.";
  std::vector<DynaRun> runs;
  for (std::size_t k = 0; k < variants.size(); ++k) {
    DynaRunConfig c = base;
    variants[k].change(c);
    runs.push_back(run_dyna(c));
    if (s.progress) s.progress(static_cast<int>(k + 1), static_cast<int>(variants.size()));
  }
  CsvTable curves;
  curves.header = {"episode"};
  for (const auto& v : variants) curves.header.push_back("greedy_success_" + v.key);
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
    q1[k] = nan_if_never(quantile_or_never(f, 0.25));
    q3[k] = nan_if_never(quantile_or_never(f, 0.75));
    sum.labels.push_back(variants[k].key);
    sum.rows.push_back({med[k], q1[k], q3[k], nan_if_never(runs[k].summary.n1_median),
                        double(runs[k].summary.total_updates), runs[k].summary.wall_seconds});
  }
  // The ceiling a perfect model puts on each discount: the greedy policy of
  // the exact Q* at gamma, evaluated within the 200-step limit.
  FrozenLakeOptions lake;
  lake.slippery = true;
  const TabularMdp mdp =
      TabularMdp::from_frozen_lake(FrozenLakeEnv(FrozenLakeMap::named("8x8"), lake));
  CsvTable ceiling;
  ceiling.header = {"gamma", "exact_greedy_success_200", "exact_greedy_success_no_limit"};
  const std::vector<double> gammas{0.95, 0.99, 0.993, 0.995, 0.997, 0.999, 1.0};
  std::vector<double> ceil200;
  for (const double g : gammas) {
    ValueIterationOptions vo;
    vo.gamma = g;
    vo.tolerance = 1e-12;
    const ValueIterationResult vi = value_iteration(mdp, vo);
    ceil200.push_back(policy_success_probability(mdp, vi.policy, 200));
    ceiling.rows.push_back(
        {g, ceil200.back(), policy_success_probability(mdp, vi.policy, std::nullopt)});
  }
  const double optimum = runs[0].summary.optimal_success_probability;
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
    const std::string v = med[0] + 0.05 < med[2] ? "confirms"
                          : med[0] < med[2]      ? "partly"
                                                 : "refutes";
    e.findings.push_back(
        f.done(v, "on the slippery lake the deterministic model is wrong and success falls"));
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
    e.findings.push_back(f.done(med[4] > med[0] + 0.02    ? "confirms"
                                : med[4] >= med[0] - 0.02 ? "partly"
                                                          : "refutes",
                                "shrinking n when the model keeps changing limits the damage"));
  }
  {
    const double du = double(runs[2].summary.total_updates);
    const double pu = double(runs[3].summary.total_updates);
    FindingBuilder f;
    f << "What limits the learners is first the discount: the exact optimal policy at gamma 0.99 "
         "succeeds within 200 steps with only "
      << f.num("ceiling_g099", ceil200[1]) << ", at 0.995 with "
      << f.num("ceiling_g0995", ceil200[3]) << ", at 0.999 with "
      << f.num("ceiling_g0999", ceil200[5])
      << " (it plays safe for a success that may come after the limit). With gamma 0.995, "
         "Q0 = 0.5 (every pair gets tried) and n = 50 the median is "
      << f.num("tuned_success", med[5]) << " (lowest seed " << f.num("tuned_lowest", lowest[5])
      << "); stochastic prioritized sweeping at gamma 0.99 reaches " << f.num("ps_success", med[3])
      << " with " << f.num("ps_update_share_percent", 100.0 * pu / du)
      << "% of the expected-update Dyna-Q's updates.";
    e.findings.push_back(f.done(med[5] >= 0.89 ? "confirms" : "refutes",
                                "the slippery 8x8 target: greedy success >= 0.89 within 2000 "
                                "episodes (median of 10 seeds)"));
  }
  e.tables.push_back({"", "per episode: median exact greedy success within 200 steps per agent",
                      std::move(curves)});
  e.tables.push_back(
      {"summary", "per agent: final greedy success (median, quartiles), cost", std::move(sum)});
  e.tables.push_back({"gamma",
                      "exact optimal policy per discount: success within 200 steps and "
                      "without a limit (the ceiling of a perfect model)",
                      std::move(ceiling)});
  return e;
}

ExperimentResult dyna_improvements_experiment(const ExperimentSettings& s) {
  DynaRunConfig base;
  base.map = "8x8";
  base.slippery = false;
  base.agent = "dyna";
  base.planning = static_cast<int>(s.number("planning", 10));
  const std::string n_text = label_of(base.planning);
  base.explore = "epsilon";
  base.episodes = static_cast<int>(s.number("episodes", by_profile(s, 800, 1000, 1000)));
  base.seeds = seeds_for(s, 5, 20, 20);
  base.seed = s.seed;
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
  ConfidencePlanning confidence;
  confidence.min_steps = 0;
  confidence.max_steps = 10;
  confidence.confirmations = 3;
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
      {"n by model confidence 0 to 10",
       [confidence](DynaRunConfig& c) { c.planning_confidence = confidence; }},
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
  ExperimentResult e;
  e.name = "dyna-improvements";
  e.question =
      "How does each improvement compare with plain Dyna-Q (n = " + n_text +
      ", epsilon 0.1, Q0 = 0) on the "
      "non-slippery 8x8: a Q baseline, epsilon schedules, Boltzmann, a count bonus, optimism, n "
      "over time (by episode or by model confidence), reward shaping, prioritized sweeping? "
      "Medians over " +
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
  std::map<std::string, DynaSummary> by;
  for (std::size_t k = 0; k < variants.size(); ++k) {
    DynaRunConfig c = base;
    variants[k].change(c);
    const DynaRun r = run_dyna(c);
    const DynaSummary& m = r.summary;
    by[variants[k].label] = m;
    t.labels.push_back(variants[k].label);
    t.rows.push_back({m.shaping_changes_task ? 1.0 : 0.0, nan_if_never(m.n1_median),
                      nan_if_never(m.n2_median), nan_if_never(m.first_optimal_episode_median),
                      nan_if_never(m.updates_to_optimal_median), double(m.optimal_reached),
                      m.final_success_probability_median, m.wall_seconds});
    if (s.progress) s.progress(static_cast<int>(k + 1), static_cast<int>(variants.size()));
  }
  const double inf = std::numeric_limits<double>::infinity();
  const auto val = [&](const std::optional<double>& v) { return v.value_or(inf); };
  const DynaSummary& plain = by.at("dyna (plain)");
  const double plain_first = val(plain.first_optimal_episode_median);
  const double plain_updates = val(plain.updates_to_optimal_median);
  // "Better" by the first optimal episode, a seed that never gets there as +inf.
  const auto verdict_by = [inf](double ours, double reference) {
    if (ours == inf) return "refutes";  // never optimal (in more than half the seeds)
    if (reference == inf || ours <= 0.8 * reference) return "confirms";
    if (ours <= 1.05 * reference) return "partly";
    return "refutes";
  };
  {
    const DynaSummary& b = by.at("baseline Q0 = 0.5");
    const DynaSummary& o = by.at("optimistic (greedy Q0 = 1)");
    FindingBuilder f;
    f << "A Q baseline of 0.5 (every untried action looks better than a tried one) brings N1 from "
      << num_or_never(f, "n1_plain", plain.n1_median) << " to "
      << num_or_never(f, "n1_baseline", b.n1_median) << " and the first optimal episode from "
      << num_or_never(f, "first_optimal_plain", plain.first_optimal_episode_median) << " to "
      << num_or_never(f, "first_optimal_baseline", b.first_optimal_episode_median)
      << "; greedy with Q0 = 1 gets N1 = " << num_or_never(f, "n1_optimistic", o.n1_median)
      << ". It works as optimism: planning spreads the baseline through the model.";
    e.findings.push_back(f.done(verdict_by(val(b.first_optimal_episode_median), plain_first),
                                "a baseline added to the Q-values helps"));
  }
  {
    std::string best;
    double best_first = inf;
    double lo_n1 = inf, hi_n1 = 0.0;
    for (const char* name :
         {"epsilon-linear", "epsilon-exp", "epsilon-inverse-step", "boltzmann", "ucb"}) {
      const DynaSummary& m = by.at(name);
      const double fo = val(m.first_optimal_episode_median);
      if (fo < best_first || best.empty()) {
        best_first = fo;
        best = name;
      }
      lo_n1 = std::min(lo_n1, val(m.n1_median));
      hi_n1 = std::max(hi_n1, val(m.n1_median));
    }
    FindingBuilder f;
    f << "Over " << f.num("seeds", base.seeds)
      << " seeds, epsilon schedules, Boltzmann and the count bonus leave median N1 between "
      << num_or_never(f, "n1_min", optional_of(lo_n1 == inf ? std::nan("") : lo_n1)) << " and "
      << num_or_never(f, "n1_max", optional_of(hi_n1 == inf ? std::nan("") : hi_n1)) << " (plain "
      << num_or_never(f, "n1_plain", plain.n1_median)
      << "): with all Q at 0 every one of them is a random walk until the first goal. The best, "
      << best << ", is optimal from episode "
      << num_or_never(f, "first_optimal_best",
                      optional_of(best_first == inf ? std::nan("") : best_first))
      << " against " << num_or_never(f, "first_optimal_plain", plain.first_optimal_episode_median)
      << ".";
    e.findings.push_back(f.done(verdict_by(best_first, plain_first),
                                "changing epsilon over time or another policy helps"));
  }
  {
    const DynaSummary& g = by.at("n grows 0 to 50");
    std::optional<double> lo_n1, hi_n1;
    for (const char* name : {"dyna (plain)", "n grows 0 to 50", "n shrinks 50 to 5",
                             "n by model confidence 0 to 10"}) {
      const auto v = by.at(name).n1_median;
      lo_n1 = !lo_n1 ? v : v ? std::min(*lo_n1, *v) : lo_n1;
      hi_n1 = !hi_n1 ? v : v ? std::max(*hi_n1, *v) : hi_n1;
    }
    const DynaSummary& sh = by.at("n shrinks 50 to 5");
    const DynaSummary& c = by.at("n by model confidence 0 to 10");
    FindingBuilder f;
    f << "Median updates to the optimal policy over " << f.num("seeds", base.seeds)
      << " seeds: plain n = " << n_text << " "
      << num_or_never(f, "updates_plain", plain.updates_to_optimal_median) << ", n growing 0 to 50 "
      << num_or_never(f, "updates_grow", g.updates_to_optimal_median) << ", shrinking 50 to 5 "
      << num_or_never(f, "updates_shrink", sh.updates_to_optimal_median)
      << ", by model confidence (0 to 10) "
      << num_or_never(f, "updates_confidence", c.updates_to_optimal_median)
      << "; first optimal episodes "
      << num_or_never(f, "first_plain", plain.first_optimal_episode_median) << ", "
      << num_or_never(f, "first_grow", g.first_optimal_episode_median) << ", "
      << num_or_never(f, "first_shrink", sh.first_optimal_episode_median) << ", "
      << num_or_never(f, "first_confidence", c.first_optimal_episode_median)
      << ". N1 stays between " << num_or_never(f, "n1_min", lo_n1) << " and "
      << num_or_never(f, "n1_max", hi_n1)
      << ": n over time can only trade updates against the episodes after the first goal.";
    bool fewer_updates = false, earlier = false;
    for (const DynaSummary* m : {&g, &sh, &c}) {
      const double u = val(m->updates_to_optimal_median);
      const double fo = val(m->first_optimal_episode_median);
      fewer_updates =
          fewer_updates || (u < inf && (plain_updates == inf || u <= 0.8 * plain_updates));
      earlier = earlier || (fo < inf && (plain_first == inf || fo <= 0.8 * plain_first));
    }
    e.findings.push_back(f.done(fewer_updates && earlier   ? "confirms"
                                : fewer_updates || earlier ? "partly"
                                                           : "refutes",
                                "changing n over time helps"));
  }
  {
    const DynaSummary& p = by.at("potential shaping");
    const DynaSummary& step = by.at("step penalty (changes task)");
    FindingBuilder f;
    f << "Potential shaping (F = gamma Phi(s') - Phi(s), policy-preserving) brings N1 from "
      << num_or_never(f, "n1_plain", plain.n1_median) << " to "
      << num_or_never(f, "n1_potential", p.n1_median) << " and the first optimal episode to "
      << num_or_never(f, "first_optimal_potential", p.first_optimal_episode_median)
      << "; the homework's step penalty changes the task (a quick hole beats a long walk): "
      << f.num("optimal_seeds_step_penalty", step.optimal_reached) << " of "
      << f.num("seeds", base.seeds) << " seeds end optimal.";
    e.findings.push_back(f.done(verdict_by(val(p.first_optimal_episode_median), plain_first),
                                "modifying the reward function helps"));
  }
  {
    const DynaSummary& p = by.at("ps");
    const double pu = val(p.updates_to_optimal_median);
    FindingBuilder f;
    if (pu < inf && plain_updates < inf) {
      f << "Prioritized sweeping reaches the optimal policy after " << f.num("updates_ps", pu)
        << " value updates against " << f.num("updates_plain", plain_updates)
        << " for Dyna-Q (a factor " << f.num("ratio", plain_updates / pu) << "), with N1 "
        << (p.n1_median == plain.n1_median ? "unchanged at " : "at ")
        << num_or_never(f, "n1_ps", p.n1_median)
        << ": it spends planning only where a value changed.";
    } else {
      f << "Prioritized sweeping over " << f.num("seeds", base.seeds)
        << " seeds: updates to optimal "
        << num_or_never(f, "updates_ps", p.updates_to_optimal_median) << ", Dyna-Q "
        << num_or_never(f, "updates_plain", plain.updates_to_optimal_median)
        << " (more than half the seeds never optimal for one of them).";
    }
    const std::string v = !(pu < inf)               ? "refutes"
                          : plain_updates >= 5 * pu ? "confirms"
                          : plain_updates > pu      ? "partly"
                                                    : "refutes";
    e.findings.push_back(f.done(v, "prioritized sweeping helps (fewer updates)"));
  }
  e.tables.push_back(
      {"", "per variant: medians of N1, N2, first optimal episode, updates to it", std::move(t)});
  return e;
}

}  // namespace lookahead::rl::detail

namespace lookahead::rl {

std::vector<ExperimentParam> dyna_experiment_params(const std::string& name) {
  if (name == "dyna-planning")
    return {{"planning", "planning steps n per real step, one run per n (0: Q-learning)", 0, 1000,
             true, true},
            {"episodes", "episodes per seed", 1, 100000, true, false}};
  if (name == "dyna-slippery")
    return {{"planning",
             "planning steps n of the Dyna-Q agents and prioritized sweeping (the top of the "
             "confidence schedule; 'tuned' keeps 50)",
             1, 1000, true, false},
            {"episodes", "episodes per seed", 1, 100000, true, false}};
  if (name == "dyna-improvements")
    return {{"planning", "planning steps n of plain Dyna-Q and the variants that keep it", 1, 1000,
             true, false},
            {"episodes", "episodes per seed", 1, 100000, true, false}};
  if (name == "dyna-maze")
    return {{"episodes", "episodes per run (Figure 8.2 shows 50)", 12, 100000, true, false}};
  if (name == "dyna-ps-maze")
    return {{"max_k", "largest maze scale k (the maze with each cell replaced by k x k cells)", 1,
             8, true, false}};
  if (name == "dyna-changing-maze")
    return {{"blocking_planning", "planning steps n on the blocking maze", 0, 1000, true, false},
            {"shortcut_planning", "planning steps n on the shortcut maze", 0, 1000, true, false}};
  const auto names = dyna_experiment_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw make_error("unknown dyna experiment '", name, "' (valid: ", join(names), ")");
  return {};
}

}  // namespace lookahead::rl
