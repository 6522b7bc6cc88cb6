#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/registry.hpp>

namespace lookahead::lab::muzero_common {

using muzero::TrainerOptions;

Budget budget_for(const ExperimentSettings& s, bool ablation, const char* experiment) {
  Budget b;
  switch (s.profile) {
    case ExperimentProfile::Tiny:
      b = {1, 200, 100, 2, 16, 8};
      break;
    case ExperimentProfile::Quick:
      b = ablation ? Budget{2, 1500, 500, 5, 64, 25} : Budget{2, 2000, 500, 5, 128, 50};
      break;
    case ExperimentProfile::Full:
      b = ablation ? Budget{3, 10000, 1000, 10, 128, 50} : Budget{5, 10000, 500, 20, 128, 50};
      break;
  }
  if (s.seeds > 0) b.seeds = s.seeds;
  b.env_steps = static_cast<std::int64_t>(s.number("env_steps", static_cast<double>(b.env_steps)));
  b.eval_interval =
      static_cast<std::int64_t>(s.number("eval_interval", static_cast<double>(b.eval_interval)));
  b.eval_episodes = static_cast<int>(s.number("eval_episodes", b.eval_episodes));
  b.simulations = static_cast<int>(s.number("simulations", b.simulations));
  if (b.eval_interval > b.env_steps)
    throw make_error(experiment, ".eval_interval = ", b.eval_interval,
                     " is more than env_steps = ", b.env_steps,
                     ": the run would never be evaluated");
  return b;
}

TrainerOptions base_options(const Budget& b) {
  TrainerOptions o = muzero::default_trainer_options("cartpole");
  o.max_env_steps = b.env_steps;
  o.eval_interval_steps = b.eval_interval;
  o.eval_episodes = b.eval_episodes;
  o.batch_size = b.batch_size;
  o.agent.puct.simulations = b.simulations;
  return o;
}

std::vector<ExperimentParam> budget_params() {
  return {{"env_steps", "environment steps of each training run", 1, 1e7, true, false},
          {"eval_interval", "environment steps between greedy evaluations (at most env_steps)", 1,
           1e7, true, false},
          {"eval_episodes", "episodes per greedy evaluation", 1, 1000, true, false},
          {"simulations", "pUCT simulations per move of the default agent", 1, 10000, true, false}};
}

std::string label_of(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

namespace {

Curve run_one(const TrainerOptions& o) {
  EnvSpec spec;
  spec.name = "cartpole";
  const auto env = make_environment(spec);
  muzero::Trainer trainer(*env, o);
  const muzero::TrainerSummary s = trainer.run();
  Curve c;
  // The losses of the episodes since the previous evaluation, averaged over
  // those that trained.
  double policy = 0.0, value = 0.0, reward = 0.0;
  int trained = 0;
  for (const muzero::LogRow& r : trainer.log()) {
    if (!std::isnan(r.loss_total)) {
      policy += r.loss_policy;
      value += r.loss_value;
      reward += r.loss_reward;
      ++trained;
    }
    if (std::isnan(r.eval_mean_return)) continue;
    c.env_steps.push_back(static_cast<double>(r.env_steps));
    c.wall.push_back(r.wall_seconds);
    c.eval.push_back(r.eval_mean_return);
    const double n = trained > 0 ? trained : kNaN;
    c.loss_policy.push_back(policy / n);
    c.loss_value.push_back(value / n);
    c.loss_reward.push_back(reward / n);
    policy = value = reward = 0.0;
    trained = 0;
  }
  if (!c.eval.empty()) {
    c.final_eval = c.eval.back();
    double sum = 0.0;
    for (double v : c.eval) sum += v;
    c.auc = sum / static_cast<double>(c.eval.size());
  }
  c.steps_to_solve = s.env_steps_to_solve;
  c.kept_final_eval = s.final_eval_mean_return;
  c.wall_seconds = s.wall_seconds;
  c.training_steps = s.training_steps;
  return c;
}

}  // namespace

std::vector<Cell> training_cells(const std::vector<std::string>& names, int seeds,
                                 double cell_seconds) {
  const double seconds_each =
      cell_seconds / static_cast<double>(std::max<std::size_t>(1, names.size() * seeds));
  std::vector<Cell> cells;
  for (const std::string& name : names)
    for (int k = 0; k < seeds; ++k)
      cells.push_back({name + "/seed-" + std::to_string(k), seconds_each});
  return cells;
}

ExperimentResult run_training_cell(const std::vector<TrainerOptions>& settings, int seeds,
                                   const ExperimentSettings& s, const Cell& cell) {
  const std::size_t setting = cell.index / static_cast<std::size_t>(seeds);
  if (setting >= settings.size())
    throw make_error("cell '", cell.id, "' (", cell.index, ") is past the ", settings.size(),
                     " settings");
  TrainerOptions o = settings[setting];
  o.seed = muzero::derive_seed(s.seed, 7, cell.index % static_cast<std::size_t>(seeds));
  const Curve c = run_one(o);
  ExperimentTable evals{"evals", "greedy evaluations of one training run", {}};
  evals.table.header = {"env_steps", "wall_s", "eval", "loss_policy", "loss_value", "loss_reward"};
  for (std::size_t k = 0; k < c.eval.size(); ++k)
    evals.table.rows.push_back({c.env_steps[k], c.wall[k], c.eval[k], c.loss_policy[k],
                                c.loss_value[k], c.loss_reward[k]});
  ExperimentTable run{"run", "the training run's summary", {}};
  run.table.header = {"final_eval",     "auc", "steps_to_solve", "wall_seconds", "training_steps",
                      "kept_final_eval"};
  run.table.rows.push_back(
      {c.final_eval, c.auc, c.steps_to_solve ? static_cast<double>(*c.steps_to_solve) : kNaN,
       c.wall_seconds, static_cast<double>(c.training_steps), c.kept_final_eval});
  ExperimentResult r;
  r.tables = {evals, run};
  return r;
}

Curve curve_of(const ExperimentResult& part) {
  const CsvTable& evals = part.table("evals").table;
  const CsvTable& run = part.table("run").table;
  if (run.rows.size() != 1)
    throw make_error("a training cell's output has ", run.rows.size(), " summary rows");
  Curve c;
  for (const auto& row : evals.rows) {
    c.env_steps.push_back(row.at(evals.column("env_steps")));
    c.wall.push_back(row.at(evals.column("wall_s")));
    c.eval.push_back(row.at(evals.column("eval")));
    c.loss_policy.push_back(row.at(evals.column("loss_policy")));
    c.loss_value.push_back(row.at(evals.column("loss_value")));
    c.loss_reward.push_back(row.at(evals.column("loss_reward")));
  }
  const auto& x = run.rows.front();
  c.final_eval = x.at(run.column("final_eval"));
  c.auc = x.at(run.column("auc"));
  const double steps = x.at(run.column("steps_to_solve"));
  if (!std::isnan(steps)) c.steps_to_solve = static_cast<std::int64_t>(steps);
  c.wall_seconds = x.at(run.column("wall_seconds"));
  c.training_steps = static_cast<std::int64_t>(x.at(run.column("training_steps")));
  c.kept_final_eval = x.at(run.column("kept_final_eval"));
  return c;
}

std::vector<Curve> curves_of(const std::vector<ExperimentResult>& parts) {
  std::vector<Curve> out;
  for (const ExperimentResult& p : parts) out.push_back(curve_of(p));
  return out;
}

std::vector<Curve> slice(const std::vector<Curve>& all, std::size_t setting, int seeds) {
  return {all.begin() + static_cast<std::ptrdiff_t>(setting) * seeds,
          all.begin() + static_cast<std::ptrdiff_t>(setting + 1) * seeds};
}

std::vector<double> at_eval(const std::vector<Curve>& runs, std::size_t k,
                            const std::vector<double> Curve::*field) {
  std::vector<double> out;
  for (const Curve& c : runs) out.push_back(k < (c.*field).size() ? (c.*field)[k] : kNaN);
  return out;
}

SettingStats stats_of(const std::vector<Curve>& runs) {
  std::vector<double> finals, aucs, steps, walls;
  int solved = 0;
  for (const Curve& c : runs) {
    finals.push_back(c.final_eval);
    aucs.push_back(c.auc);
    walls.push_back(c.wall_seconds);
    if (c.steps_to_solve) {
      ++solved;
      steps.push_back(static_cast<double>(*c.steps_to_solve));
    }
  }
  return {median(finals),
          quantile(finals, 0.25),
          quantile(finals, 0.75),
          median(aucs),
          static_cast<double>(solved) / static_cast<double>(runs.size()),
          median(steps),
          median(walls)};
}

Panel labelled_panel(const std::string& column, const std::string& ylabel) {
  Series s;
  s.y = column;
  s.style = Series::Style::Points;
  s.xtics = {"label"};
  Panel p{ylabel, "", {s}};
  p.horizontal = true;  // the settings' labels down the y axis
  return p;
}

}  // namespace lookahead::lab::muzero_common
