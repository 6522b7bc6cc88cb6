// muzero-agents: learning curves (greedy evaluation return against
// environment steps and against wall time) of three agents — MCTS (pUCT),
// naive depth search and policy-only acting — each trained by its own
// self-play; median and spread over seeds.
#include <algorithm>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace muzero_common;
using muzero::ActingMode;

const std::vector<ActingMode> kModes = {ActingMode::Mcts, ActingMode::Naive, ActingMode::Policy};
// Measured on the project's machine at the default 2 threads.
constexpr ExpectedSeconds kExpected{1, 131, 2345};
constexpr int kDefaultThreads = 2;

std::vector<Finding> findings(const std::vector<SettingStats>& st, const Budget& b) {
  std::vector<Finding> out;
  const double steps = static_cast<double>(b.env_steps);
  {
    FindingBuilder f;
    f << "After " << f.num("env_steps", steps) << " environment steps the median greedy return is "
      << f.num("mcts_final", st[0].final_median) << " for MCTS, "
      << f.num("naive_final", st[1].final_median) << " for naive depth search and "
      << f.num("policy_final", st[2].final_median) << " for policy-only acting ("
      << f.num("seeds", b.seeds) << " seeds). ";
    f << "Policy-only acting trains its policy on its own prior, so only search supplies an "
         "improved policy target; the full-width naive search of depth 3 improves on the prior "
         "without a tree.";
    out.push_back(f.done());
  }
  {
    // A ranking only where the seeds' spreads say so: quartile ranges of the
    // final returns that do not overlap, over at least 3 seeds.
    FindingBuilder f;
    const char* names[] = {"MCTS", "naive depth search", "policy-only acting"};
    const char* starts[] = {"MCTS", "Naive depth search", "Policy-only acting"};
    const char* keys[] = {"mcts", "naive", "policy"};
    f << "Final returns over the " << f.num("seeds_ranked", b.seeds) << " seeds (quartiles): ";
    for (std::size_t m = 0; m < st.size(); ++m)
      f << (m ? ", " : "") << names[m] << " " << f.num(std::string(keys[m]) + "_q1", st[m].final_q1)
        << "-" << f.num(std::string(keys[m]) + "_q3", st[m].final_q3);
    f << ".";
    if (b.seeds < 3) {
      f << " Too few seeds to rank the agents (3 or more needed).";
    } else {
      for (std::size_t m = 0; m + 1 < st.size(); ++m) {
        const bool above = st[m].final_q1 > st[m + 1].final_q3;
        const bool below = st[m].final_q3 < st[m + 1].final_q1;
        f << " " << starts[m]
          << (above   ? " ranks above "
              : below ? " ranks below "
                      : " cannot be ranked against ")
          << names[m + 1]
          << (above || below ? " (the quartile ranges do not overlap)."
                             : " (the quartile ranges overlap: more seeds or env steps needed).");
      }
    }
    out.push_back(f.done());
  }
  {
    FindingBuilder f;
    f << "Wall time per 1,000 environment steps (self-play, training and evaluation) is "
      << f.num("mcts_wall", 1000.0 * st[0].wall_median / steps) << " s for MCTS, "
      << f.num("naive_wall", 1000.0 * st[1].wall_median / steps) << " s for naive search and "
      << f.num("policy_wall", 1000.0 * st[2].wall_median / steps)
      << " s for policy-only acting; MCTS solved " << f.num("mcts_solved", st[0].solved_fraction)
      << " of its seeds.";
    out.push_back(f.done());
  }
  return out;
}

// One trainer per agent.
std::vector<muzero::TrainerOptions> trainers(const Budget& b) {
  std::vector<muzero::TrainerOptions> settings;
  for (ActingMode mode : kModes) {
    muzero::TrainerOptions o = base_options(b);
    o.agent.mode = mode;
    settings.push_back(o);
  }
  return settings;
}

std::vector<Cell> cells(const ExperimentSettings& s) {
  const Budget b = budget_for(s, false, "muzero-agents");
  std::vector<std::string> names;
  for (ActingMode mode : kModes) names.push_back(muzero::acting_mode_name(mode));
  return training_cells(names, b.seeds, kExpected.at(s.profile) * kDefaultThreads);
}

ExperimentResult run_cell(const ExperimentSettings& s, const Cell& cell) {
  const Budget b = budget_for(s, false, "muzero-agents");
  return run_training_cell(trainers(b), b.seeds, s, cell);
}

