// muzero-frozenlake: MuZero on the non-slippery lakes (FrozenLake-v1 4x4 and
// FrozenLake8x8-v1, one-hot states, the lakes' built-in configuration:
// discount 0.97, min-max floor 0.1) against the exact optimum and Dyna-Q.
// Per run: the greedy policy (one episode: greedy search, no noise, a
// deterministic lake) at every evaluation — does it reach the goal, in how
// many steps — so the env steps to the first success and to the first
// shortest path; at the end its success and path length. The oracle gives
// the shortest path; Dyna-Q (n = 10) and Q-learning, seeded alike on the
// same map, give the env steps a tabular learner needs to its first
// optimal greedy policy. Full 5 seeds per lake (10,000 / 60,000 env steps),
// quick 1 (5,000 / 10,000), tiny one 4x4 run of 300.
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/config.hpp>
#include <lookahead/rl/tabular/dyna_runner.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace muzero_common;

// Measured on the project's machine, two cells side by side (one thread each).
constexpr ExpectedSeconds kExpected{1, 60, 1700};
constexpr int kDefaultThreads = 2;

struct Lake {
  std::string label;  // the cell and table label: "4x4", "8x8"
  std::string env;    // make_muzero_environment's name
  std::string map;    // the Dyna runner's map
  int dyna_episodes;  // enough for Dyna-Q and Q-learning to become optimal
};

const std::vector<Lake>& all_lakes() {
  static const std::vector<Lake> lakes = {{"4x4", "frozenlake", "4x4", 1000},
                                          {"8x8", "frozenlake8x8", "8x8", 3000}};
  return lakes;
}

struct Plan {
  std::vector<Lake> lakes;
  int seeds = 1;
  std::vector<std::int64_t> env_steps, eval_interval;  // per lake
  int batch_size = 128, simulations = 50;
};

Plan plan_of(const ExperimentSettings& s) {
  Plan p;
  const bool tiny = s.profile == ExperimentProfile::Tiny;
  const bool full = s.profile == ExperimentProfile::Full;
  p.lakes = all_lakes();
  if (tiny) p.lakes.resize(1);
  p.seeds = s.seeds > 0 ? s.seeds : full ? 5 : 1;
  const double steps4 = s.number("env_steps_4x4", tiny ? 300 : full ? 10000 : 5000);
  // Seeds that meet the goal late by a random walk (4 and 5 of the docs' sweep)
  // first do so after 21,500 and 26,300 env steps and take the shortest path
  // by 32,500 and 37,000 (docs/rl.md, "MuZero on FrozenLake").
  const double steps8 = s.number("env_steps_8x8", full ? 60000 : 10000);
  p.env_steps = {static_cast<std::int64_t>(steps4), static_cast<std::int64_t>(steps8)};
  p.eval_interval = {tiny ? 100 : 250, 500};
  if (tiny) {
    p.batch_size = 16;
    p.simulations = 8;
  }
  for (std::size_t l = 0; l < p.lakes.size(); ++l)
    if (p.eval_interval[l] > p.env_steps[l])
      throw make_error("muzero-frozenlake.env_steps_", p.lakes[l].label, " = ", p.env_steps[l],
                       " is less than its evaluation interval ", p.eval_interval[l],
                       ": the run would never be evaluated");
  return p;
}

std::vector<Cell> cells(const ExperimentSettings& s) {
  const Plan p = plan_of(s);
  std::vector<std::string> names;
  for (const Lake& l : p.lakes) names.push_back(l.label);
  return training_cells(names, p.seeds, kExpected.at(s.profile) * kDefaultThreads);
}

// A tabular learner on the same map: env steps from the start of training
// to the end of its first goal's episode and of the first episode after which
// its greedy policy is optimal (NaN: never); the oracle's shortest path and
// optimum come with its run.
struct TabularCost {
  double to_goal = kNaN, to_optimal = kNaN, shortest_path = kNaN, optimal_success = kNaN;
};

TabularCost tabular_cost(const Lake& lake, tabular::DynaAgent agent, std::uint64_t seed) {
  tabular::DynaRunConfig c;
  c.map = lake.map;
  c.slippery = false;
  c.agent = agent;
  c.planning = agent == tabular::DynaAgent::Dyna ? 10 : 0;
  c.episodes = lake.dyna_episodes;
  c.seeds = 1;
  c.seed = seed;
  const tabular::DynaRun run = tabular::run_dyna(c);
  TabularCost cost;
  if (run.summary.shortest_path) cost.shortest_path = *run.summary.shortest_path;
  cost.optimal_success = run.summary.optimal_success_probability;
  double steps = 0.0;
  for (const tabular::EpisodeRecord& e : run.results.front().episodes) {
    steps += e.steps;
    if (e.reached_goal && std::isnan(cost.to_goal)) cost.to_goal = steps;
    if (e.greedy_optimal) {
      cost.to_optimal = steps;
      break;
    }
  }
  return cost;
}

