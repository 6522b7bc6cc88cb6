// Figures: the gnuplot script an experiment's Figure becomes (axis ranges,
// heat maps, horizontal categories, colours) and the data behind it
// (smoothed series), without running gnuplot.
#include <cmath>
#include <string>
#include <vector>

#include <boost/test/unit_test.hpp>

#include <lookahead/lab/experiment.hpp>
#include <lookahead/lab/plot.hpp>

#include "../test_support.hpp"

using namespace lookahead::lab;
using lookahead::CsvTable;
using lookahead::test::contains;

namespace {

const double kNan = std::nan("");

Series series(std::string x, std::string y, std::string title,
              Series::Style style = Series::Style::LinesPoints) {
  Series s;
  s.x = std::move(x);
  s.y = std::move(y);
  s.title = std::move(title);
  s.style = style;
  return s;
}

std::string script(const Figure& f, const CsvTable& t) {
  return gnuplot_script(f, figure_data(f, t, "test"), "data.csv", "figure.png", "test");
}

}  // namespace

BOOST_AUTO_TEST_SUITE(plot)

BOOST_AUTO_TEST_CASE(a_moving_average_is_the_mean_of_the_last_window_values) {
  const std::vector<double> m = moving_average({1, 2, 3, kNan, 5, 7}, 2);
  BOOST_TEST_REQUIRE(m.size() == 6u);
  BOOST_TEST(m[0] == 1.0);       // fewer values at the start
  BOOST_TEST(m[1] == 1.5);       // (1 + 2) / 2
  BOOST_TEST(m[2] == 2.5);       // (2 + 3) / 2
  BOOST_TEST(std::isnan(m[3]));  // a missing value stays missing
  BOOST_TEST(m[4] == 5.0);       // the NaN before it is skipped
  BOOST_TEST(m[5] == 6.0);       // (5 + 7) / 2
  BOOST_TEST(moving_average({4, 8}, 1) == (std::vector<double>{4, 8}));
}

BOOST_AUTO_TEST_CASE(axis_padding_never_crosses_zero_nor_leaves_the_unit_interval) {
  BOOST_TEST(axis_range({0, 5, 10}, false, false) == "[0:10.5]");        // not from -0.5
  BOOST_TEST(axis_range({0.2, 1}, false, false) == "[0.16:1]");          // not up to 1.04
  BOOST_TEST(axis_range({-10, 0}, false, false) == "[-10.5:0]");         // rewards <= 0
  BOOST_TEST(axis_range({-1, 1}, false, false) == "[-1.1:1.1]");         // both signs: padded
  BOOST_TEST(axis_range({0, 0}, false, false) == "[0:1]");               // all zero
  BOOST_TEST(axis_range({100, 200}, false, true) == "[0:210]");          // include_zero
  BOOST_TEST(axis_range({3, 700, 0, kNan}, true, false) == "[2:1000]");  // log: 1, 2, 5 x 10^k
  BOOST_TEST(axis_range({200, 300}, true, false) == "[100:1000]");       // a decade to label
  // Nothing to show (gnuplot cannot autoscale an axis without data).
  BOOST_TEST(axis_range({}, false, false) == "[0:1]");
  BOOST_TEST(axis_range({kNan, kNan}, false, true) == "[0:1]");
  BOOST_TEST(axis_range({kNan, -3}, true, false) == "[1:10]");
}

BOOST_AUTO_TEST_CASE(a_figure_of_non_negative_data_gets_non_negative_ranges) {
  CsvTable t;
  t.header = {"episode", "success", "steps"};
  for (int k = 0; k <= 100; ++k) t.rows.push_back({double(k), k / 100.0, 200.0 - k});
  Figure f{"",
           "toy",
           {{"episode", "success", {series("episode", "success", "success")}},
            {"episode", "steps", {series("episode", "steps", "steps")}}}};
  const std::string gp = script(f, t);
  BOOST_TEST(contains(gp, "set xrange [0:105]"));
  BOOST_TEST(contains(gp, "set yrange [0:1]"));     // a probability stays in [0, 1]
  BOOST_TEST(contains(gp, "set yrange [95:205]"));  // away from 0: padded both ways
  BOOST_TEST(!contains(gp, "[-"));
  BOOST_TEST(!contains(gp, "set offsets"));
}

BOOST_AUTO_TEST_CASE(a_smoothed_series_plots_its_moving_average) {
  CsvTable t;
  t.header = {"episode", "rate_a", "rate_b"};
  t.rows = {{1, 0, 1}, {2, 1, 1}, {3, 1, 0}};
  Series s = series("episode", "rate_*", "{}", Series::Style::Lines);
  s.smooth = 2;
  Figure f{"", "toy", {{"episode", "rate", {s}}}};
  const CsvTable data = figure_data(f, t, "test");
  BOOST_TEST(data.header == (std::vector<std::string>{"episode", "rate_a", "rate_b", "rate_a~mean2",
                                                      "rate_b~mean2"}));
  BOOST_TEST(data.column_values("rate_a~mean2") == (std::vector<double>{0, 0.5, 1}));
  BOOST_TEST(data.column_values("rate_b~mean2") == (std::vector<double>{1, 1, 0.5}));
  // The pattern still names the table's own columns, drawn smoothed.
  BOOST_TEST(series_columns(s, data, "test") == (std::vector<std::string>{"rate_a", "rate_b"}));
  const std::vector<std::string> clauses = plot_clauses(f.panels[0], data, "test");
  BOOST_TEST_REQUIRE(clauses.size() == 2u);
  BOOST_TEST(contains(clauses[0], "column(\"rate_a~mean2\")"));
  BOOST_TEST(contains(clauses[1], "title 'b'"));
}

