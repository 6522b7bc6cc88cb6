// Cells (lab/cells.hpp): exact text encoding of results, an experiment split
// into cells gives the same result for any schedule, and the cell store keeps
// what a killed run finished.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/lab/cells.hpp>

using namespace lookahead;
using namespace lookahead::lab;

namespace {

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

void check_equal(const ExperimentResult& a, const ExperimentResult& b) {
  BOOST_TEST(a.name == b.name);
  BOOST_REQUIRE_EQUAL(a.tables.size(), b.tables.size());
  for (std::size_t t = 0; t < a.tables.size(); ++t) {
    const auto &x = a.tables[t], &y = b.tables[t];
    BOOST_TEST(x.suffix == y.suffix);
    BOOST_TEST(x.caption == y.caption);
    BOOST_TEST(x.table.header == y.table.header, boost::test_tools::per_element());
    BOOST_TEST(x.table.labels == y.table.labels, boost::test_tools::per_element());
    BOOST_REQUIRE_EQUAL(x.table.rows.size(), y.table.rows.size());
    for (std::size_t r = 0; r < x.table.rows.size(); ++r)
      for (std::size_t c = 0; c < x.table.rows[r].size(); ++c)
        BOOST_TEST(same_bits(x.table.rows[r][c], y.table.rows[r][c]));
  }
  BOOST_REQUIRE_EQUAL(a.findings.size(), b.findings.size());
  for (std::size_t i = 0; i < a.findings.size(); ++i) {
    BOOST_TEST(a.findings[i].text == b.findings[i].text);
    BOOST_TEST(a.findings[i].verdict == b.findings[i].verdict);
    BOOST_TEST(a.findings[i].claim == b.findings[i].claim);
    BOOST_TEST(a.findings[i].question == b.findings[i].question);
    BOOST_TEST((a.findings[i].numbers == b.findings[i].numbers));
  }
}

// A toy experiment of 3 settings x `seeds` seeds: each cell draws from its
// own seeded generator; combine sums per setting.
ExperimentSpec toy_spec() {
  ExperimentSpec s;
  s.name = "toy-cells";
  s.family = "mpc";
  s.title = "toy";
  s.questions = {"3.1"};
  s.cells = [](const ExperimentSettings& st) {
    std::vector<Cell> cells;
    for (const char* name : {"a", "b", "c"})
      for (int k = 0; k < st.seeds_or(2); ++k)
        cells.push_back({std::string(name) + "/seed-" + std::to_string(k), 1.0 + k});
    return cells;
  };
  s.run_cell = [](const ExperimentSettings& st, const Cell& cell) {
    BOOST_TEST(st.threads == 1);
    Rng rng(st.seed * 1000 + cell.index);
    ExperimentResult r;
    r.tables.push_back({"", "draws", {}});
    r.tables[0].table.header = {"x"};
    for (int i = 0; i < 5; ++i) r.tables[0].table.rows.push_back({rng.normal()});
    return r;
  };
  s.combine = [](const ExperimentSettings& st, const std::vector<ExperimentResult>& parts) {
    const int seeds = st.seeds_or(2);
    ExperimentResult r;
    r.tables.push_back({"", "sum of draws per setting", {}});
    r.tables[0].table.header = {"sum"};
    for (std::size_t setting = 0; setting < 3; ++setting) {
      double sum = 0;
      for (int k = 0; k < seeds; ++k)
        for (const auto& row : parts[setting * seeds + k].tables[0].table.rows) sum += row[0];
      r.tables[0].table.rows.push_back({sum});
      r.tables[0].table.labels.push_back(std::string(1, char('a' + setting)));
    }
    return r;
  };
  return s;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lab_cells)

BOOST_AUTO_TEST_CASE(the_simulated_makespan_follows_longest_first_list_scheduling) {
  // 7, 5, 4, 3, 1 on two workers: 7 | 5, then 4 joins 5 (9), 3 joins 7 (10),
  // 1 joins 9: max(10, 10) = 10.
  const std::vector<double> cells = {3, 7, 1, 5, 4};
  BOOST_TEST(lab::list_schedule_makespan(cells, 2) == 10.0);
  BOOST_TEST(lab::list_schedule_makespan(cells, 1) == 20.0);  // the sum
  BOOST_TEST(lab::list_schedule_makespan(cells, 5) == 7.0);   // the longest cell
  BOOST_TEST(lab::list_schedule_makespan(cells, 100) == 7.0);
  BOOST_TEST(lab::list_schedule_makespan({}, 3) == 0.0);
  // Never below either bound: the longest cell and the total over the workers.
  const std::vector<double> many = {2.5, 9, 1, 1, 4, 4, 3, 8, 0.5, 6};
  for (int w = 1; w <= 12; ++w) {
    const double m = lab::list_schedule_makespan(many, w);
    BOOST_TEST(m >= 9.0);
    BOOST_TEST(m >= 39.0 / w - 1e-12);
    BOOST_TEST(m <= 39.0 / w + 9.0);  // the list-scheduling bound
  }
  BOOST_CHECK_THROW(lab::list_schedule_makespan(cells, 0), Error);
  BOOST_CHECK_THROW(lab::list_schedule_makespan({1.0, -2.0}, 2), Error);
}

BOOST_AUTO_TEST_CASE(encoding_round_trips_every_bit_and_byte) {
  ExperimentResult r;
  r.name = "x";
  r.tables.push_back({"", "caption, with\na newline", {}});
  CsvTable& t = r.tables[0].table;
  t.header = {"a", "b,c", ""};
  t.labels = {"one, \"two\"", "3:4\n5"};
  t.rows = {{0.1, -0.0, std::numeric_limits<double>::quiet_NaN()},
            {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
             std::numeric_limits<double>::denorm_min()}};
  r.tables.push_back({"empty", "", {}});
  Finding f;
  f.text = "quotes 0.1";
  f.numbers = {{"v", 0.1}, {"w", 1e300}};
  f.verdict = "confirms";
  f.claim = "some-claim";
  r.findings.push_back(f);
  const std::string text = encode_result(r);
  const ExperimentResult back = decode_result(text, "memory");
  check_equal(r, back);
  BOOST_TEST(std::signbit(back.tables[0].table.rows[0][1]));
  BOOST_TEST(encode_result(back) == text);
}

BOOST_AUTO_TEST_CASE(malformed_text_is_an_error_naming_the_source) {
  ExperimentResult r;
  r.name = "x";
  r.tables.push_back({"", "c", {}});
  r.tables[0].table.header = {"a"};
  r.tables[0].table.rows = {{1.0}};
  const std::string text = encode_result(r);
  const auto fails = [](const std::string& t) {
    try {
      decode_result(t, "cell.txt");
    } catch (const Error& e) {
      return std::string(e.what()).find("cell.txt") != std::string::npos;
    }
    return false;
  };
  BOOST_TEST(fails(""));
  BOOST_TEST(fails(text.substr(0, text.size() / 2)));
  BOOST_TEST(fails(text + "more"));
  std::string bad = text;
  bad.replace(bad.find("\n1\n"), 3, "\nabc\n");
  BOOST_TEST(fails(bad));
  BOOST_TEST(fails("lookahead-result/1\n1:x\ntables 99999999\n"));
}

BOOST_AUTO_TEST_CASE(a_split_experiment_gives_one_result_for_any_schedule) {
  const ExperimentSpec spec = toy_spec();
  ExperimentSettings s;
  s.seed = 4;
  s.seeds = 3;
  s.threads = 1;
  const ExperimentResult one = run_cells(spec, s);
  s.threads = 4;
  const ExperimentResult four = run_cells(spec, s);
  check_equal(one, four);
  BOOST_TEST(one.name == "toy-cells");
  BOOST_TEST((run_experiment(spec, s).tables[0].table.rows == one.tables[0].table.rows));

  // Cells run one by one in reverse order, each sent through text, as another
  // process would: the same result.
  const std::vector<Cell> cells = experiment_cells(spec, s);
  BOOST_REQUIRE_EQUAL(cells.size(), 9u);
  BOOST_TEST(cells[4].index == 4u);
  BOOST_TEST(cells[4].id == "b/seed-1");
  std::vector<ExperimentResult> parts(cells.size());
  for (std::size_t i = cells.size(); i-- > 0;)
    parts[i] = decode_result(encode_result(run_cell(spec, s, cells[i])), "cell");
  check_equal(combine_cells(spec, s, parts), one);

  parts.pop_back();
  BOOST_CHECK_THROW(combine_cells(spec, s, parts), Error);
  // Another base seed gives other numbers (the cells use it).
  s.seed = 5;
  BOOST_TEST((run_cells(spec, s).tables[0].table.rows != one.tables[0].table.rows));
}

BOOST_AUTO_TEST_CASE(an_unsplit_experiment_is_one_cell) {
  ExperimentSpec spec = toy_spec();
  spec.cells = nullptr;
  spec.run_cell = nullptr;
  spec.combine = nullptr;
  spec.expected_seconds = {3, 30, 300};
  spec.run = [](const ExperimentSettings&) {
    ExperimentResult r;
    r.tables.push_back({"", "t", {}});
    r.tables[0].table.header = {"x"};
    r.tables[0].table.rows = {{1.5}};
    return r;
  };
  ExperimentSettings s;
  s.profile = ExperimentProfile::Quick;
  const std::vector<Cell> cells = experiment_cells(spec, s);
  BOOST_REQUIRE_EQUAL(cells.size(), 1u);
  BOOST_TEST(cells[0].id == "all");
  BOOST_TEST(cells[0].expected_seconds == 30.0);
  const ExperimentResult r = combine_cells(spec, s, {run_cell(spec, s, cells[0])});
  BOOST_TEST(r.tables[0].table.rows[0][0] == 1.5);
}

BOOST_AUTO_TEST_CASE(bad_cells_are_errors_naming_the_experiment_and_cell) {
  ExperimentSpec spec = toy_spec();
  ExperimentSettings s;
  spec.cells = [](const ExperimentSettings&) { return std::vector<Cell>{{"a", 1}, {"a", 1}}; };
  BOOST_CHECK_EXCEPTION(experiment_cells(spec, s), Error, [](const Error& e) {
    return std::string(e.what()).find("cell 'a' appears twice") != std::string::npos;
  });
  spec.cells = [](const ExperimentSettings&) { return std::vector<Cell>{{"a b", 1}}; };
  BOOST_CHECK_THROW(experiment_cells(spec, s), Error);
  spec.cells = [](const ExperimentSettings&) { return std::vector<Cell>{}; };
  BOOST_CHECK_THROW(experiment_cells(spec, s), Error);
  spec = toy_spec();
  spec.run_cell = [](const ExperimentSettings&, const Cell& c) -> ExperimentResult {
    if (c.id == "b/seed-1") throw Error("diverged");
    return {};
  };
  BOOST_CHECK_EXCEPTION(run_cells(spec, s), Error, [](const Error& e) {
    const std::string w = e.what();
    return w.find("toy-cells") != std::string::npos && w.find("b/seed-1") != std::string::npos &&
           w.find("diverged") != std::string::npos;
  });
}

BOOST_AUTO_TEST_CASE(the_store_keeps_finished_cells_by_key_and_version) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "lookahead_test_cell_store";
  std::filesystem::remove_all(dir);
  const ExperimentSpec spec = toy_spec();
  ExperimentSettings s;
  s.seed = 9;
  const std::vector<Cell> cells = experiment_cells(spec, s);
  const std::string key = cell_key(spec, s, cells[2]);
  ExperimentSettings other = s;
  other.seed = 10;
  BOOST_TEST(cell_key(spec, other, cells[2]) != key);
  other = s;
  other.threads = 7;  // threads change no number
  BOOST_TEST(cell_key(spec, other, cells[2]) == key);
  other.params["x"] = {1, 2};
  BOOST_TEST(cell_key(spec, other, cells[2]) != key);

  const CellStore store(dir.string(), "1.0");
  BOOST_TEST(!store.find(key).has_value());
  const ExperimentResult r = run_cell(spec, s, cells[2]);
  store.put(key, r);
  const auto found = store.find(key);
  BOOST_REQUIRE(found.has_value());
  check_equal(*found, r);
  BOOST_TEST(!store.find(cell_key(spec, s, cells[3])).has_value());
  // Another program version's cells are not reused.
  BOOST_TEST(!CellStore(dir.string(), "1.1").find(key).has_value());
  // A damaged file is an error naming it, not a silent recomputation.
  {
    std::ofstream f(store.path_for(key), std::ios::app);
    f << "junk";
  }
  BOOST_CHECK_EXCEPTION(store.find(key), Error, [&](const Error& e) {
    return std::string(e.what()).find(store.path_for(key)) != std::string::npos;
  });
  std::filesystem::remove_all(dir);
}

BOOST_AUTO_TEST_SUITE_END()
