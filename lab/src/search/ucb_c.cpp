// search-ucb-c: the exploration constant c of UCB1 (UCT on CartPole and the
// 4x4 lake) and c1 of pUCT (CartPole) against the return and the shape of
// the tree.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/search_statistics.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace search_common;
using search::Puct;
using search::SimulatorModel;
using search::TreeShape;
using search::Uct;

constexpr double kSqrt2 = 1.4142135623730951;

// The row with the largest value in column `col` (the first of equals).
std::size_t best_row(const std::vector<std::vector<double>>& rows, std::size_t col) {
  std::size_t b = 0;
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i][col] > rows[b][col]) b = i;
  return b;
}

// The findings on the UCT table: the best c per world against √2, and the
// tree's shape at the ends of the sweep.
void uct_findings(const std::vector<double>& cs, const std::vector<std::vector<double>>& rows,
                  const std::vector<double>& lake_steps_se, int seeds, double max_steps,
                  ExperimentResult& out) {
  auto column = [&](std::size_t col) {
    std::vector<double> v;
    for (const auto& r : rows) v.push_back(r[col]);
    return v;
  };
  std::vector<double> cp_se, lake_se;
  for (const auto& r : rows) {
    cp_se.push_back(r[2] / std::sqrt(double(seeds)));
    lake_se.push_back(proportion_se(r[5], seeds));
  }
  const std::size_t bc = best_row(rows, 1);
  // √2 is what the claim is about; a sweep without it (1.414 counts) tests nothing.
  const std::size_t sqrt2 = find_value(cs, kSqrt2, 5e-4);
  const bool has_sqrt2 = sqrt2 < cs.size();
  const std::string c_lo = label_of(cs.front()), c_hi = label_of(cs.back());
  {
    FindingBuilder f;
    f << "On CartPole the mean return was " << f.num("cp_return_c" + c_lo, rows[0][1])
      << " with c = " << c_lo << (has_sqrt2 ? ", " : " and ");
    if (has_sqrt2) f << f.num("cp_return_sqrt2", rows[sqrt2][1]) << " with c = √2 and ";
    f << f.num("cp_return_best", rows[bc][1])
      << " with the best c = " << f.num("cp_best_c", rows[bc][0])
      << (has_sqrt2 ? "." : " (c = √2 was not in this sweep).")
      << " UCB1's √2 is the constant of rewards in [0, 1]; CartPole's returns are step counts "
         "in the tens, so c must scale with the return range.";
    if (has_sqrt2)
      f.add(best_row_evidence("cp_sqrt2_vs_best", "return at c = √2 minus the best other c's",
                              column(1), cp_se, sqrt2, seeds, false, max_steps));
    out.findings.push_back(has_sqrt2 ? f.judged("ucb-sqrt2-cartpole") : f.done());
  }
  {
    const std::size_t bl = best_row(rows, 5);
    FindingBuilder f;
    f << "On the 4x4 FrozenLake (rewards in [0, 1]) the success rate was ";
    if (has_sqrt2) f << f.num("lake_success_sqrt2", rows[sqrt2][5]) << " with c = √2 and ";
    f << f.num("lake_success_best", rows[bl][5])
      << " at the best c = " << f.num("lake_best_c", rows[bl][0])
      << (has_sqrt2 ? "." : " (c = √2 was not in this sweep).");
    if (has_sqrt2) {
      // √2 is the optimum if it succeeds most; at a tie in success, if it
      // also gets there in fewer steps.
      f.add(best_row_evidence("lake_sqrt2_vs_best", "success at c = √2 minus the best other c's",
                              column(5), lake_se, sqrt2, seeds, false, 1.0));
      // Among the c that succeed as often as √2 (an episode that falls in a
      // hole is short), fewer steps is better.
      std::vector<double> steps = column(6);
      bool tied = false;
      for (std::size_t i = 0; i < rows.size(); ++i) {
        if (rows[i][5] != rows[sqrt2][5]) steps[i] = std::nan("");
        tied = tied || (i != sqrt2 && rows[i][5] == rows[sqrt2][5]);
      }
      if (tied) {
        f << " Among the c with that success rate the mean episode took "
          << f.num("lake_steps_sqrt2", rows[sqrt2][6]) << " steps with c = √2.";
        f.add(best_row_evidence("lake_steps_sqrt2_vs_best",
                                "steps at c = √2 minus the fewest of another c as successful",
                                steps, lake_steps_se, sqrt2, seeds, true));
      }
    }
    out.findings.push_back(has_sqrt2 ? f.judged("ucb-sqrt2-lake") : f.done());
  }
  FindingBuilder f;
  f << "Small c exploits: on CartPole the most visited root action took "
    << f.num("share_c" + c_lo, rows[0][4]) << " of the visits at c = " << c_lo << " and "
    << f.num("share_c" + c_hi, rows.back()[4]) << " at c = " << c_hi
    << ", and the tree reached depth " << f.num("depth_c" + c_lo, rows[0][3]) << " against "
    << f.num("depth_c" + c_hi, rows.back()[3])
    << ": larger c spreads the visits and keeps the tree shallow.";
  // One seeded search per c: deterministic, with a stated tolerance.
  Evidence share{.name = "share_drop",
                 .what = "visit share at the smallest c minus at the largest",
                 .effect = rows[0][4] - rows.back()[4],
                 .tolerance = 0.02,
                 .deterministic = true};
  Evidence depth{.name = "depth_drop",
                 .what = "; depth at the smallest c minus at the largest",
                 .effect = rows[0][3] - rows.back()[3],
                 .tolerance = 0.0,
                 .deterministic = true};
  f.add(share);
  f.add(depth);
  out.findings.push_back(f.judged("ucb-c-explores"));
}

