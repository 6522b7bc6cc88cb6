// search-temperature: the move distribution one pUCT search's visit counts
// give at each temperature τ, and the closed-loop CartPole return at that τ.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/sampling.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace search_common;
using search::Puct;
using search::SearchResult;
using search::SimulatorModel;
using search::visit_distribution;

double entropy(const std::vector<double>& p) {
  double h = 0.0;
  for (const double x : p)
    if (x > 0) h -= x * std::log(x);
  return h;
}

ExperimentResult run(const ExperimentSettings& s) {
  ExperimentResult out;
  const std::vector<double> taus =
      s.sweep("search-temperature", "temperature", {0.0, 0.25, 0.5, 1.0, 2.0}, 2);
  const int seeds = s.seeds_or(by_profile(s, 2, 5, 10));
  CartPoleSearch cp;
  cp.simulations = int_number(s, "simulations", by_profile(s, 30, 50, 100));
  cp.max_steps = by_profile(s, 60, 500, 500);
  // One search from a fixed state gives the visit counts; each τ turns them
  // into a move distribution.
  auto env = make_env("cartpole");
  env->reset(run_seed(s, 9));
  SimulatorModel m(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 3});
  Puct p({.simulations = 200, .discount = 1.0, .dirichlet_fraction = 0.0, .seed = 5});
  const SearchResult r = p.search(m, *env);
  auto t = make_table("",
                      "pUCT on CartPole-v1: the move distribution of one search's visit "
                      "counts, and the closed-loop return, against τ",
                      {"temperature", "p_most_visited", "entropy", "mean_return", "return_std",
                       "visits_action0", "visits_action1"});
  int done = 0;
  for (const double tau : taus) {
    const std::vector<double> pi = visit_distribution(r.visit_counts, tau);
    const EpisodeStats e = episodes(
        s, seeds, [&](std::uint64_t seed) { return puct_cartpole(cp, 1.25, tau, seed); },
        100 * done);
    t.table.rows.push_back({tau, *std::max_element(pi.begin(), pi.end()), entropy(pi),
                            e.mean_return, e.std_return, double(r.visit_counts[0]),
                            double(r.visit_counts[1])});
    s.report_progress(++done, static_cast<int>(taus.size()));
  }
  out.tables.push_back(t);
  const auto& rows = t.table.rows;
  // The lowest and highest τ of the sweep, and τ = 1 between them when it was run.
  std::vector<std::size_t> shown{0};
  const std::size_t one = find_value(taus, 1.0);
  if (one > 0 && one + 1 < taus.size()) shown.push_back(one);
  shown.push_back(taus.size() - 1);
  const auto tau = [&](std::size_t i) { return label_of(taus[i]); };
  const auto at_each = [&](FindingBuilder& b, const std::string& name, std::size_t col) {
    for (std::size_t j = 0; j < shown.size(); ++j)
      b << (j == 0                  ? ""
            : j + 1 == shown.size() ? " and "
                                    : ", ")
        << b.num(name + tau(shown[j]), rows[shown[j]][col]) << " at τ = " << tau(shown[j]);
  };
  FindingBuilder f;
  f << "From visit counts " << f.num("visits_0", r.visit_counts[0]) << " / "
    << f.num("visits_1", r.visit_counts[1]) << " the most visited move is played with probability ";
  at_each(f, "p_tau", 1);
  f << " (entropy " << f.num("h_tau" + tau(0), rows[0][2]) << " to "
    << f.num("h_tau" + tau(taus.size() - 1), rows.back()[2]) << "). The return was ";
  at_each(f, "return_tau", 3);
  f << ": sampling spends moves on exploration, which data collection early in "
       "training wants and evaluation (or late training) does not — hence lowering τ.";
  Evidence gap =
      mean_difference("return_gap", "return at the lowest τ minus at the highest", rows[0][3],
                      rows[0][4], seeds, rows.back()[3], rows.back()[4], seeds);
  gap.ceiling = rows[0][3] == cp.max_steps && rows.back()[3] == cp.max_steps;  // both at the cap
  f.add(gap);
  // The policy's entropy is computed from one set of visit counts: exact.
  f.add({.name = "entropy_gap",
         .what = "entropy at the highest τ minus at the lowest",
         .effect = rows.back()[2] - rows[0][2],
         .deterministic = true});
  out.findings.push_back(f.judged("temperature-greedy-explores"));
  return out;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "search-temperature";
  s.family = "search";
  s.title = "Q8: how temperature shapes the final move selection";
  s.questions = {"1.8"};
  s.params = {
      {"temperature", "move-selection temperatures τ (0: the most visited move)", 0, 100, false,
       true},
      {"simulations", "simulations per move of the closed-loop episodes", 1, 100000, true, false}};
  s.figures = {
      {"",
       "pUCT: temperature against the move distribution and the return",
       {{"temperature",
         "move distribution",
         {lp("temperature", "p_most_visited", "p(most visited)"),
          lp("temperature", "entropy", "entropy [nats]")}},
        {"temperature", "CartPole-v1 return", {lp("temperature", "mean_return", "mean")}}}}};
  s.expected_seconds = {1, 1, 4};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
