// search-rollouts: what random rollouts contribute to a state's value on the
// non-slippery 4x4 lake, against its exact values, and UCT's root value with
// rollouts against exact (or noisy) values at the leaves.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/sampling.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace search_common;
using search::Inference;
using search::SimulatorModel;
using search::SimulatorModelOptions;
using search::Uct;

constexpr double kGamma = 0.95;
constexpr int kDepth = 30;

// Single rollouts from each non-terminal state, against the exact values.
ExperimentTable per_state_rollouts(const ExperimentSettings& s, const std::string& map,
                                   const LakeTruth& truth, int rollouts) {
  auto per_state =
      make_table("",
                 "Single random rollouts (depth 30, γ = 0.95) from each "
                 "non-terminal state of the non-slippery 4x4 lake, against the "
                 "exact random-policy and optimal values",
                 {"state", "optimal_value", "random_policy_value", "rollout_mean", "rollout_std",
                  "bias_vs_random_policy", "bias_vs_optimal", "rollouts"});
  const FrozenLakeMap lake_map = FrozenLakeMap::named(map);
  std::vector<int> states;
  for (int st = 0; st < lake_map.num_states(); ++st)
    if (!lake_map.is_terminal(st)) states.push_back(st);
  std::vector<std::vector<double>> rows(states.size());
  parallel_for(static_cast<int>(states.size()), s.threads, [&](int k) {
    const int st = states[static_cast<std::size_t>(k)];
    auto e = make_env("frozenlake", map, false);
    e->reset(0);
    e->set_state(Vec::Constant(1, st));
    SimulatorModel m(*e, {.discount = kGamma, .rollout_depth = kDepth, .seed = run_seed(s, k)});
    std::vector<double> values;
    Inference inf;
    for (int i = 0; i < rollouts; ++i) {
      m.begin_search();
      m.initial_inference(*e, inf);
      values.push_back(inf.value);
    }
    const double vr = truth.random_rollout[static_cast<std::size_t>(st)];
    const double vo = truth.optimal[static_cast<std::size_t>(st)];
    rows[static_cast<std::size_t>(k)] = {
        double(st),      vo, vr, mean(values), stddev(values), mean(values) - vr, mean(values) - vo,
        double(rollouts)};
  });
  for (auto& r : rows) per_state.table.rows.push_back(r);
  return per_state;
}

// The root value of UCT from the start with random rollouts, with the exact
// V* at the leaves (a perfect value network) and with V* plus noise.
ExperimentTable root_values(const ExperimentSettings& s, const std::string& map,
                            const LakeTruth& truth) {
  const std::vector<int> counts =
      s.int_sweep("search-rollouts", "simulations",
                  by_profile(s, std::vector<int>{4, 16, 64}, std::vector<int>{4, 16, 64, 256},
                             std::vector<int>{4, 16, 64, 256, 1024}),
                  1);
  const int seeds = s.seeds_or(by_profile(s, 6, 20, 40));
  const double v_start =
      truth.optimal[static_cast<std::size_t>(FrozenLakeMap::named(map).start_state())];
  auto root = make_table(
      "root",
      "UCT (c = 0.5) root value at the start against the exact V*, "
      "by leaf evaluation (mean, spread and bias over seeds)",
      {"simulations", "exact_value", "rollout_mean", "rollout_std", "rollout_bias", "value_mean",
       "value_std", "value_bias", "noisy_value_mean", "noisy_value_std", "noisy_value_bias"});
  for (const int n : counts) {
    std::array<std::vector<double>, 3> est;
    for (auto& e : est) e.assign(static_cast<std::size_t>(seeds), 0.0);
    parallel_for(seeds, s.threads, [&](int i) {
      for (int kind = 0; kind < 3; ++kind) {
        auto e = make_env("frozenlake", map, false);
        e->reset(0);
        SimulatorModelOptions mo{
            .discount = kGamma, .rollout_depth = kDepth, .seed = run_seed(s, 1000 + i)};
        auto noise = std::make_shared<Rng>(run_seed(s, 2000 + i));
        if (kind == 1)
          mo.value_function = [&truth](const Environment& x) {
            return truth.optimal[static_cast<std::size_t>(x.state()(0))];
          };
        if (kind == 2)
          mo.value_function = [&truth, noise](const Environment& x) {
            return truth.optimal[static_cast<std::size_t>(x.state()(0))] + 0.1 * noise->normal();
          };
        SimulatorModel m(*e, mo);
        Uct uct({.simulations = n,
                 .exploration = 0.5,
                 .discount = kGamma,
                 .seed = run_seed(s, 3000 + i)});
        est[static_cast<std::size_t>(kind)][static_cast<std::size_t>(i)] =
            uct.search(m, *e).root_value;
      }
    });
    root.table.rows.push_back({double(n), v_start, mean(est[0]), stddev(est[0]),
                               mean(est[0]) - v_start, mean(est[1]), stddev(est[1]),
                               mean(est[1]) - v_start, mean(est[2]), stddev(est[2]),
                               mean(est[2]) - v_start});
  }
  return root;
}

