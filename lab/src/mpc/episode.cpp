// mpc-episode: one episode's angle, action and reward at every step; table
// "homework": the same at the homework's exact setting (from (pi, 1), 500
// steps, eps 1e-2), plotted with its phase portrait.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>

#include <lookahead/dynamics/pendulum.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace mpc_common;

std::string two_decimals(double v) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2) << v;
  return o.str();
}

// Table "homework": the homework's exact setting (from (pi, 1), T = 10, 5
// iLQR iterations per tick, eps 1e-2, 500 steps), per step, with the
// reward so far; the caption quotes the total.
ExperimentTable homework_episode() {
  PendulumMpcConfig c = base_config();
  c.horizon = 10;
  c.solver.iterations = 5;
  c.solver.eps = 1e-2;
  c.steps = 500;
  c.init = Vec{{std::numbers::pi, 1.0}};
  const ClosedLoopResult r = run_pendulum_mpc(c).episodes.front();
  CsvTable t;
  t.header = {"step", "theta", "angle", "thetadot", "action", "reward", "total_reward"};
  double total = 0.0;
  for (int k = 0; k < r.steps; ++k) {
    total += r.rewards[k];
    t.rows.push_back({double(k), r.states[k](0), angle_normalize(r.states[k](0)), r.states[k](1),
                      r.actions[k](0), r.rewards[k], total});
  }
  return {"homework",
          "The homework's setting: from (pi, 1), T = 10, 5 iterations per tick, eps 1e-2, " +
              std::to_string(r.steps) + " steps, total reward " + two_decimals(r.total_reward) +
              ", per step",
          std::move(t)};
}

ExperimentResult run(const ExperimentSettings& s) {
  CsvTable t;
  t.header = {"step", "theta", "angle", "thetadot", "action", "reward"};
  PendulumMpcConfig c = base_config();
  c.horizon = static_cast<int>(s.number("horizon", 10));
  c.solver.iterations = static_cast<int>(s.number("lqr_iter", 5));
  c.solver.eps = 1e-2;
  const ClosedLoopResult r = run_pendulum_mpc(c).episodes.front();
  for (int k = 0; k < r.steps; ++k)
    t.rows.push_back({double(k), r.states[k](0), angle_normalize(r.states[k](0)), r.states[k](1),
                      r.actions[k](0), r.rewards[k]});
  s.report_progress(1, 1);
  ExperimentResult e = single_table("One closed-loop episode (T = " + std::to_string(c.horizon) +
                                        ", " + std::to_string(*c.solver.iterations) +
                                        " iterations per tick) from hanging down, per step",
                                    t);
  // Early = the first 50 steps, late = the last 50; the swing = the steps
  // before the angle first comes within 0.5 rad of upright.
  const std::size_t ANGLE = t.column("angle"), U = t.column("action"), REWARD = t.column("reward");
  const int n = static_cast<int>(t.rows.size()), w = std::min(50, n / 2);
  double u_early = 0, u_late = 0, r_early = 0, r_late = 0;
  int at_bound = 0, flips = 0, swing = n;
  for (int k = 0; k < n; ++k)
    if (std::fabs(t.rows[k][ANGLE]) < 0.5) {
      swing = k;
      break;
    }
  for (int k = 0; k < w; ++k) {
    u_early += std::fabs(t.rows[k][U]) / w;
    r_early += t.rows[k][REWARD] / w;
    at_bound += std::fabs(t.rows[k][U]) > 1.99;
  }
  for (int k = 1; k < swing; ++k)
    if (t.rows[k][U] * t.rows[k - 1][U] < 0) ++flips;
  for (int k = n - w; k < n; ++k) {
    u_late += std::fabs(t.rows[k][U]) / w;
    r_late += t.rows[k][REWARD] / w;
  }
  FindingBuilder f;
  f << "Over the first " << f.num("window", w) << " steps the mean |torque| was "
    << f.num("abs_u_early", u_early) << " N m (" << f.num("at_bound_early", at_bound)
    << " steps at the limit); the torque changed sign " << f.num("sign_changes_swing", flips)
    << " times in the " << f.num("swing_steps", swing)
    << " steps before the pendulum first came within 0.5 rad of upright. Over the last "
    << f.num("window", w) << " steps it was " << f.num("abs_u_late", u_late)
    << " N m, and the mean reward per step rose from " << f.num("reward_early", r_early) << " to "
    << f.num("reward_late", r_late)
    << ". Nothing is learned along the way: the same fixed model re-plans from each new state, "
       "so what changes over time is the state, not the controller.";
  // One deterministic episode, each part with its stated threshold.
  f.add({.name = "flips_margin",
         .what = "sign changes before the swing-up minus 1.5",
         .effect = flips - 1.5,
         .deterministic = true});
  f.add({.name = "torque_drop",
         .what = "the early |torque| minus 5 times the late",
         .effect = u_early - 5 * u_late,
         .deterministic = true});
  f.add({.name = "reward_rise",
         .what = "the late reward minus the early",
         .effect = r_late - r_early,
         .deterministic = true});
  f.add({.name = "late_reward_margin",
         .what = "the late reward plus 0.05",
         .effect = r_late + 0.05,
         .deterministic = true});
  e.findings.push_back(f.judged("episode-actions-rewards"));
  e.tables.push_back(homework_episode());
  return e;
}

Series plain(std::string x, std::string y, std::string title) {
  Series s = line(std::move(x), std::move(y), std::move(title));
  s.style = Series::Style::Lines;
  return s;
}

Series dots(std::string x, std::string y, std::string title) {
  Series s = line(std::move(x), std::move(y), std::move(title));
  s.style = Series::Style::Points;
  return s;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "mpc-episode";
  s.family = "mpc";
  s.title = "As time goes on, what happens to the actions and the rewards?";
  s.questions = {"3.5"};
  s.params = {horizon_param(), lqr_iter_param()};
  s.figures = {{"",
                "MPC: one episode (T = 10, 5 iterations, from hanging down)",
                {{"step", "angle [rad]", {line("step", "angle", "angle from upright")}},
                 {"step", "torque [N m]", {line("step", "action", "action")}},
                 {"step", "reward", {line("step", "reward", "reward")}}}},
               {"homework",
                "MPC at the homework's setting: from (pi, 1), T = 10, 5 iterations, eps 1e-2, "
                "500 steps",
                {{"step", "angle [rad]", {plain("step", "angle", "angle from upright")}},
                 {"step", "torque [N m]", {plain("step", "action", "action")}},
                 {"angle from upright [rad]",
                  "angular velocity [rad/s]",
                  {dots("angle", "thetadot", "(theta, theta dot) per step")}}}}};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