ExperimentResult run(const ExperimentSettings& s) {
  ExperimentResult out;
  const int seeds = s.seeds_or(by_profile(s, 2, 5, 10));
  CartPoleSearch cp;
  cp.simulations = int_number(s, "simulations", by_profile(s, 30, 100, 200));
  cp.max_steps = by_profile(s, 60, 500, 500);
  const int lake_sims = cp.simulations;
  const std::vector<double> cs =
      s.sweep("search-ucb-c", "c", {0.0, 0.5, kSqrt2, 5.0, 20.0, 50.0}, 2);
  const std::vector<double> c1s = s.sweep("search-ucb-c", "c1", {0.1, 0.5, 1.25, 2.5, 5.0}, 2);
  auto uct = make_table(
      "",
      "UCT on CartPole-v1 (returns are step counts) and FrozenLake "
      "4x4 (rewards in [0, 1], γ = 0.95) against c; tree shape at the start",
      {"c", "cartpole_return", "cartpole_return_std", "cartpole_max_depth", "cartpole_best_share",
       "lake_success", "lake_steps", "lake_max_depth", "lake_best_share"});
  std::vector<double> lake_steps_se;
  int done = 0;
  const int total = static_cast<int>(cs.size() + c1s.size());
  for (const double c : cs) {
    CartPoleSearch x = cp;
    x.c = c;
    const EpisodeStats e = episodes(
        s, seeds, [&](std::uint64_t seed) { return uct_cartpole(x, seed); }, 0);
    const EpisodeStats l = episodes(
        s, seeds, [&](std::uint64_t seed) { return uct_lake("4x4", lake_sims, c, seed, 100); },
        1000);
    // Tree shape of one search from each start.
    auto env = make_env("cartpole");
    env->reset(run_seed(s, 7));
    SimulatorModel m(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 3});
    Uct u({.simulations = cp.simulations, .exploration = c, .discount = 1.0, .seed = 5});
    const TreeShape shape = measure_tree_shape(u, m, *env);
    auto lake = make_env("frozenlake", "4x4", false);
    lake->reset(0);
    SimulatorModel lm(*lake, {.discount = 0.95, .rollout_depth = 30, .seed = 3});
    Uct lu({.simulations = lake_sims, .exploration = c, .discount = 0.95, .seed = 5});
    const TreeShape lshape = measure_tree_shape(lu, lm, *lake);
    uct.table.rows.push_back({c, e.mean_return, e.std_return, double(shape.max_depth),
                              shape.best_action_visit_share, l.success, l.mean_steps,
                              double(lshape.max_depth), lshape.best_action_visit_share});
    lake_steps_se.push_back(l.std_steps / std::sqrt(double(seeds)));
    s.report_progress(++done, total);
  }
  out.tables.push_back(uct);

  auto puct =
      make_table("puct", "pUCT on CartPole-v1 against c1 (c2 = 19652, no noise)",
                 {"c1", "cartpole_return", "cartpole_return_std", "max_depth", "best_share"});
  for (const double c1 : c1s) {
    const EpisodeStats e = episodes(
        s, seeds, [&](std::uint64_t seed) { return puct_cartpole(cp, c1, 0.0, seed); }, 2000);
    auto env = make_env("cartpole");
    env->reset(run_seed(s, 7));
    SimulatorModel m(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 3});
    Puct p({.simulations = cp.simulations,
            .discount = 1.0,
            .c1 = c1,
            .dirichlet_fraction = 0.0,
            .seed = 5});
    const TreeShape shape = measure_tree_shape(p, m, *env);
    puct.table.rows.push_back(
        {c1, e.mean_return, e.std_return, double(shape.max_depth), shape.best_action_visit_share});
    s.report_progress(++done, total);
  }
  out.tables.push_back(puct);

  uct_findings(cs, uct.table.rows, lake_steps_se, seeds, cp.max_steps, out);
  const auto& pr = puct.table.rows;
  const std::size_t b = best_row(pr, 1);
  const std::size_t def = find_value(c1s, 1.25);
  FindingBuilder f;
  f << "pUCT's c1 works on min-max normalised values, so its scale does not depend on the "
       "reward: the return was "
    << f.num("puct_low", pr.front()[1]) << " at c1 = " << f.num("c1_low", pr.front()[0])
    << (def < c1s.size() ? ", " : " and ");
  if (def < c1s.size()) f << f.num("puct_default", pr[def][1]) << " at the default c1 = 1.25 and ";
  f << f.num("puct_high", pr.back()[1]) << " at c1 = " << f.num("c1_high", pr.back()[0])
    << " (best " << f.num("puct_best", pr[b][1]) << " at c1 = " << f.num("c1_best", pr[b][0])
    << "). Tune c (or c1) on the return, from a grid spanning the return range.";
  out.findings.push_back(f.note("1.7"));
  return out;
}