ExperimentResult combine(const ExperimentSettings& s, const std::vector<ExperimentResult>& parts) {
  const Budget b = budget_for(s, false, "muzero-agents");
  const std::vector<Curve> all = curves_of(parts);

  std::size_t evals = 0;
  for (const Curve& c : all) evals = std::max(evals, c.eval.size());

  ExperimentTable steps_table{"",
                              "greedy evaluation return against environment steps: median, "
                              "quartiles over seeds",
                              {}};
  steps_table.table.header = {"eval", "env_steps"};
  ExperimentTable wall_table{"wall",
                             "greedy evaluation return against wall time (median seconds "
                             "at each evaluation; shared 2-core machine)",
                             {}};
  wall_table.table.header = {"eval"};
  for (ActingMode mode : kModes) {
    const std::string n = muzero::acting_mode_name(mode);
    for (const char* col : {"_median", "_q1", "_q3"}) steps_table.table.header.push_back(n + col);
    wall_table.table.header.push_back(n + "_wall");
    wall_table.table.header.push_back(n + "_median");
  }
  for (std::size_t k = 0; k < evals; ++k) {
    std::vector<double> row{
        static_cast<double>(k + 1),
        static_cast<double>((k + 1) * static_cast<std::size_t>(b.eval_interval))};
    std::vector<double> wrow{static_cast<double>(k + 1)};
    for (std::size_t m = 0; m < kModes.size(); ++m) {
      const auto runs = slice(all, m, b.seeds);
      const auto values = at_eval(runs, k, &Curve::eval);
      row.push_back(median(values));
      row.push_back(quantile(values, 0.25));
      row.push_back(quantile(values, 0.75));
      wrow.push_back(median(at_eval(runs, k, &Curve::wall)));
      wrow.push_back(median(values));
    }
    steps_table.table.rows.push_back(row);
    wall_table.table.rows.push_back(wrow);
  }
  ExperimentTable losses{"losses",
                         "training losses (policy cross-entropy, value and reward losses on "
                         "their supports) at each evaluation: median over seeds of each run's "
                         "mean since the previous evaluation",
                         {}};
  losses.table.header = {"eval", "env_steps"};
  const std::vector<std::pair<const char*, const std::vector<double> Curve::*>> kinds = {
      {"policy", &Curve::loss_policy},
      {"value", &Curve::loss_value},
      {"reward", &Curve::loss_reward}};
  for (ActingMode mode : kModes)
    for (const auto& [kind, field] : kinds)
      losses.table.header.push_back(muzero::acting_mode_name(mode) + "_" + kind);
  for (std::size_t k = 0; k < evals; ++k) {
    std::vector<double> row{
        static_cast<double>(k + 1),
        static_cast<double>((k + 1) * static_cast<std::size_t>(b.eval_interval))};
    for (std::size_t m = 0; m < kModes.size(); ++m)
      for (const auto& [kind, field] : kinds)
        row.push_back(median(at_eval(slice(all, m, b.seeds), k, field)));
    losses.table.rows.push_back(row);
  }
  ExperimentTable summary{"summary",
                          "per agent: final and mean evaluation return (median over "
                          "seeds), seeds solved (eval >= 475), wall time",
                          {}};
  summary.table.header = {"final_median",  "final_q1",           "final_q3",
                          "auc_median",    "solved_fraction",    "steps_to_solve_median",
                          "wall_median_s", "wall_per_1k_steps_s"};
  std::vector<SettingStats> st;
  for (std::size_t m = 0; m < kModes.size(); ++m) {
    st.push_back(stats_of(slice(all, m, b.seeds)));
    const SettingStats& x = st.back();
    summary.table.labels.push_back(muzero::acting_mode_name(kModes[m]));
    summary.table.rows.push_back({x.final_median, x.final_q1, x.final_q3, x.auc_median,
                                  x.solved_fraction, x.steps_to_solve_median, x.wall_median,
                                  1000.0 * x.wall_median / static_cast<double>(b.env_steps)});
  }
  ExperimentResult r;
  r.tables = {steps_table, wall_table, losses, summary};
  r.findings = findings(st, b);
  return r;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "muzero-agents";
  s.family = "muzero";
  s.title =
      "Task 1: how do the homework's three agents (MCTS, naive depth search, policy-only "
      "acting) learn CartPole-v1, against environment steps and wall time?";
  s.questions = {"1.x"};
  s.params = budget_params();
  Panel steps{"environment steps", "greedy evaluation return", {}};
  Panel wall{"wall time [s] (shared machine)", "greedy evaluation return", {}};
  for (ActingMode mode : kModes) {
    const std::string a = muzero::acting_mode_name(mode);
    // The median with the quartiles as its bars.
    Series band;
    band.x = "env_steps";
    band.y = a + "_median";
    band.y_low = a + "_q1";
    band.y_high = a + "_q3";
    band.title = a + " (median, quartiles)";
    band.style = Series::Style::ErrorBars;
    steps.series.push_back(band);
    Series w;
    w.x = a + "_wall";
    w.y = a + "_median";
    w.title = a;
    wall.series.push_back(w);
  }
  std::vector<Panel> loss_panels;
  for (const char* kind : {"policy", "value", "reward"}) {
    Panel p{"environment steps", std::string(kind) + " loss (median over seeds)", {}};
    for (ActingMode mode : kModes) {
      Series l;
      l.x = "env_steps";
      l.y = muzero::acting_mode_name(mode) + "_" + kind;
      l.title = muzero::acting_mode_name(mode);
      p.series.push_back(l);
    }
    p.logy = std::string(kind) != "policy";  // value and reward losses span decades
    loss_panels.push_back(p);
  }
  s.figures = {
      {"", "MuZero on CartPole-v1: the homework's three agents", {steps}},
      {"losses", "MuZero on CartPole-v1: training losses of the three agents", loss_panels},
      {"wall", "MuZero on CartPole-v1: return against wall time (median over seeds)", {wall}},
      {"summary",
       "MuZero agents: final and mean evaluation return",
       {labelled_panel("final_median", "final return (median)"),
        labelled_panel("auc_median", "mean return over the run")}}};
  // Independent training runs over (agent, seed): two leave no core idle.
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
