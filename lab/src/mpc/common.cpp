#include "common.hpp"

#include <algorithm>
#include <cmath>

#include <utility>

namespace lookahead::lab::mpc_common {

PendulumMpcConfig base_config() {
  PendulumMpcConfig c;
  c.horizon = 10;
  c.steps = 200;
  c.solver.name = "ilqr";
  return c;
}

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> n = {
      "total_reward",   "step_us_median",       "step_us_p90",   "iterations_mean",
      "iterations_max", "unconverged_fraction", "swing_up_step", "held_upright"};
  return n;
}

std::vector<double> metric_columns(const EpisodeMetrics& m) {
  return {m.total_reward,          m.step_us_median,          m.step_us_p90,
          m.iterations_mean,       double(m.iterations_max),  double(m.unconverged) / m.steps,
          double(m.swing_up_step), m.held_upright ? 1.0 : 0.0};
}

std::vector<std::string> with_metrics(std::vector<std::string> head) {
  head.insert(head.end(), metric_names().begin(), metric_names().end());
  return head;
}

std::vector<double> with_metrics(std::vector<double> row, const EpisodeMetrics& m) {
  const std::vector<double> cols = metric_columns(m);
  row.insert(row.end(), cols.begin(), cols.end());
  return row;
}

double first(const CsvTable& t, const std::string& col) {
  return t.rows.front()[t.column(col)];
}

double last(const CsvTable& t, const std::string& col) {
  return t.rows.back()[t.column(col)];
}

std::size_t argmax(const CsvTable& t, const std::string& col) {
  const std::size_t c = t.column(col);
  std::size_t best = 0;
  for (std::size_t i = 1; i < t.rows.size(); ++i)
    if (t.rows[i][c] > t.rows[best][c]) best = i;
  return best;
}

ExperimentResult single_table(std::string caption, CsvTable table) {
  ExperimentResult e;
  e.tables.push_back({"", std::move(caption), std::move(table)});
  return e;
}

ExperimentParam horizon_param() {
  return {"horizon", "planning horizon T [steps]", 1, 500, true, false};
}

ExperimentParam lqr_iter_param() {
  return {"lqr_iter", "iLQR iterations per tick", 1, 1000, true, false};
}

Series line(std::string x, std::string y, std::string title) {
  Series s;
  s.x = std::move(x);
  s.y = std::move(y);
  s.title = std::move(title);
  return s;
}

Series points(std::string y, std::string title, std::vector<std::string> xtics) {
  Series s;
  s.y = std::move(y);
  s.title = std::move(title);
  s.style = Series::Style::Points;
  s.xtics = std::move(xtics);
  return s;
}

Series only(Series s, std::string where, double value, Series::Compare compare) {
  s.where = std::move(where);
  s.value = value;
  s.compare = compare;
  return s;
}

Evidence step_time_evidence(std::string name, std::string what, double median0, double p90_0,
                            double median1, double p90_1, int steps, double factor) {
  const auto relative_se = [steps](double median, double p90) {
    const double sigma = std::max(0.0, p90 - median) / 1.2816;
    return 1.2533 * sigma / std::sqrt(double(std::max(1, steps))) / median;
  };
  Evidence e;
  e.name = std::move(name);
  e.what = std::move(what);
  e.effect = std::log(median1 / median0) - std::log(factor);
  e.standard_error = std::hypot(relative_se(median0, p90_0), relative_se(median1, p90_1));
  e.n = steps;
  return e;
}

}  // namespace lookahead::lab::mpc_common
