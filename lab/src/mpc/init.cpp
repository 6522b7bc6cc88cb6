// mpc-init: start states (hanging, (pi, 1), horizontal, near upright,
// upright) against reward and swing-up step.
#include <utility>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace mpc_common;

ExperimentResult run(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics({"theta0", "thetadot0", "reward_per_step"});
  const std::vector<std::pair<double, double>> starts = {
      {kPi, 0.0}, {kPi, 1.0}, {kPi / 2, 0.0}, {0.3, 0.0}, {0.0, 0.0}};
  const int horizon = static_cast<int>(s.number("horizon", 10));
  const int iterations = static_cast<int>(s.number("lqr_iter", 10));
  for (std::size_t i = 0; i < starts.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.init = Vec{{starts[i].first, starts[i].second}};
    c.horizon = horizon;
    c.solver.iterations = iterations;
    const EpisodeMetrics m = run_pendulum_mpc(c).metrics;
    t.rows.push_back(
        with_metrics({starts[i].first, starts[i].second, m.total_reward / m.steps}, m));
    s.report_progress(static_cast<int>(i + 1), static_cast<int>(starts.size()));
  }
  ExperimentResult e = single_table("Closed-loop episode (T = " + std::to_string(horizon) + ", " +
                                        std::to_string(iterations) +
                                        " iterations per tick, 200 steps) per start state",
                                    t);
  // Rows 0, 3 and 4: hanging down, 0.3 rad, upright.
  const std::size_t R = t.column("total_reward"), S = t.column("swing_up_step");
  FindingBuilder f;
  f << "From hanging down the controller needed " << f.num("swing_up_step_down", t.rows[0][S])
    << " steps before it stayed upright and collected " << f.num("reward_down", t.rows[0][R])
    << "; from 0.3 rad it collected " << f.num("reward_near", t.rows[3][R]) << " and from upright "
    << f.num("reward_up", t.rows[4][R])
    << ". Only the hanging start exercises both phases: energy pumping (the torque limit of 2 "
       "cannot lift the pendulum directly) and then balancing.";
  // One deterministic episode: it must pump (a swing-up step after 0) and then hold.
  f.add({.name = "swing_up",
         .what = "the swing-up step from hanging down",
         .effect = t.rows[0][S],
         .deterministic = true});
  f.add({.name = "held",
         .what = "held upright (1) or not (0), minus ½",
         .effect = t.rows[0][t.column("held_upright")] - 0.5,
         .deterministic = true});
  e.findings.push_back(f.judged("init-tests-both"));
  return e;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "mpc-init";
  s.family = "mpc";
  s.title = "Why start the pendulum in the downward position?";
  s.questions = {"3.4"};
  s.params = {horizon_param(), lqr_iter_param()};
  const std::string x = "start (theta0, thetadot0)";
  const std::vector<std::string> start{"theta0", "thetadot0"};
  s.figures = {
      {"",
       "MPC: start states (T = 10)",
       {{x, "total reward", {points("total_reward", "total reward", start)}},
        {x, "swing-up step", {points("swing_up_step", "first step upright for good", start)}}}}};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
