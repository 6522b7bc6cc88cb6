// search-pendulum: the Pendulum-v1 swing-up by pUCT over the true simulator
// (a finite torque set) with a fitted cost-to-go at the leaves — the terminal
// value MPC uses (grid DP targets on cubic B-splines) — against iLQR MPC and
// the best open-loop cost of the same starts, both computed here.
#include <algorithm>
#include <array>
#include <numbers>
#include <string>
#include <vector>

#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/rl/search/pendulum_search.hpp>
#include <lookahead/solvers/pendulum_value_targets.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace search_common;
using search::PendulumSearchEpisode;
using search::PendulumSearchOptions;

// The two starts, hanging down at rest and moving, with their step counts.
struct Start {
  double theta_dot;
  int steps;
};
constexpr std::array<Start, 2> kStarts{{{0.0, 200}, {1.0, 500}}};

// What the search is compared with on each start: the total reward of iLQR
// MPC with T = 10 at `lookahead mpc`'s defaults, and the best open-loop cost
// of the same swing-up (reference_swingup_cost).
struct Comparison {
  double mpc_reward = 0.0;
  double optimal_cost = 0.0;
};

std::array<Comparison, kStarts.size()> compare(const ExperimentSettings& s) {
  std::array<Comparison, kStarts.size()> out;
  parallel_for(static_cast<int>(kStarts.size()), s.threads, [&](int i) {
    const Start& st = kStarts[static_cast<std::size_t>(i)];
    const Vec init{{std::numbers::pi, st.theta_dot}};
    PendulumMpcConfig c;
    c.horizon = 10;
    c.steps = st.steps;
    c.init = init;
    out[static_cast<std::size_t>(i)] = {run_pendulum_mpc(c).metrics.total_reward,
                                        reference_swingup_cost(init, st.steps)};
  });
  return out;
}

struct Config {
  int torques;
  int simulations;
  bool value;
};

// The profile's hand-picked runs, or with `torques` or `simulations` set a
// grid: every (torques, simulations) pair with the fitted value, then the
// main pair (5 and 100 when the grid has them) without it.
std::vector<Config> configs_of(const ExperimentSettings& s) {
  if (s.params.count("torques") || s.params.count("simulations")) {
    const std::vector<int> ts = s.int_sweep("search-pendulum", "torques", {5});
    const std::vector<int> ns = s.int_sweep("search-pendulum", "simulations", {100});
    std::vector<Config> configs;
    for (int tq : ts)
      for (int n : ns) configs.push_back({tq, n, true});
    const bool has5 = std::find(ts.begin(), ts.end(), 5) != ts.end();
    const bool has100 = std::find(ns.begin(), ns.end(), 100) != ns.end();
    configs.push_back({has5 ? 5 : ts.front(), has100 ? 100 : ns.front(), false});
    return configs;
  }
  return by_profile(s, std::vector<Config>{{5, 25, true}, {5, 100, true}, {5, 100, false}},
                    std::vector<Config>{{3, 100, true},
                                        {5, 25, true},
                                        {5, 100, true},
                                        {9, 100, true},
                                        {5, 400, true},
                                        {5, 100, false}},
                    std::vector<Config>{{3, 100, true},
                                        {5, 25, true},
                                        {5, 100, true},
                                        {9, 100, true},
                                        {5, 400, true},
                                        {9, 400, true},
                                        {5, 100, false}});
}

