#include "common.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

#include <lookahead/rl/tabular/exploration.hpp>

namespace lookahead::lab::dyna_common {

std::optional<double> optional_of(double v) {
  if (std::isnan(v)) return std::nullopt;
  return v;
}

std::string num_or_never(FindingBuilder& f, const std::string& name,
                         const std::optional<double>& v) {
  return v ? f.num(name, *v) : std::string("never");
}

std::string label_of(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

tabular::DynaRunConfig lake_runs(const ExperimentSettings& s, int episodes, int seeds) {
  tabular::DynaRunConfig c;
  c.map = "8x8";
  c.slippery = false;
  c.explore = "epsilon";
  c.episodes = episodes;
  c.seeds = seeds;
  c.seed = s.seed;
  c.threads = s.threads;
  return c;
}

std::vector<tabular::DynaRun> run_variants(const ExperimentSettings& s,
                                           const tabular::DynaRunConfig& base,
                                           const std::vector<Variant>& variants) {
  std::vector<tabular::DynaRun> runs;
  for (std::size_t k = 0; k < variants.size(); ++k) {
    tabular::DynaRunConfig c = base;
    variants[k].change(c);
    runs.push_back(tabular::run_dyna(c));
    s.report_progress(static_cast<int>(k + 1), static_cast<int>(variants.size()));
  }
  return runs;
}

CsvTable median_greedy_success_curves(const std::vector<Variant>& variants,
                                      const std::vector<tabular::DynaRun>& runs, int episodes) {
  CsvTable curves;
  curves.header = {"episode"};
  for (const auto& v : variants) curves.header.push_back("greedy_success_" + v.label);
  for (int ep = 0; ep < episodes; ++ep) {
    std::vector<double> row{double(ep + 1)};
    for (const tabular::DynaRun& r : runs) {
      std::vector<std::optional<double>> g;
      for (const auto& t : r.results) g.push_back(t.episodes[std::size_t(ep)].greedy_success);
      row.push_back(tabular::median_or_never(g).value_or(0.0));
    }
    curves.rows.push_back(std::move(row));
  }
  return curves;
}

Maze load_maze(const std::string& name) {
  GridMazeEnv env = make_maze(name);
  tabular::TabularMdp mdp = tabular::TabularMdp::from_environment(env, env.num_states());
  const int shortest = env.maze().shortest_path().value();
  return {std::move(env), std::move(mdp), shortest};
}

tabular::TrainingResult train_on_maze(const Maze& maze, tabular::TabularAgent& agent, int episodes,
                                      std::uint64_t seed, bool stop_when_optimal, double slack) {
  GridMazeEnv env = maze.env;
  tabular::TrainOptions t;
  t.episodes = episodes;
  t.seed = seed;
  t.oracle = &maze.mdp;
  t.eval_horizon = static_cast<int>(std::floor(slack * maze.shortest));
  t.stop_when_optimal = stop_when_optimal;
  return tabular::train(agent, env, t);
}

tabular::DynaQOptions textbook_dyna(int n, double alpha) {
  tabular::DynaQOptions o;
  o.alpha = alpha;
  o.gamma = 0.95;
  o.exploration = tabular::ExplorationOptions::epsilon_greedy(0.1);
  o.planning_steps = n;
  return o;
}

Series series(std::string x, std::string y, std::string title, Series::Style style) {
  Series s;
  s.x = std::move(x);
  s.y = std::move(y);
  s.title = std::move(title);
  s.style = style;
  return s;
}

Panel labelled_panel(const std::string& column, const std::string& label, bool log) {
  return labelled_panel({{column, ""}}, label, log);
}

Panel labelled_panel(const std::vector<std::pair<std::string, std::string>>& columns,
                     const std::string& label, bool log) {
  Panel p{label, "", {}, log, false};
  p.horizontal = true;
  for (const auto& [column, title] : columns) {
    Series s = series("", column, title, Series::Style::Points);
    s.xtics = {"label"};
    p.series.push_back(s);
  }
  return p;
}

}  // namespace lookahead::lab::dyna_common
