// OutputSet: targets checked when declared, written together or not at all,
// special files and links handled, two flags on one file refused.
#include <filesystem>
#include <fstream>

#include <sys/stat.h>
#include <unistd.h>

#include <boost/test/unit_test.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/output_set.hpp>

#include "../test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;
namespace fs = std::filesystem;

namespace {

// A fresh directory for one case.
fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("lookahead_output_set_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void put(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(output_set)

BOOST_AUTO_TEST_CASE(all_outputs_commit_together) {
  const fs::path d = scratch("together");
  put(d / "a.csv", "old a");
  put(d / "b.json", "old b");
  OutputSet out;
  const auto a = out.add("--csv", (d / "a.csv").string());
  const auto b = out.add("--json", (d / "sub" / "b.json").string());  // parent made at commit
  out.set(a, "new a");
  out.set(b, "new b");
  out.commit();
  BOOST_TEST(read_text_file((d / "a.csv").string()) == "new a");
  BOOST_TEST(read_text_file((d / "sub" / "b.json").string()) == "new b");
  // No temporary is left next to the targets.
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(d)) files += e.is_regular_file();
  BOOST_TEST(files == 3);
}

BOOST_AUTO_TEST_CASE(a_failed_output_replaces_nothing) {
  const fs::path d = scratch("failed");
  put(d / "prev.csv", "precious");
  OutputSet out;
  const auto a = out.add("--csv", (d / "prev.csv").string());
  const auto b = out.add("--json", (d / "gone" / "x.json").string());
  out.set(a, "new");
  out.set(b, "new");
  // The second target's directory becomes impossible after the check.
  put(d / "gone", "a file where the directory should be");
  const std::string e = error_of([&] { out.commit(); });
  BOOST_TEST(contains(e, "--json: cannot create the directory"), e);
  BOOST_TEST(read_text_file((d / "prev.csv").string()) == "precious");
  int files = 0;
  for (const auto& f : fs::directory_iterator(d)) files += f.is_regular_file();
  BOOST_TEST(files == 2);  // prev.csv and the blocking file: no temporary left
}

BOOST_AUTO_TEST_CASE(special_files_directories_and_bad_paths_are_refused) {
  const fs::path d = scratch("special");
  OutputSet out;
  BOOST_TEST(contains(error_of([&] { out.add("--out", "/dev/null"); }),
                      "--out: '/dev/null' is a character device, not a file (use '-'"));
  BOOST_REQUIRE(::mkfifo((d / "fifo").c_str(), 0600) == 0);
  BOOST_TEST(contains(error_of([&] { out.add("--out", (d / "fifo").string()); }), "is a FIFO"));
  BOOST_TEST(contains(error_of([&] { out.add("--out", d.string()); }), "is a directory"));
  BOOST_TEST(
      contains(error_of([&] { out.add("--out", (d / "x").string() + "/"); }), "ends in '/'"));
  BOOST_TEST(contains(error_of([&] { out.add("--out", ""); }), "--out: the path is empty"));
  put(d / "file", "x");
  BOOST_TEST(contains(error_of([&] { out.add("--csv", (d / "file" / "a.csv").string()); }),
                      "is a file, not a directory"));
  // /dev/null stays what it was.
  struct stat st {};
  BOOST_TEST(::stat("/dev/null", &st) == 0);
  BOOST_TEST(S_ISCHR(st.st_mode));
}

BOOST_AUTO_TEST_CASE(links_are_written_through_and_two_flags_on_one_file_refused) {
  const fs::path d = scratch("links");
  put(d / "real.csv", "old");
  fs::create_symlink(d / "real.csv", d / "link.csv");
  OutputSet out;
  const auto h = out.add("--csv", (d / "link.csv").string());
  BOOST_TEST(contains(error_of([&] { out.add("--json", (d / "real.csv").string()); }),
                      "--json and --csv both write"));
  out.set(h, "new");
  out.commit();
  BOOST_TEST(fs::is_symlink(d / "link.csv"));
  BOOST_TEST(read_text_file((d / "real.csv").string()) == "new");

  fs::create_symlink(d / "loop_b", d / "loop_a");
  fs::create_symlink(d / "loop_a", d / "loop_b");
  OutputSet other;
  BOOST_TEST(contains(error_of([&] { other.add("--out", (d / "loop_a").string()); }),
                      "loop of symbolic links"));
  other.add("--csv", "-");
  BOOST_TEST(contains(error_of([&] { other.add("--json", "-"); }),
                      "--json and --csv both write to standard output"));
}

BOOST_AUTO_TEST_CASE(output_directories_are_checked) {
  const fs::path d = scratch("dirs");
  check_output_directory("--out", (d / "new" / "run").string());  // fine: created later
  put(d / "file", "x");
  BOOST_TEST(contains(error_of([&] { check_output_directory("--out", (d / "file").string()); }),
                      "is a file, not a directory"));
  BOOST_TEST(contains(error_of([&] { check_output_directory("--out", ""); }), "empty"));
}

BOOST_AUTO_TEST_SUITE_END()
