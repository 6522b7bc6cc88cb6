// Numeric CSV reading/writing and atomic file writes.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include <unistd.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

#include "../test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("lookahead_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(csv)

BOOST_AUTO_TEST_CASE(reference_files_round_trip_byte_for_byte) {
  // Formatting with %.17g and nan reproduces the generator's text exactly.
  for (const char* file : {"pendulum_c_clip_torque.csv", "cartpole_2_alternate.csv",
                           "frozenlake_traj_4x4_slippery_seed1_goal.csv",
                           "ode_pendulum_th1_b0p1_u0p5.csv", "frozenlake_P_8x8_slippery.csv"}) {
    const std::string text = read_text_file(test::reference_path(file));
    BOOST_TEST(to_csv(parse_csv(text, file)) == text, file);
  }
}

BOOST_AUTO_TEST_CASE(numbers_round_trip) {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-300, 1e300, 3.141592653589793, 0.0})
    BOOST_TEST(std::stod(format_number(v)) == v);
  BOOST_TEST(format_number(std::nan("")) == "nan");
  BOOST_TEST(format_number(-INFINITY) == "-inf");
  BOOST_TEST(format_number(2.0) == "2");
}

BOOST_AUTO_TEST_CASE(malformed_input_names_line_and_column) {
  const std::string bad_number = error_of([] { parse_csv("a,b\n1,2\n3,x\n", "f.csv"); });
  BOOST_TEST(bad_number == "f.csv line 3, column 'b': 'x' is not a number");
  const std::string ragged = error_of([] { parse_csv("a,b\n1,2,3\n", "f.csv"); });
  BOOST_TEST(ragged.find("line 2: 3 fields, the header has 2") != std::string::npos, ragged);
  BOOST_TEST(error_of([] { parse_csv("", "f.csv"); }).find("empty") != std::string::npos);
  BOOST_TEST(error_of([] { parse_csv("a,b\n1,\n", "f.csv"); }).find("'' is not a number") !=
             std::string::npos);
  const CsvTable t = parse_csv("a,b\r\n1,nan\r\n", "f.csv");
  BOOST_TEST(std::isnan(t.rows[0][1]));
  BOOST_TEST(error_of([&] { t.column("c"); }) == "no column 'c' (columns: a, b)");
  BOOST_TEST(error_of([] { read_csv("/nonexistent/x.csv"); }).find("/nonexistent/x.csv") !=
             std::string::npos);
}

BOOST_AUTO_TEST_CASE(label_column_round_trips) {
  CsvTable t;
  t.header = {"reward", "time"};
  t.rows = {{-412.3, 6.5}, {-360.5, 21.0}};
  t.labels = {"ilqr", "nlopt:LN_BOBYQA"};
  const std::string text = to_csv(t);
  BOOST_TEST(text ==
             "label,reward,time\nilqr,-412.30000000000001,6.5\nnlopt:LN_BOBYQA,-360.5,21\n");
  const CsvTable back = parse_csv(text, "t.csv");
  BOOST_TEST(back.labels == t.labels, boost::test_tools::per_element());
  BOOST_TEST(back.header == t.header, boost::test_tools::per_element());
  BOOST_TEST(back.rows[1][0] == -360.5);
  t.labels.pop_back();
  BOOST_CHECK_THROW(to_csv(t), Error);
  // A comma or a line break would shift the fields: refused, naming it.
  t.labels = {"ilqr", "a, b"};
  BOOST_TEST(error_of([&] { to_csv(t); }).find("label 'a, b' holds a comma") != std::string::npos);
  t.labels = {"ilqr", "ok"};
  t.header = {"reward", "ti\nme"};
  BOOST_CHECK_THROW(to_csv(t), Error);
}

