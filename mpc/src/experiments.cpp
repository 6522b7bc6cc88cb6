#include <lookahead/mpc/experiments.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/mpc/terminal_value.hpp>

namespace lookahead {

namespace {

constexpr double kPi = std::numbers::pi;

PendulumMpcConfig base_config() {
  PendulumMpcConfig c;
  c.horizon = 10;
  c.steps = 200;
  c.solver.name = "ilqr";
  return c;
}

void report(const MpcExperimentSettings& s, int done, int total) {
  if (s.progress) s.progress(done, total);
}

std::vector<double> metric_columns(const EpisodeMetrics& m) {
  return {m.total_reward,          m.step_us_median,          m.step_us_p90,
          m.iterations_mean,       double(m.iterations_max),  double(m.unconverged) / m.steps,
          double(m.swing_up_step), m.held_upright ? 1.0 : 0.0};
}

const std::vector<std::string> kMetricNames = {
    "total_reward",   "step_us_median",       "step_us_p90",   "iterations_mean",
    "iterations_max", "unconverged_fraction", "swing_up_step", "held_upright"};

std::vector<std::string> with_metrics(std::vector<std::string> head) {
  head.insert(head.end(), kMetricNames.begin(), kMetricNames.end());
  return head;
}

MpcExperiment lqr_iter(const MpcExperimentSettings& s) {
  MpcExperiment e{"mpc-lqr-iter", "How does the number of LQR iterations affect the MPC?", {}};
  e.table.header = with_metrics({"lqr_iter"});
  const std::vector<int> ks = s.quick ? std::vector<int>{1, 2, 5, 10, 100}
                                      : std::vector<int>{1, 2, 3, 5, 7, 10, 15, 20, 30, 100};
  for (std::size_t i = 0; i < ks.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.solver.iterations = ks[i];
    c.solver.eps = 1e-6;
    std::vector<double> row{double(ks[i])};
    const auto m = metric_columns(run_pendulum_mpc(c).metrics);
    row.insert(row.end(), m.begin(), m.end());
    e.table.rows.push_back(row);
    report(s, static_cast<int>(i + 1), static_cast<int>(ks.size()));
  }
  return e;
}

MpcExperiment horizon(const MpcExperimentSettings& s) {
  MpcExperiment e{"mpc-horizon", "Do TIMESTEPS (the horizon) matter?", {}};
  e.table.header = with_metrics({"horizon", "gap_to_optimum"});
  const double best = reference_swingup_cost(base_config().init, base_config().steps);
  const std::vector<int> ts = s.quick ? std::vector<int>{5, 10, 20, 40}
                                      : std::vector<int>{5, 10, 15, 20, 30, 40, 50, 70, 100};
  for (std::size_t i = 0; i < ts.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.horizon = ts[i];
    c.solver.iterations = 10;
    const EpisodeMetrics metrics = run_pendulum_mpc(c).metrics;
    std::vector<double> row{double(ts[i]), (-metrics.total_reward - best) / best};
    const auto m = metric_columns(metrics);
    row.insert(row.end(), m.begin(), m.end());
    e.table.rows.push_back(row);
    report(s, static_cast<int>(i + 1), static_cast<int>(ts.size()));
  }
  return e;
}

MpcExperiment batch(const MpcExperimentSettings& s) {
  MpcExperiment e{"mpc-batch", "Does N_BATCH matter?", {}};
  e.table.header = {"batch", "threads", "problems_per_second", "batch_reward_mean", "wall_seconds"};
  const std::vector<int> bs = s.quick ? std::vector<int>{1, 8} : std::vector<int>{1, 4, 16, 64};
  std::vector<int> threads{1};
  if (s.threads > 1) threads.push_back(s.threads);
  const int total = static_cast<int>(bs.size() * threads.size());
  int done = 0;
  for (int b : bs)
    for (int t : threads) {
      PendulumMpcConfig c = base_config();
      c.solver.iterations = 5;
      c.solver.eps = 1e-2;
      c.batch = b;
      c.threads = t;
      const PendulumMpcRun r = run_pendulum_mpc(c);
      e.table.rows.push_back(
          {double(b), double(t), r.problems_per_second, r.batch_reward_mean, r.wall_seconds});
      report(s, ++done, total);
    }
  return e;
}

MpcExperiment init(const MpcExperimentSettings& s) {
  MpcExperiment e{"mpc-init", "Why start the pendulum in the downward position?", {}};
  e.table.header = with_metrics({"theta0", "thetadot0", "reward_per_step"});
  const std::vector<std::pair<double, double>> starts = {
      {kPi, 0.0}, {kPi, 1.0}, {kPi / 2, 0.0}, {0.3, 0.0}, {0.0, 0.0}};
  for (std::size_t i = 0; i < starts.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.init = Vec{{starts[i].first, starts[i].second}};
    c.solver.iterations = 10;
    const EpisodeMetrics m = run_pendulum_mpc(c).metrics;
    std::vector<double> row{starts[i].first, starts[i].second, m.total_reward / m.steps};
    const auto cols = metric_columns(m);
    row.insert(row.end(), cols.begin(), cols.end());
    e.table.rows.push_back(row);
    report(s, static_cast<int>(i + 1), static_cast<int>(starts.size()));
  }
  return e;
}

MpcExperiment episode(const MpcExperimentSettings& s) {
  MpcExperiment e{
      "mpc-episode", "As time goes on, what happens to the actions and the rewards?", {}};
  e.table.header = {"step", "theta", "angle", "thetadot", "action", "reward"};
  PendulumMpcConfig c = base_config();
  c.solver.iterations = 5;
  c.solver.eps = 1e-2;
  const ClosedLoopResult r = run_pendulum_mpc(c).episodes.front();
  for (int k = 0; k < r.steps; ++k)
    e.table.rows.push_back({double(k), r.states[k](0), angle_normalize(r.states[k](0)),
                            r.states[k](1), r.actions[k](0), r.rewards[k]});
  report(s, 1, 1);
  return e;
}

MpcExperiment no_model(const MpcExperimentSettings& s) {
  MpcExperiment e{
      "mpc-no-model", "Without access to the model dynamics, can MPC still be used?", {}};
  e.table.header = with_metrics({"needs_derivatives", "horizon", "gap_to_optimum"});
  const double best = reference_swingup_cost(base_config().init, base_config().steps);
  struct Entry {
    std::string solver;
    std::string model;
    bool derivatives;
    int iterations;
  };
  std::vector<Entry> entries = {{"ilqr", "true", true, 10},
                                {"ilqr", "cvode", true, 10},
                                {"cem", "true", false, 0},
                                {"mppi", "true", false, 0},
                                {"random", "true", false, 0},
                                {"nlopt:LN_BOBYQA", "true", false, 400},
                                {"nlopt:LD_LBFGS", "true", true, 50},
                                {"ceres", "true", true, 20}};
  if (s.quick) entries = {entries[0], entries[1], entries[3], entries[5]};
  for (std::size_t i = 0; i < entries.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.horizon = 20;
    c.solver.name = entries[i].solver;
    c.model = entries[i].model;
    if (entries[i].iterations > 0) c.solver.iterations = entries[i].iterations;
    if (s.quick && c.solver.name == "cem") c.solver.samples = 200;
    const EpisodeMetrics m = run_pendulum_mpc(c).metrics;
    e.table.labels.push_back(entries[i].model == "cvode" ? entries[i].solver + "+cvode-model"
                                                         : entries[i].solver);
    std::vector<double> row{entries[i].derivatives ? 1.0 : 0.0, double(c.horizon),
                            (-m.total_reward - best) / best};
    const auto cols = metric_columns(m);
    row.insert(row.end(), cols.begin(), cols.end());
    e.table.rows.push_back(row);
    report(s, static_cast<int>(i + 1), static_cast<int>(entries.size()));
  }
  return e;
}

MpcExperiment learned(const MpcExperimentSettings& s) {
  MpcExperiment e{
      "mpc-learned", "Without the model: fit one from the plant's data, then plan with it", {}};
  e.table.header = with_metrics(
      {"episodes", "steps_per_episode", "noise", "samples", "one_step_rmse", "multi_step_rmse_20"});
  struct Data {
    int episodes, steps;
    double noise;
  };
  std::vector<Data> data = {
      {2, 20, 0.0}, {10, 200, 0.0}, {10, 200, 0.01}, {10, 200, 0.05}, {2, 20, 0.05}};
  if (s.quick) data = {{2, 20, 0.0}, {10, 200, 0.05}};
  const std::vector<std::string> models = {"true", "learned-params", "learned-features"};
  const int total = static_cast<int>(1 + (models.size() - 1) * data.size());
  int done = 0;
  for (const auto& model : models)
    for (const Data& d : data) {
      if (model == "true" && done > 0) break;  // the reference needs one run
      PendulumMpcConfig c = base_config();
      c.solver.iterations = 10;
      c.model = model;
      c.learn_episodes = d.episodes;
      c.learn_steps = d.steps;
      c.learn_noise = d.noise;
      const PendulumMpcRun r = run_pendulum_mpc(c);
      e.table.labels.push_back(model);
      const bool fitted = model != "true";
      std::vector<double> row{fitted ? double(d.episodes) : 0.0,
                              fitted ? double(d.steps) : 0.0,
                              fitted ? d.noise : 0.0,
                              double(r.model.samples),
                              fitted ? r.model.one_step_rmse : 0.0,
                              fitted ? r.model.multi_step_rmse : 0.0};
      const auto cols = metric_columns(r.metrics);
      row.insert(row.end(), cols.begin(), cols.end());
      e.table.rows.push_back(row);
      report(s, ++done, total);
      if (model == "true") break;
    }
  return e;
}

MpcExperiment terminal_value(const MpcExperimentSettings& s) {
  MpcExperiment e{
      "mpc-terminal-value",
      "Does a fitted terminal cost-to-go let a short horizon swing up near the optimum?",
      {}};
  e.table.header = {"horizon",        "with_value",   "cost_from_pi_0", "optimum_pi_0",
                    "cost_from_pi_1", "optimum_pi_1", "step_us_median", "fit_cv_rmse"};
  // The value: 100-step solves from a grid of starts, fitted by Ceres.
  const int n_theta = s.quick ? 8 : 16, n_speed = s.quick ? 5 : 9;
  const std::vector<ValueSample> samples =
      pendulum_value_targets(pendulum_value_grid(n_theta, n_speed), 100, 5, std::max(1, s.threads));
  ValueFitReport fit_report;
  const auto value = std::make_shared<PeriodicValueFunction>(
      fit_value_function(samples, ValueBasis{}, pendulum_dynamics_tag(), 1e-6, 5, &fit_report));
  const Vec hanging{{kPi, 0.0}}, pushed{{kPi, 1.0}};
  const double best0 = reference_swingup_cost(hanging, 200);
  const double best1 = reference_swingup_cost(pushed, 500);
  const std::vector<int> ts = s.quick ? std::vector<int>{5, 10} : std::vector<int>{5, 10, 20, 30};
  const int total = static_cast<int>(ts.size()) * 2;
  int done = 0;
  for (int T : ts)
    for (int with : {0, 1}) {
      PendulumMpcConfig c = base_config();
      c.horizon = T;
      c.solver.iterations = 10;
      if (with) c.terminal_value = value;
      const EpisodeMetrics m0 = run_pendulum_mpc(c).metrics;
      c.init = pushed;
      c.steps = 500;
      const EpisodeMetrics m1 = run_pendulum_mpc(c).metrics;
      e.table.rows.push_back({double(T), double(with), -m0.total_reward, best0, -m1.total_reward,
                              best1, m0.step_us_median, fit_report.cv_rmse});
      report(s, ++done, total);
    }
  return e;
}

}  // namespace

std::vector<std::string> mpc_experiment_names() {
  return {"mpc-lqr-iter", "mpc-horizon",  "mpc-batch",   "mpc-init",
          "mpc-episode",  "mpc-no-model", "mpc-learned", "mpc-terminal-value"};
}

MpcExperiment run_mpc_experiment(const std::string& name, const MpcExperimentSettings& s) {
  if (name == "mpc-lqr-iter") return lqr_iter(s);
  if (name == "mpc-horizon") return horizon(s);
  if (name == "mpc-batch") return batch(s);
  if (name == "mpc-init") return init(s);
  if (name == "mpc-episode") return episode(s);
  if (name == "mpc-no-model") return no_model(s);
  if (name == "mpc-learned") return learned(s);
  if (name == "mpc-terminal-value") return terminal_value(s);
  const std::string valid = join(mpc_experiment_names());
  throw make_error("unknown experiment '", name, "' (valid: ", valid, ")");
}

}  // namespace lookahead