ExperimentResult run(const ExperimentSettings& s) {
  ExperimentResult out;
  const std::string map = "4x4";
  const LakeTruth truth = lake_truth(map, kGamma, kDepth);
  const int rollouts = int_number(s, "rollouts", by_profile(s, 200, 2000, 10000));
  out.tables.push_back(per_state_rollouts(s, map, truth, rollouts));
  s.report_progress(1, 2);
  out.tables.push_back(root_values(s, map, truth));
  s.report_progress(2, 2);

  const auto& ps = out.tables[0].table.rows;
  const int start_state = FrozenLakeMap::named(map).start_state();
  const auto start = std::find_if(
      ps.begin(), ps.end(), [&](const std::vector<double>& r) { return r[0] == start_state; });
  // The largest biases, signed as in the table.
  double max_bias_random = 0.0;
  double max_bias_optimal = 0.0;
  for (const auto& r : ps) {
    if (std::fabs(r[5]) > std::fabs(max_bias_random)) max_bias_random = r[5];
    if (std::fabs(r[6]) > std::fabs(max_bias_optimal)) max_bias_optimal = r[6];
  }
  {
    FindingBuilder f;
    f << "Over " << f.num("rollouts", rollouts)
      << " rollouts per state, the rollout mean misses the random policy's exact value by at most "
      << f.num("max_bias_random", max_bias_random)
      << " in any state (unbiased for that policy), but the optimal value by as much as "
      << f.num("max_bias_optimal", max_bias_optimal) << ": from the start it estimates "
      << f.num("start_rollout", (*start)[3])
      << " where V* = " << f.num("start_optimal", (*start)[1]) << ", with a spread of "
      << f.num("start_std", (*start)[4]) << " per rollout.";
    // At the start: the rollout mean matches the random policy's value
    // (within 0.01 and its noise) and falls short of V*.
    const double se = (*start)[4] / std::sqrt(double(rollouts));
    f.add({.name = "start_bias_random",
           .what = "the start's rollout mean minus the random policy's value",
           .effect = (*start)[5],
           .standard_error = se,
           .tolerance = 0.01,
           .n = rollouts,
           .predicts = Evidence::Predicts::Same});
    f.add({.name = "start_gap_optimal",
           .what = "V* minus the start's rollout mean",
           .effect = -(*start)[6],
           .standard_error = se,
           .n = rollouts});
    out.findings.push_back(f.judged("rollouts-unbiased"));
  }
  const auto& r = out.tables[1].table.rows.back();
  FindingBuilder f;
  f << "In the search, with " << f.num("sims", r[0]) << " simulations the root value from random "
    << "rollouts was " << f.num("rollout_mean", r[2]) << " (bias " << f.num("rollout_bias", r[4])
    << ", spread " << f.num("rollout_std", r[3]) << "), from exact values at the leaves "
    << f.num("value_mean", r[5]) << " (bias " << f.num("value_bias", r[7]) << ", spread "
    << f.num("value_std", r[6]) << ") and from values with noise of 0.1 "
    << f.num("noisy_mean", r[8]) << " (bias " << f.num("noisy_bias", r[10])
    << "): a value function removes the rollouts' bias toward the random policy, and a noisy "
       "one trades it for its own error. (What bias is left is UCT's: its root value averages "
       "the exploratory moves too.)";
  // How a value function enters the search: question 1.5.
  out.findings.push_back(f.note("1.5"));
  return out;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "search-rollouts";
  s.family = "search";
  s.title =
      "Q4, Q5: what random rollouts contribute to a position's value, against a value function "
      "at the leaves";
  s.questions = {"1.4", "1.5"};
  s.params = {{"rollouts", "random rollouts from each state", 1, 1e6, true, false},
              {"simulations", "simulations per UCT search from the start", 1, 1e6, true, true}};
  s.figures = {{"",
                "Random rollouts from each state of the 4x4 lake against exact values",
                {{"state",
                  "value",
                  {pts("state", "optimal_value", "V* (exact)"),
                   pts("state", "random_policy_value", "random policy (exact)"),
                   pts("state", "rollout_mean", "mean of rollouts")}}}},
               {"root",
                "UCT root value at the start by leaf evaluation",
                {{"simulations",
                  "root value",
                  {lp("simulations", "exact_value", "V* (exact)"),
                   lp("simulations", "rollout_mean", "random rollouts"),
                   lp("simulations", "value_mean", "exact value at leaves"),
                   lp("simulations", "noisy_value_mean", "value + noise 0.1")},
                  true},
                 {"simulations",
                  "standard deviation over seeds",
                  {lp("simulations", "rollout_std", "random rollouts"),
                   lp("simulations", "value_std", "exact value"),
                   lp("simulations", "noisy_value_std", "value + noise")},
                  true}}}};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