BOOST_AUTO_TEST_CASE(strict_numbers_repeated_columns_and_binary_are_refused) {
  BOOST_TEST(error_of([] { parse_csv("a,b,a\n1,2,3\n", "f.csv"); }) ==
             "f.csv line 1: column 'a' appears twice in the header");
  BOOST_TEST(contains(error_of([] { parse_csv("a\n0x10\n", "f.csv"); }), "'0x10' is not a number"));
  BOOST_TEST(contains(error_of([] { parse_csv("a\n 1\n", "f.csv"); }), "' 1' is not a number"));
  BOOST_TEST(contains(error_of([] { parse_csv("a\n1e400\n", "f.csv"); }), "'1e400'"));
  BOOST_TEST(contains(error_of([] { parse_csv(std::string("a\n1\0\n", 6), "f.csv"); }),
                      "f.csv line 2: a NUL byte"));
  const CsvTable t = parse_csv("a,b\n+1,-2.5e-3\nnan,1e-320\n", "f.csv");
  BOOST_TEST(t.rows[0][0] == 1.0);
  BOOST_TEST(t.rows[0][1] == -2.5e-3);
  BOOST_TEST(std::isnan(t.rows[1][0]));
  BOOST_TEST(t.rows[1][1] > 0.0);  // a subnormal is a number
}

BOOST_AUTO_TEST_CASE(read_csv_streams_the_columns_asked_for_within_limits) {
  const fs::path dir = fresh_dir("stream");
  const std::string path = (dir / "t.csv").string();
  std::ofstream(path) << "x,action,y\n1,2,3\n4,5,6\n";
  CsvReadOptions o;
  o.required = {"action"};
  o.optional = {"y", "missing"};
  const CsvTable t = read_csv(path, o);
  BOOST_TEST(t.header == (std::vector<std::string>{"action", "y"}),
             boost::test_tools::per_element());
  BOOST_TEST(t.rows[1] == (std::vector<double>{5, 6}), boost::test_tools::per_element());
  // Every field is still checked, kept or not.
  std::ofstream(path) << "x,action\nabc,2\n";
  BOOST_TEST(contains(error_of([&] { read_csv(path, o); }), "column 'x': 'abc'"));
  // A missing column is found at the header, before a malformed row.
  std::ofstream(path) << "torque\n1\n1,2\n";
  BOOST_TEST(
      contains(error_of([&] { read_csv(path, o); }), "no column 'action' (columns: torque)"));
  std::ofstream(path) << "action\n1\n2\n3\n";
  o.max_rows = 2;
  BOOST_TEST(contains(error_of([&] { read_csv(path, o); }), "line 4: more than 2 data rows"));
  o.max_rows = 3;
  BOOST_TEST(read_csv(path, o).rows.size() == 3u);
  o.max_bytes = 10;
  BOOST_TEST(contains(error_of([&] { read_csv(path, o); }), "more than the limit of 10 bytes"));
  std::ofstream(path) << "action\n" << std::string(kMaxCsvLineBytes + 1, '1') << "\n";
  BOOST_TEST(contains(error_of([&] { read_csv(path); }), "line 2: longer than 1 MiB"));
  // A directory is a directory, not "an empty file"; an endless device stops at the limit.
  BOOST_TEST(contains(error_of([&] { read_csv(dir.string()); }), "is a directory"));
  BOOST_TEST(contains(error_of([&] { read_text_file(dir.string()); }), "is a directory"));
  BOOST_TEST(contains(error_of([] { read_csv("/dev/zero"); }), "/dev/zero line 1: a NUL byte"));
  BOOST_TEST(contains(error_of([] { read_text_file("/dev/zero", 1000); }),
                      "more than the limit of 1000 bytes"));
  BOOST_TEST(
      contains(error_of([&] { read_text_file(path, 5); }), "more than the limit of 5 bytes"));
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(atomic_write_replaces_or_keeps) {
  const fs::path dir = fresh_dir("atomic");
  const std::string path = (dir / "out.csv").string();
  write_file_atomic(path, "first\n");
  BOOST_TEST(read_text_file(path) == "first\n");
  write_file_atomic(path, "second\n");
  BOOST_TEST(read_text_file(path) == "second\n");
  // Only the target remains: no temporary file is left behind.
  BOOST_TEST(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
  // A missing directory is an error that writes nothing.
  const std::string missing = (dir / "no" / "out.csv").string();
  BOOST_TEST(error_of([&] { write_file_atomic(missing, "x"); }).find("does not exist") !=
             std::string::npos);
  BOOST_TEST(!fs::exists(missing));
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_SUITE_END()