ExperimentResult run(const ExperimentSettings& s) {
  ExperimentResult out;
  // The leaf value is MPC's grid value: a grid DP's own nodes, interpolated
  // as the DP does (nothing fitted; the B-spline fit was the leaf value
  // before, docs/rl.md compares the two).
  PendulumTerminalValueOptions vo;
  vo.dp.angles = int_number(s, "dp_angles", by_profile(s, 128, 256, 512));
  vo.dp.speeds = int_number(s, "dp_speeds", by_profile(s, 81, 161, 321));
  vo.dp.threads = std::max(1, s.threads);
  vo.basis.kind = ValueBasisKind::Grid;
  ValueFitReport fit;
  const PeriodicValueFunction value = fit_pendulum_terminal_value(vo, &fit);
  s.report_progress(1, 2);
  const std::vector<Config> configs = configs_of(s);
  const std::array<Comparison, kStarts.size()> against = compare(s);
  const PeriodicValueFunction zero(value.basis(), Vec::Zero(value.weights().size()),
                                   value.dynamics_tag());
  auto t = make_table(
      "",
      "Closed-loop total reward of pUCT with leaf value −V (fitted cost-to-go) "
      "or 0, by torque set and simulations, with iLQR MPC (T = 10) and the "
      "optimal cost of the same start",
      {"theta_dot0", "steps", "torques", "simulations", "fitted_value", "total_reward",
       "final_max_abs_angle", "held_upright", "seconds", "mpc_ilqr_reward", "optimal_cost"});
  const std::size_t n_starts = kStarts.size();
  std::vector<PendulumSearchEpisode> runs(configs.size() * n_starts);
  parallel_for(static_cast<int>(runs.size()), s.threads, [&](int i) {
    const Config& c = configs[static_cast<std::size_t>(i) / n_starts];
    const Start& st = kStarts[static_cast<std::size_t>(i) % n_starts];
    PendulumSearchOptions po;
    po.simulations = c.simulations;
    po.torques = c.torques;
    po.seed = run_seed(s, i);
    runs[static_cast<std::size_t>(i)] = search::run_pendulum_search(
        c.value ? value : zero, Vec{{std::numbers::pi, st.theta_dot}}, st.steps, po);
  });
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Config& c = configs[i / n_starts];
    const Start& st = kStarts[i % n_starts];
    const Comparison& cmp = against[i % n_starts];
    const PendulumSearchEpisode& e = runs[i];
    t.table.rows.push_back({st.theta_dot, double(st.steps), double(c.torques),
                            double(c.simulations), c.value ? 1.0 : 0.0, e.total_reward,
                            e.final_max_abs_angle, e.final_max_abs_angle < 0.3 ? 1.0 : 0.0,
                            e.seconds, cmp.mpc_reward, cmp.optimal_cost});
    // No commas: the label is a CSV field.
    t.table.labels.push_back(std::to_string(c.torques) + "T " + std::to_string(c.simulations) +
                             "S w0=" + (st.theta_dot == 0.0 ? "0" : "1") +
                             (c.value ? "" : " no-V"));
  }
  out.tables.push_back(t);
  // The main run: the torques and simulations of the last (no-value) entry,
  // 5 and 100 unless a grid lacked them, with the fitted value.
  const Config& key = configs.back();
  std::size_t main = 0;
  for (std::size_t k = 0; k < configs.size(); ++k)
    if (configs[k].torques == key.torques && configs[k].simulations == key.simulations &&
        configs[k].value)
      main = k;
  const std::string main_name =
      std::to_string(key.torques) + " torques, " + std::to_string(key.simulations) + " simulations";
  auto traj = make_table("trajectory", "pUCT (" + main_name + ", fitted value) from (π, 0)",
                         {"step", "theta", "thetadot", "torque"});
  const PendulumSearchEpisode& e = runs[main * n_starts];
  for (std::size_t k = 0; k < e.theta.size(); ++k)
    traj.table.rows.push_back({double(k + 1), e.theta[k], e.thetadot[k], e.torque[k]});
  out.tables.push_back(traj);
  s.report_progress(2, 2);

  const auto& r0 = t.table.rows[main * n_starts];
  const auto& r1 = t.table.rows[main * n_starts + 1];
  const auto& nv = t.table.rows[(configs.size() - 1) * n_starts];
  const bool held = r0[7] > 0 && r1[7] > 0;
  FindingBuilder f;
  f << "With " << f.num("torques", key.torques) << " torques and "
    << f.num("simulations", key.simulations) << " simulations per move the search "
    << (held ? "swung up and held" : "did not swing up and hold on both starts")
    << " (largest |θ| over the last 50 steps from (π, 0) " << f.num("angle0", r0[6])
    << " rad): total reward " << f.num("reward0", r0[5]) << " over 200 steps from (π, 0), against "
    << f.num("mpc0", r0[9]) << " for iLQR MPC with T = 10 and the optimum's −"
    << f.num("opt0", r0[10]) << "; " << f.num("reward1", r1[5])
    << " over 500 steps from (π, 1), against " << f.num("mpc1", r1[9]) << " and −"
    << f.num("opt1", r1[10]) << ". Without the fitted value (leaf value 0) it got "
    << f.num("reward_novalue", nv[5])
    << ": the tree is a few steps deep, the swing-up takes "
       "dozens, and only the cost-to-go sees past the tree.";
  // Each start is one deterministic episode; held_upright is 1 or 0.
  for (const auto* row : {&r0, &r1})
    f.add({.name = row == &r0 ? "held_pi" : "held_pi_1",
           .what = row == &r0 ? "held upright (1) or not (0), minus ½, from (π, 0)" : "from (π, 1)",
           .effect = (*row)[7] - 0.5,
           .deterministic = true});
  out.findings.push_back(f.judged("pendulum-fitted-value"));
  FindingBuilder g;
  g << "The value is a grid DP's " << g.num("samples", fit.samples)
    << " nodes, interpolated as the DP does (its error at the nodes "
    << g.num("rmse", fit.train_rmse) << ").";
  out.findings.push_back(g.done());
  // The fit's numbers live in a small table of their own.
  auto ft = make_table("fit", "The value: the grid DP's nodes and the error at them",
                       {"samples", "train_rmse"});
  ft.table.rows.push_back({double(fit.samples), fit.train_rmse});
  out.tables.push_back(ft);
  return out;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "search-pendulum";
  s.family = "search";
  s.title =
      "Pendulum-v1 swing-up by MCTS (pUCT over the true simulator, discretised torques) with a "
      "fitted cost-to-go at the leaves, against MPC";
  s.questions = {"1.5"};
  s.params = {
      {"dp_angles", "angle nodes of the value's grid DP", 8, 4096, true, false},
      {"dp_speeds", "speed nodes of the value's grid DP", 3, 4096, true, false},
      {"torques",
       "torque-set sizes; with simulations, a grid of runs in place of the profile's hand-picked "
       "set",
       2, 64, true, true},
      {"simulations", "simulations per move; with torques, the grid", 1, 100000, true, true}};
  Panel reward{"configuration", "total reward", {labelled("total_reward", "pUCT")}};
  Panel angle{"configuration",
              "max |θ| over the last 50 steps [rad]",
              {labelled("final_max_abs_angle", "pUCT")}};
  Series theta = lp("step", "theta", "θ [rad]");
  Series thetadot = lp("step", "thetadot", "θ̇ [rad/s]");
  Series torque = lp("step", "torque", "u");
  theta.style = thetadot.style = Series::Style::Lines;
  torque.style = Series::Style::Steps;
  s.figures = {{"",
                "Pendulum-v1 swing-up by pUCT from θ = π (T: torques, S: simulations per move, "
                "w0: start speed; no-V: leaf value 0)",
                {reward, angle}},
               {"trajectory",
                "pUCT swing-up from (π, 0): 5 torques, 100 simulations",
                {{"step", "state", {theta, thetadot}}, {"step", "torque", {torque}}}}};
  s.expected_seconds = {2, 3, 6};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