// c runs from 0 (no exploration) to 50: evenly spaced, labelled by value
// (a log axis would lose c = 0, a linear one crowd 0, 0.5 and sqrt 2).
const char* const kC = "exploration constant c (evenly spaced)";
Series by_c(const std::string& y, const std::string& title) {
  Series s = lp("", y, title);
  s.xtics = {"c"};
  return s;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "search-ucb-c";
  s.family = "search";
  s.title =
      "Q2, Q7: how the exploration constant (c of UCB1, c1 of pUCT) changes the search and the "
      "return";
  s.questions = {"1.2", "1.7"};
  s.params = {
      {"c", "UCB1 exploration constants c of UCT (√2 ≈ 1.414 is the claim's)", 0, 1000, false,
       true},
      {"c1", "pUCT exploration constants c1 (1.25 is the default)", 1e-3, 1000, false, true},
      {"simulations", "simulations per move (CartPole and FrozenLake)", 1, 100000, true, false}};
  s.figures = {
      {"",
       "UCT: exploration constant c against return and tree shape",
       {{kC, "CartPole-v1 return", {by_c("cartpole_return", "mean return")}},
        {kC, "FrozenLake 4x4 success", {by_c("lake_success", "success rate")}},
        {kC,
         "tree at the start",
         {by_c("cartpole_max_depth", "CartPole max depth"),
          by_c("lake_max_depth", "FrozenLake max depth")}},
        {kC,
         "visit share of the best root action",
         {by_c("cartpole_best_share", "CartPole"), by_c("lake_best_share", "FrozenLake")}}}},
      {"puct",
       "pUCT on CartPole-v1: c1 against return and tree depth",
       {{"c1", "mean return", {lp("c1", "cartpole_return", "return")}, true},
        {"c1", "max depth at the start", {lp("c1", "max_depth", "depth")}, true}}}};
  s.expected_seconds = {1, 4, 31};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