ExperimentResult run_cell(const ExperimentSettings& s, const Cell& cell) {
  const Plan p = plan_of(s);
  const std::size_t l = cell.index / static_cast<std::size_t>(p.seeds);
  if (l >= p.lakes.size())
    throw make_error("cell '", cell.id, "' (", cell.index, ") is past the ", p.lakes.size(),
                     " lakes");
  const Lake& lake = p.lakes[l];
  muzero::TrainerOptions o = muzero::default_trainer_options(lake.env);
  o.seed = muzero::derive_seed(s.seed, 7, cell.index % static_cast<std::size_t>(p.seeds));
  o.max_env_steps = p.env_steps[l];
  o.eval_interval_steps = p.eval_interval[l];
  o.eval_episodes = 1;  // greedy search without noise on a deterministic lake
  o.batch_size = p.batch_size;
  o.agent.puct.simulations = p.simulations;
  o.training.threads = 1;
  const auto env = muzero::make_muzero_environment(lake.env);
  muzero::Trainer trainer(*env, o);
  ExperimentTable evals{"evals", "the greedy policy at each evaluation", {}};
  evals.table.header = {"env_steps", "success", "length"};
  // At each evaluation one more greedy episode, for the path length (the log
  // keeps returns only): greedy search without noise on a deterministic lake
  // repeats the evaluation's episode up to tie-breaks, and it reads the
  // networks only, so it changes no training number.
  trainer.set_progress([&](const muzero::TrainerProgress& pr) {
    if (std::isnan(pr.row.eval_mean_return)) return;
    const muzero::EvaluationResult e =
        muzero::evaluate(trainer.networks(), *env, o.agent, 1, o.replay.stack_frames, o.seed);
    evals.table.rows.push_back({static_cast<double>(pr.row.env_steps), e.returns.front(),
                                static_cast<double>(e.lengths.front())});
  });
  const muzero::TrainerSummary sum = trainer.run();
  const TabularCost dyna = tabular_cost(lake, tabular::DynaAgent::Dyna, o.seed);
  const TabularCost q = tabular_cost(lake, tabular::DynaAgent::QLearning, o.seed);
  const double shortest = dyna.shortest_path;
  double first_success = kNaN, first_shortest = kNaN, final_success = kNaN, final_length = kNaN;
  for (const auto& row : evals.table.rows) {
    const bool success = row[1] > 0.0;
    if (success && std::isnan(first_success)) first_success = row[0];
    if (success && row[2] == shortest && std::isnan(first_shortest)) first_shortest = row[0];
    final_success = row[1];
    final_length = success ? row[2] : kNaN;
  }
  ExperimentTable run{"run", "the run against the oracle and the tabular learners", {}};
  run.table.header = {"lake_index",   "first_success", "first_shortest",  "final_success",
                      "final_length", "shortest_path", "optimal_success", "dyna_first_goal",
                      "dyna_optimal", "q_first_goal",  "q_optimal",       "wall_seconds"};
  run.table.rows.push_back({static_cast<double>(l), first_success, first_shortest, final_success,
                            final_length, shortest, dyna.optimal_success, dyna.to_goal,
                            dyna.to_optimal, q.to_goal, q.to_optimal, sum.wall_seconds});
  ExperimentResult r;
  r.tables = {evals, run};
  return r;
}

