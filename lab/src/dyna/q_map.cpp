// The Dyna experiments' Q heat maps (table "q_map" of dyna-planning): max_a Q
// and the greedy action per cell of the first seed, 10 episodes after its
// first goal and at the end, and the figure panel that draws one map.
#include <algorithm>
#include <limits>
#include <memory>
#include <utility>

#include <lookahead/dynamics/frozen_lake.hpp>

#include "common.hpp"

namespace lookahead::lab::dyna_common {

namespace {
// Episodes after the first goal at which the first map of a run is taken.
constexpr int kAfterGoal = 10;
}  // namespace

CsvTable q_map_table(const std::string& map,
                     const std::vector<std::pair<int, const tabular::DynaRun*>>& runs) {
  CsvTable t;
  t.header = {"map", "n", "episode", "row", "col", "max_q", "dx", "dy", "hole_row", "goal_row"};
  const FrozenLakeMap lake = FrozenLakeMap::named(map);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t which = 0; which < runs.size(); ++which) {
    const auto& [n, run] = runs[which];
    const tabular::DynaRun& r = *run;
    // The first seed again for N1 + kAfterGoal episodes: training is
    // deterministic given the seed.
    std::vector<std::pair<int, std::shared_ptr<const tabular::TabularAgent>>> stages;
    if (r.results.front().n1) {
      tabular::DynaRunConfig c = r.config;
      c.seeds = 1;
      c.threads = 1;
      c.episodes = std::min(*r.results.front().n1 + kAfterGoal, r.config.episodes);
      stages.push_back({c.episodes, tabular::run_dyna(c).agents.front()});
    } else {
      stages.push_back({0, nullptr});  // never reached the goal: no map
    }
    stages.push_back({r.config.episodes, r.agents.front()});
    for (std::size_t stage = 0; stage < 2; ++stage) {
      const auto& [episode, agent] = stages[stage];
      if (!agent) continue;
      const tabular::QTable& q = agent->q();
      for (int row = 0; row < lake.rows(); ++row)
        for (int col = 0; col < lake.cols(); ++col) {
          const int st = row * lake.cols() + col;
          const char cell = lake.at(row, col);
          const bool terminal = cell == 'H' || cell == 'G';
          double lo = q(st, 0);
          for (int a = 1; a < q.num_actions(); ++a) lo = std::min(lo, q(st, a));
          const bool choice = !terminal && q.max(st) > lo;
          const int a = q.argmax_first(st);
          const double dx = a == 0 ? -1 : a == 2 ? 1 : 0, dy = a == 1 ? 1 : a == 3 ? -1 : 0;
          t.rows.push_back({double(2 * which + stage), double(n), double(episode), double(row),
                            double(col), cell == 'H' ? nan : q.max(st), choice ? dx : nan,
                            choice ? dy : nan, cell == 'H' ? row : nan, cell == 'G' ? row : nan});
        }
    }
  }
  return t;
}

Panel q_map_panel(int map, const std::string& title) {
  const auto only = [map](Series x) {
    x.where = "map";
    x.value = map;
    return x;
  };
  Series cells = series("col", "row", "max_a Q", Series::Style::Image);
  cells.z = "max_q";
  Series arrows = series("col", "row", "greedy action", Series::Style::Vectors);
  arrows.dx = "dx";
  arrows.dy = "dy";
  Panel p{
      title,
      "row",
      {only(cells), only(arrows), only(series("col", "hole_row", "hole", Series::Style::Points)),
       only(series("col", "goal_row", "goal", Series::Style::Points))}};
  p.kind = Panel::Kind::HeatMap;
  return p;
}

}  // namespace lookahead::lab::dyna_common
