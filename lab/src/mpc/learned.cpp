// mpc-learned: MPC on a model fitted to random-torque data (physical
// parameters; quadratic features) for several data sizes and noise levels,
// against MPC on the true model.
#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace mpc_common;

struct Data {
  int episodes, steps;
  double noise;
};

// The profile's hand-picked data sets, or the grid episodes x noise when
// either is set; steps_per_episode applies to every set.
std::vector<Data> data_sets(const ExperimentSettings& s) {
  std::vector<Data> data = by_profile<std::vector<Data>>(
      s, {{2, 20, 0.0}}, {{2, 20, 0.0}, {10, 200, 0.05}},
      {{2, 20, 0.0}, {10, 200, 0.0}, {10, 200, 0.01}, {10, 200, 0.05}, {2, 20, 0.05}});
  if (s.params.count("episodes") || s.params.count("noise")) {
    const std::vector<int> eps = s.int_sweep("mpc-learned", "episodes", {10});
    const std::vector<double> noise = s.sweep("mpc-learned", "noise", {0.0});
    data.clear();
    for (int n : eps)
      for (double sd : noise) data.push_back({n, 200, sd});
  }
  if (s.params.count("steps_per_episode"))
    for (Data& d : data) d.steps = static_cast<int>(s.number("steps_per_episode", 200));
  return data;
}

ExperimentResult run(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics(
      {"episodes", "steps_per_episode", "noise", "samples", "one_step_rmse", "multi_step_rmse_20"});
  const std::vector<Data> data = data_sets(s);
  const std::vector<PendulumModel> models = {PendulumModel::GymStep, PendulumModel::LearnedParams,
                                             PendulumModel::LearnedFeatures};
  const int horizon = static_cast<int>(s.number("horizon", 10));
  const int total = static_cast<int>(1 + (models.size() - 1) * data.size());
  int done = 0;
  for (const PendulumModel model : models)
    for (const Data& d : data) {
      PendulumMpcConfig c = base_config();
      c.horizon = horizon;
      c.solver.iterations = static_cast<int>(s.number("lqr_iter", 10));
      c.model = model;
      c.learn_episodes = d.episodes;
      c.learn_steps = d.steps;
      c.learn_noise = d.noise;
      const PendulumMpcRun r = run_pendulum_mpc(c);
      t.labels.push_back(to_string(model));
      const bool fitted = is_learned(model);
      t.rows.push_back(with_metrics(
          {fitted ? double(d.episodes) : 0.0, fitted ? double(d.steps) : 0.0,
           fitted ? d.noise : 0.0, double(r.model.samples), fitted ? r.model.one_step_rmse : 0.0,
           fitted ? r.model.multi_step_rmse : 0.0},
          r.metrics));
      s.report_progress(++done, total);
      if (!fitted) break;  // the reference needs one run
    }
  ExperimentResult e = single_table(
      "MPC (T = " + std::to_string(horizon) +
          ") on models fitted to random-torque data, per model, data size and state noise",
      t);
  const std::size_t R = t.column("total_reward"), H = t.column("held_upright"),
                    N = t.column("samples");
  // The fewest samples with which a learned model still swung up and held.
  std::size_t pick = t.rows.size();
  for (std::size_t i = 1; i < t.rows.size(); ++i)
    if (t.rows[i][H] > 0 && (pick == t.rows.size() || t.rows[i][N] < t.rows[pick][N])) pick = i;
  FindingBuilder f;
  // Deterministic episodes: some learned model swung up and held.
  int held = 0;
  for (std::size_t i = 1; i < t.rows.size(); ++i) held += t.rows[i][H] > 0;
  const Evidence evidence{.name = "learned_held",
                          .what = "learned models that swung up and held, minus ½",
                          .effect = held - 0.5,
                          .deterministic = true};
  if (pick < t.rows.size()) {
    f << "A " << t.labels[pick] << " model fitted to " << f.num("samples", t.rows[pick][N])
      << " transitions (state noise " << f.num("noise", t.rows[pick][t.column("noise")])
      << ") swung up and held with reward " << f.num("reward_learned", t.rows[pick][R])
      << ", against " << f.num("reward_true", t.rows[0][R]) << " with the true model.";
    f.add(evidence);
    e.findings.push_back(f.judged("no-model-learned"));
  } else {
    f << "No learned model swung up and held; the true model's reward was "
      << f.num("reward_true", t.rows[0][R]) << ".";
    f.add(evidence);
    e.findings.push_back(f.judged("no-model-learned"));
  }
  return e;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "mpc-learned";
  s.family = "mpc";
  s.title = "Without the model: fit one from the plant's data, then plan with it";
  s.questions = {"3.2"};
  s.params = {horizon_param(),
              lqr_iter_param(),
              {"episodes",
               "random-torque episodes of each data set; with noise, a grid in place "
               "of the profile's hand-picked sets",
               2, 10000, true, true},
              {"noise", "std of the state noise of each data set [rad, rad/s]", 0, 1, false, true},
              {"steps_per_episode", "steps of each random-torque episode", 20, 10000, true, false}};
  // Each run's ticks: model, episodes, steps per episode, noise.
  const std::vector<std::string> run_tics{"label", "episodes", "steps_per_episode", "noise"};
  s.figures = {{"",
                "MPC on learned models (T = 10)",
                {{"run", "total reward", {points("total_reward", "total reward", run_tics)}},
                 {"run",
                  "20-step prediction RMSE",
                  {points("multi_step_rmse_20", "episodes/steps/noise", run_tics)},
                  false,
                  true}}}};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
