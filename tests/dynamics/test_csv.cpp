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