ExperimentResult combine(const ExperimentSettings& s, const std::vector<ExperimentResult>& parts) {
  const Plan p = plan_of(s);
  ExperimentTable per_run{"",
                          "per run: env steps to the first greedy success and to the first "
                          "shortest path (NaN: never), the last evaluation's success and path "
                          "length, the oracle's shortest path and optimum, and the env steps "
                          "Dyna-Q (n = 10) and Q-learning need to their first goal and to an "
                          "optimal greedy policy on the same map",
                          {}};
  ExperimentTable summary{"summary",
                          "per lake: runs whose last greedy policy takes the shortest path, "
                          "median env steps to the first shortest path (NaN: more than half "
                          "never), the tabular learners' medians",
                          {}};
  summary.table.header = {"lake_index",    "seeds",         "env_steps",   "shortest_path",
                          "final_optimal", "muzero_median", "dyna_median", "q_median"};
  std::vector<Finding> findings;
  for (std::size_t l = 0; l < p.lakes.size(); ++l) {
    std::vector<std::optional<double>> mz, dy, ql;
    double optimal = 0.0, shortest = kNaN;
    for (int k = 0; k < p.seeds; ++k) {
      const std::size_t i = l * static_cast<std::size_t>(p.seeds) + static_cast<std::size_t>(k);
      const ExperimentTable& run = parts.at(i).table("run");
      if (per_run.table.header.empty()) {
        per_run.table.header = run.table.header;
        per_run.table.header.insert(per_run.table.header.begin() + 1, "seed_index");
      }
      std::vector<double> row = run.table.rows.at(0);
      row.insert(row.begin() + 1, static_cast<double>(k));
      per_run.table.labels.push_back(p.lakes[l].label + "/seed-" + std::to_string(k));
      per_run.table.rows.push_back(row);
      const auto col = [&](const char* name) { return row[per_run.table.column(name)]; };
      const auto opt = [](double v) {
        return std::isnan(v) ? std::nullopt : std::optional<double>(v);
      };
      shortest = col("shortest_path");
      optimal += col("final_success") > 0.0 && col("final_length") == shortest;
      mz.push_back(opt(col("first_shortest")));
      dy.push_back(opt(col("dyna_optimal")));
      ql.push_back(opt(col("q_optimal")));
    }
    const auto or_nan = [](const std::optional<double>& v) { return v.value_or(kNaN); };
    const double n = p.seeds, steps = static_cast<double>(p.env_steps[l]);
    const auto m = median_or_never(mz), d = median_or_never(dy), q = median_or_never(ql);
    summary.table.labels.push_back(p.lakes[l].label);
    summary.table.rows.push_back(
        {static_cast<double>(l), n, steps, shortest, optimal, or_nan(m), or_nan(d), or_nan(q)});
    FindingBuilder f;
    f << "FrozenLake " << p.lakes[l].label << " (non-slippery): after "
      << f.num("env_steps_" + p.lakes[l].label, steps) << " env steps MuZero's greedy policy takes "
      << "the shortest path (" << f.num("shortest_" + p.lakes[l].label, shortest)
      << " steps, the oracle's optimum) on " << f.num("optimal_" + p.lakes[l].label, optimal)
      << " of " << f.num("seeds_" + p.lakes[l].label, n) << " seeds";
    if (m)
      f << ", first at a median of " << f.num("muzero_median_" + p.lakes[l].label, *m)
        << " env steps";
    else
      f << "; the median run never takes it";
    f << ". On the same map Dyna-Q (n = 10) has an optimal greedy policy after a median of ";
    f << (d ? f.num("dyna_median_" + p.lakes[l].label, *d) : std::string("never"));
    f << " env steps and Q-learning after ";
    f << (q ? f.num("q_median_" + p.lakes[l].label, *q) : std::string("never"));
    f << ": the tabular learners store every transition exactly, MuZero learns a model and a "
         "value function that must generalise over one-hot states.";
    findings.push_back(f.done());
  }
  ExperimentResult r;
  r.tables = {per_run, summary};
  r.findings = std::move(findings);
  return r;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "muzero-frozenlake";
  s.family = "muzero";
  s.title =
      "Task 1: MuZero on the non-slippery FrozenLake 4x4 and 8x8 maps (one-hot states, discount "
      "0.97, min-max floor 0.1): env steps to the first greedy success and to the shortest path, "
      "against the oracle and Dyna-Q / Q-learning on the same map.";
  s.questions = {"1.x"};
  s.params = {
      {"env_steps_4x4", "environment steps of each 4x4 run", 100, 1e7, true, false},
      {"env_steps_8x8", "environment steps of each 8x8 run", 500, 1e7, true, false},
  };
  // Env steps to an optimal greedy policy, MuZero beside the tabular learners
  // on the same map and seed (a log axis: they differ by orders of magnitude).
  Panel cost = labelled_panel("first_shortest", "env steps to the first optimal greedy policy");
  cost.series.front().title = "MuZero (the shortest path)";
  for (const auto& [column, title] :
       {std::pair<const char*, const char*>{"dyna_optimal", "Dyna-Q, n = 10"},
        {"q_optimal", "Q-learning"}}) {
    Series t = cost.series.front();
    t.y = column;
    t.title = title;
    cost.series.push_back(t);
  }
  cost.logx = true;
  s.figures = {{"",
                "MuZero on the non-slippery lakes, one run per seed",
                {cost, labelled_panel("final_length", "last greedy path length")}}};
  s.default_threads = kDefaultThreads;
  s.expected_seconds = kExpected;
  s.cells = cells;
  s.run_cell = run_cell;
  s.combine = combine;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