BOOST_AUTO_TEST_CASE(categories_go_down_the_y_axis_in_a_horizontal_panel) {
  CsvTable t;
  t.header = {"value", "low", "high"};
  t.rows = {{3, 2, 4}, {5, 4, 6}, {7, 6, 8}};
  t.labels = {"a long setting name", "b", "c"};
  Series s = series("", "value", "", Series::Style::ErrorBars);
  s.y_low = "low";
  s.y_high = "high";
  s.xtics = {"label"};
  Panel p{"value", "", {s}};
  p.horizontal = true;
  p.include_zero = true;
  const std::string gp = script(Figure{"", "toy", {p}}, t);
  BOOST_TEST(contains(gp, "set yrange [2.5:-0.5]"));  // the first row at the top
  BOOST_TEST(contains(gp, "set xrange [0:8.4]"));
  BOOST_TEST(contains(gp, ":ytic(strcol(\"label\"))"));
  BOOST_TEST(contains(gp, "with xerrorbars"));
  BOOST_TEST(contains(gp, "set lmargin 23"));  // the longest label fits
}

BOOST_AUTO_TEST_CASE(long_category_labels_turn_a_panel_horizontal) {
  CsvTable t;
  t.header = {"reward"};
  t.labels = {"learned-features, 10, 200, 0.05", "learned-params, 2, 20, 0", "true, 0, 0, 0"};
  t.rows = {{-410}, {-415}, {-560}};
  Series s = series("", "reward", "total reward", Series::Style::Points);
  s.xtics = {"label"};
  const std::string gp = script(Figure{"", "toy", {{"run", "total reward", {s}}}}, t);
  BOOST_TEST(contains(gp, "set yrange [2.5:-0.5]"));
  BOOST_TEST(contains(gp, "set xlabel 'total reward'"));
  BOOST_TEST(contains(gp, "set ylabel 'run'"));
  BOOST_TEST(contains(gp, "DATA using (column(\"reward\")):0:ytic("));
  // Short labels stay along x.
  t.labels = {"a", "b", "c"};
  const std::string upright = script(Figure{"", "toy", {{"run", "total reward", {s}}}}, t);
  BOOST_TEST(contains(upright, "set xrange [-0.5:2.5]"));
  BOOST_TEST(contains(upright, ":xtic("));
}

BOOST_AUTO_TEST_CASE(heat_maps_are_square_with_row_0_on_top_and_one_colour_scale) {
  CsvTable t;
  t.header = {"map", "row", "col", "v", "dx", "dy"};
  for (int m = 0; m < 2; ++m)
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c)
        t.rows.push_back({double(m), double(r), double(c), m * 10.0 + r, 1, 0});
  Figure f{"", "maps", {}, 2};
  for (int m = 0; m < 2; ++m) {
    Series cells = series("col", "row", "value", Series::Style::Image);
    cells.z = "v";
    cells.where = "map";
    cells.value = m;
    Series arrows = series("col", "row", "action", Series::Style::Vectors);
    arrows.dx = "dx";
    arrows.dy = "dy";
    Panel p{"map", "row", {cells, arrows}};
    p.kind = Panel::Kind::HeatMap;
    f.panels.push_back(p);
  }
  const std::string gp = script(f, t);
  BOOST_TEST(contains(gp, "set size ratio -1"));
  BOOST_TEST(contains(gp, "set xrange [-0.5:2.5]"));
  BOOST_TEST(contains(gp, "set yrange [1.5:-0.5]"));
  BOOST_TEST(contains(gp, "set cbrange [0:11.55]"));  // both maps' values
  BOOST_TEST(contains(gp, "with boxxyerror fs solid 1.0 noborder lc palette z"));
  BOOST_TEST(contains(gp, "with vectors"));
  BOOST_TEST(contains(gp, "set origin 0.5,"));  // two panels side by side
  // A Vectors series must name its direction columns.
  Series bad = series("col", "row", "action", Series::Style::Vectors);
  BOOST_TEST(contains(lookahead::test::error_of([&] { series_columns(bad, t, "toy"); }),
                      "reads arrow column ''"));
}

BOOST_AUTO_TEST_CASE(a_legend_entry_keeps_its_colour_across_panels) {
  CsvTable t;
  t.header = {"x", "a", "b"};
  t.rows = {{1, 1, 2}, {2, 2, 3}};
  Figure f{"",
           "toy",
           {{"x", "y", {series("x", "a", "dyna"), series("x", "b", "tuned")}},
            {"x", "y", {series("x", "b", "tuned")}}}};
  const std::string gp = script(f, t);
  BOOST_TEST(contains(gp, "lc 2 title 'tuned'"));
  BOOST_TEST(!contains(gp, "lc 1 title 'tuned'"));
}

BOOST_AUTO_TEST_SUITE_END()
