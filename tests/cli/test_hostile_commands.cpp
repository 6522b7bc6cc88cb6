// Hostile input to `rollout`, `mpc`, `value-fit`, `dyna` and `search` (issue
// 16): a case per class of the issue these commands can show, and the
// classes found beyond them. Every refusal is exit 2 with ONE line on stderr
// naming the flag or file and the value, never "internal error"; every file
// that must survive is compared byte for byte before and after.
#include <boost/test/unit_test.hpp>

#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>

#include "../test_support.hpp"
#include "cli_test_support.hpp"

namespace fs = std::filesystem;
using lookahead::read_text_file;
using lookahead::test::CliRun;
using lookahead::test::quote;

namespace {

// A fresh scratch directory for one case (an immutable leftover of an
// aborted run is made mutable first, so it can be removed).
fs::path scratch(const std::string& name) {
  const fs::path d = lookahead::test::cli_tmp_dir("hostile_commands") / name;
  if (fs::exists(d)) {
    ::umount2((d / "full").c_str(), MNT_DETACH);  // a tmpfs an aborted run left mounted
    const std::string unlock = "chattr -R -i " + quote(d.string()) + " >/dev/null 2>&1";
    [[maybe_unused]] const int ignored = std::system(unlock.c_str());
    std::error_code ec;
    fs::permissions(d, fs::perms::owner_all, fs::perm_options::add, ec);
  }
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void put(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

std::string q(const fs::path& p) {
  return quote(p.string());
}

std::string ref(const std::string& file) {
  return quote(lookahead::test::reference_path(file));
}

const std::string kPendulumActions = ref("pendulum_c_clip_torque.csv");
const std::string kLakeActions = ref("frozenlake_traj_4x4_nonslippery_to_goal.csv");

int run_number = 0;

CliRun run(const std::string& args) {
  return lookahead::test::run_cli(args, "run" + std::to_string(run_number++), "hostile_commands");
}

// `lookahead <args>` started by `sh -c '<setup>; exec lookahead ...'`, for
// limits the shell sets (ulimit) before the program starts.
CliRun run_in_shell(const std::string& setup, const std::string& args) {
  const fs::path dir = lookahead::test::cli_tmp_dir("hostile_commands");
  const std::string tag = "shell" + std::to_string(run_number++);
  const fs::path out = dir / (tag + ".stdout"), err = dir / (tag + ".stderr");
  const std::string inner = setup + "; exec " + quote(std::getenv("LOOKAHEAD_CLI")) + " " + args +
                            " >" + q(out) + " 2>" + q(err);
  std::string escaped;  // inner inside single quotes
  for (const char c : inner) escaped += c == '\'' ? std::string("'\\''") : std::string(1, c);
  const int status = std::system(("sh -c '" + escaped + "'").c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text_file(out.string());
  r.err = read_text_file(err.string());
  return r;
}

// The shape of every refusal: exit 2, one line "lookahead: error: ...",
// naming what `needles` hold.
void expect_refused(const CliRun& r, const std::string& args,
                    const std::vector<std::string>& needles) {
  BOOST_TEST_CONTEXT(args) {
    BOOST_TEST(r.code == 2, r.err);
    BOOST_TEST(std::count(r.err.begin(), r.err.end(), '\n') == 1, r.err);
    BOOST_TEST(r.err.rfind("lookahead: error: ", 0) == 0u, r.err);
    BOOST_TEST(r.err.find("internal error") == std::string::npos, r.err);
    for (const auto& n : needles)
      BOOST_TEST(r.err.find(n) != std::string::npos, n << " in " << r.err);
  }
}

struct Refusal {
  std::string args;
  std::vector<std::string> needles;
};

void expect_all_refused(const std::vector<Refusal>& cases) {
  for (const auto& c : cases) expect_refused(run(c.args), c.args, c.needles);
}

// Makes `dir` unwritable for this process: immutable for root (chmod does
// not stop root), mode 0555 otherwise. False when neither works here.
bool make_read_only(const fs::path& dir) {
  if (::geteuid() == 0) {
    const std::string cmd = "chattr +i " + q(dir) + " >/dev/null 2>&1";
    return std::system(cmd.c_str()) == 0;
  }
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  return ::access(dir.c_str(), W_OK) != 0;
}

void make_writable(const fs::path& dir) {
  const std::string cmd = "chattr -i " + q(dir) + " >/dev/null 2>&1";
  [[maybe_unused]] const int ignored = std::system(cmd.c_str());
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add);
}

// A full file system: a 64 KiB tmpfs filled to the last page, when this
// process may mount one (root); unmounted at the end of the case.
class FullFileSystem {
 public:
  explicit FullFileSystem(const fs::path& dir) : dir_(dir) {
    fs::create_directories(dir);
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=64k") == 0;
  }
  ~FullFileSystem() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  FullFileSystem(const FullFileSystem&) = delete;
  FullFileSystem& operator=(const FullFileSystem&) = delete;
  bool mounted() const { return mounted_; }
  // Writes `name`, then fills what is left.
  void fill_after(const std::string& name, const std::string& text) {
    put(dir_ / name, text);
    std::ofstream filler(dir_ / "filler", std::ios::binary);
    const std::string page(4096, 'x');
    for (int i = 0; i < 64 && filler; ++i) filler.write(page.data(), 4096).flush();
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
};

double seconds_of(const std::chrono::steady_clock::time_point& start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool is_char_device(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

bool is_named_pipe(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(hostile_commands)

// Class 1: a device, FIFO or a link to a device as --out/--csv/--json is
// refused and left what it was; /dev/null and /dev/full are refused untouched;
// a link to a file is written through.
BOOST_AUTO_TEST_CASE(class1_special_output_targets_are_refused_untouched) {
  const fs::path d = scratch("class1");
  BOOST_REQUIRE(::mkfifo((d / "fifo").c_str(), 0600) == 0);
  fs::create_symlink("/dev/null", d / "null_link");
  fs::create_symlink(d / "loop_b", d / "loop_a");
  fs::create_symlink(d / "loop_a", d / "loop_b");
  const bool have_node = ::geteuid() == 0 && ::mknod((d / "node").c_str(), S_IFCHR | 0600,
                                                     makedev(1, 3)) == 0;  // like /dev/null
  std::vector<Refusal> cases = {
      {"rollout --env pendulum --actions " + kPendulumActions + " --out /dev/null",
       {"--out", "'/dev/null' is a character device"}},
      {"mpc --steps 2 --quiet --json /dev/full", {"--json", "'/dev/full' is a character device"}},
      {"value-fit --grid 2x1 --horizon 10 --fourier 0 --degree 0 --out /dev/full",
       {"--out", "/dev/full"}},
      {"dyna --seeds 1 --episodes 2 --quiet --csv " + q(d / "fifo"), {"--csv", "is a FIFO"}},
      {"search --episodes 1 --max-steps 2 --quiet --json " + q(d / "null_link"),
       {"--json", "null_link", "character device"}},
      {"mpc --steps 2 --quiet --csv " + q(d / "loop_a"), {"--csv", "loop of symbolic links"}},
  };
  if (have_node)
    cases.push_back(
        {"rollout --env pendulum --actions " + kPendulumActions + " --out " + q(d / "node"),
         {"--out", "node", "character device"}});
  else
    BOOST_TEST_MESSAGE("not root: no mknod case");
  expect_all_refused(cases);
  BOOST_TEST(is_char_device("/dev/null"));
  BOOST_TEST(is_char_device("/dev/full"));
  BOOST_TEST(is_named_pipe(d / "fifo"));
  BOOST_TEST(fs::is_symlink(d / "null_link"));
  if (have_node) BOOST_TEST(is_char_device(d / "node"));

  // A link to a file: the file is replaced, the link stays.
  put(d / "real.csv", "old\n");
  fs::create_symlink(d / "real.csv", d / "link.csv");
  const CliRun ok = run("rollout --env pendulum --quiet --actions " + kPendulumActions + " --out " +
                        q(d / "link.csv"));
  BOOST_TEST_REQUIRE(ok.code == 0, ok.err);
  BOOST_TEST(fs::is_symlink(d / "link.csv"));
  BOOST_TEST(read_text_file((d / "real.csv").string()).rfind("step,theta", 0) == 0u);
}

// Class 2: with two outputs, one unusable, the other's earlier file survives
// — whether found up front (a read-only directory) or at the commit (a full
// disk, a file-size limit).
BOOST_AUTO_TEST_CASE(class2_a_failed_output_destroys_no_earlier_result) {
  const fs::path d = scratch("class2");
  const std::string earlier = "earlier result\n";
  put(d / "prev.csv", earlier);
  fs::create_directories(d / "ro");
  put(d / "ro" / "x.json", "{\"earlier\": true}\n");
  const bool read_only = make_read_only(d / "ro");
  if (read_only) {
    expect_all_refused({
        {"mpc --steps 20 --quiet --csv " + q(d / "prev.csv") + " --json " + q(d / "ro" / "x.json"),
         {"--json", "not writable"}},
        {"dyna --seeds 1 --episodes 3 --quiet --csv " + q(d / "prev.csv") + " --json " +
             q(d / "ro" / "x.json"),
         {"--json", "not writable"}},
    });
    make_writable(d / "ro");
  } else {
    BOOST_TEST_MESSAGE("cannot make a read-only directory here: skipped");
  }
  BOOST_TEST(read_text_file((d / "prev.csv").string()) == earlier);
  BOOST_TEST(read_text_file((d / "ro" / "x.json").string()) == "{\"earlier\": true}\n");

  // A failure while writing: files limited to 1 KiB (SIGXFSZ ignored, so the
  // write fails with EFBIG): the 20-step CSV cannot be written, so neither
  // output is replaced.
  put(d / "prev.json", "{}\n");
  const std::string both = "--csv " + q(d / "prev.csv") + " --json " + q(d / "prev.json");
  const CliRun big = run_in_shell("trap \"\" XFSZ; ulimit -f 1", "mpc --steps 20 --quiet " + both);
  expect_refused(big, "ulimit -f 1: mpc " + both,
                 {"--csv", "File too large", "no output was replaced"});
  const CliRun dyna =
      run_in_shell("trap \"\" XFSZ; ulimit -f 1", "dyna --seeds 2 --episodes 20 --quiet " + both);
  expect_refused(dyna, "ulimit -f 1: dyna " + both, {"File too large", "no output was replaced"});
  BOOST_TEST(read_text_file((d / "prev.csv").string()) == earlier);
  BOOST_TEST(read_text_file((d / "prev.json").string()) == "{}\n");
  int files = 0;  // no temporary left behind
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file();
  BOOST_TEST(files == 2);
}

// Class 4: two outputs on one file (directly, through a link, or both on
// stdout) are refused and the file survives.
BOOST_AUTO_TEST_CASE(class4_two_outputs_on_one_path) {
  const fs::path d = scratch("class4");
  put(d / "x", "keep\n");
  fs::create_symlink(d / "x", d / "x_link");
  expect_all_refused({
      {"mpc --steps 2 --quiet --csv " + q(d / "x") + " --json " + q(d / "x"),
       {"--json and --csv both write", "x"}},
      {"dyna --seeds 1 --episodes 2 --quiet --csv " + q(d / "x_link") + " --json " + q(d / "x"),
       {"--json and --csv both write"}},
      {"dyna --seeds 1 --episodes 2 --quiet --csv - --json -", {"standard output"}},
      {"mpc --steps 2 --quiet --csv - --json -", {"standard output"}},
  });
  BOOST_TEST(read_text_file((d / "x").string()) == "keep\n");
}

// Class 6: every unusable output is found before the work: these runs would
// take many minutes, so a refusal within seconds proves it came first.
BOOST_AUTO_TEST_CASE(class6_outputs_are_checked_before_any_work) {
  const fs::path d = scratch("class6");
  fs::create_directories(d / "dir");
  put(d / "file", "x\n");
  const std::string long_fit = "value-fit --grid 100x100 --horizon 100 ";  // ~20 min of solves
  const auto start = std::chrono::steady_clock::now();
  expect_all_refused({
      {long_fit + "--out " + q(d / "dir"), {"--out", "is a directory"}},
      {long_fit + "--out " + q(d / "new") + "/", {"--out", "ends in '/'"}},
      {long_fit + "--out ''", {"--out", "empty"}},
      {long_fit + "--out " + q(d / "file" / "v.txt"), {"--out", "is a file, not a directory"}},
      {"mpc --steps 100000 --horizon 200 --quiet --json " + q(d / "dir"),
       {"--json", "is a directory"}},
      {"dyna --seeds 100 --episodes 10000 --quiet --csv " + q(d / "dir"),
       {"--csv", "is a directory"}},
      {"search --episodes 100 --simulations 10000 --quiet --json " + q(d / "dir"),
       {"--json", "is a directory"}},
      // A fit with fewer samples than weights is refused before its solves too.
      {"value-fit --grid 2x1 --horizon 100 --out " + q(d / "v.txt"),
       {"22 cost-to-go samples", "63 weights"}},
  });
  BOOST_TEST(seconds_of(start) < 20.0);
  BOOST_TEST(!fs::exists(d / "v.txt"));
}

// Class 7: overflowing numbers are errors naming the step, never an
// unchanged state or an inf written with exit 0.
BOOST_AUTO_TEST_CASE(class7_overflow_is_an_error_not_a_silent_number) {
  const fs::path d = scratch("class7");
  put(d / "huge.csv", "action\n1e300\n");
  put(d / "later.csv", "action\n0.5\n1e300\n");
  put(d / "big.csv", "action\n1e160\n");
  put(d / "prev.csv", "earlier\n");
  const std::string out = " --out " + q(d / "prev.csv");
  expect_all_refused({
      {"rollout --env pendulum-ode --actions " + q(d / "huge.csv") + out,
       {"pendulum-ode", "action 1 = 1", "e+300", "stopped at t = 0"}},
      {"rollout --env pendulum-ode-gym --actions " + q(d / "huge.csv") + out,
       {"pendulum-ode-gym", "action 1"}},
      {"rollout --env pendulum-ode --actions " + q(d / "later.csv") + out,
       {"action 2 = 1", "e+300", "not finite"}},
      {"rollout --env pendulum-ode --actions " + q(d / "big.csv") + out,
       {"action 1 = 1e+160", "energy inf", "not finite"}},
      {"rollout --env pendulum-ode --init 1e300,1e300 --actions " + q(d / "big.csv") + out,
       {"start state", "not finite"}},
  });
  BOOST_TEST(read_text_file((d / "prev.csv").string()) == "earlier\n");
  // A large but representable torque is used as given.
  put(d / "ok.csv", "action\n1e100\n");
  const CliRun ok = run("rollout --env pendulum-ode --quiet --actions " + q(d / "ok.csv"));
  BOOST_TEST(ok.code == 0, ok.err);
  BOOST_TEST(ok.out.find("e+95") != std::string::npos, ok.out);
}

// Class 8: invalid values are refused, never replaced by a default, wrapped
// or read as hex; what is reported is what was used.
BOOST_AUTO_TEST_CASE(class8_invalid_values_are_refused_not_replaced) {
  const fs::path d = scratch("class8");
  put(d / "dup.csv", "action,action\n1,2\n");
  const std::string roll = "rollout --env pendulum --actions " + kPendulumActions;
  expect_all_refused({
      {"mpc --eps nan", {"--eps", "'nan'"}},
      {"mpc --eps -1", {"--eps", "-1", "out of range"}},
      {"mpc --seed -1", {"--seed", "-1", "out of range"}},
      {"mpc --horizon 0x10", {"--horizon", "'0x10'"}},
      {"mpc --iterations 0", {"--iterations", "0", "out of range"}},
      {"mpc --init nan,0", {"--init", "'nan'"}},
      {"mpc --init 1,2,3", {"--init", "'1,2,3'", "3 entries"}},
      {roll + " --seed -1", {"--seed", "-1"}},
      {roll + " --param g=1,g=2", {"--param", "'g' is given twice", "g=1", "g=2"}},
      {roll + " --param g=1 --param g=2", {"--param", "'g' is given twice"}},
      {"rollout --env pendulum-ode --dt nan --actions " + kPendulumActions, {"--dt", "'nan'"}},
      {roll + " --time-limit 0x10", {"--time-limit", "'0x10'"}},
      {"rollout --env pendulum --actions " + q(d / "dup.csv"),
       {"--actions", "dup.csv", "column 'action' appears twice"}},
      {"search --simulations 0", {"--simulations", "0", "out of range"}},
      {"search --seed -1", {"--seed", "-1"}},
      {"search --discount 1.5", {"--discount", "1.5"}},
      {"search --exploration nan --algorithm uct", {"--exploration", "'nan'"}},
      {"value-fit --folds 1 --out " + q(d / "v.txt"), {"--folds", "1"}},
      {"value-fit --grid 0x10 --out " + q(d / "v.txt"), {"--grid", "0"}},
      {"value-fit --grid 16x0x9 --out " + q(d / "v.txt"), {"--grid", "'0x9'"}},
      {"dyna --seed -1", {"--seed", "-1"}},
      {"dyna --epsilon nan", {"--epsilon", "'nan'"}},
      {"dyna --alpha 0", {"--alpha", "0"}},
      {"dyna --time-limit 0x10", {"--time-limit", "'0x10'"}},
      {"dyna --planning -1", {"--planning", "-1"}},
      // An empty value is not the default either.
      {"mpc --terminal-value ''", {"--terminal-value", "empty"}},
      {"mpc --json ''", {"--json", "empty"}},
      {"dyna --maze ''", {"--maze", "empty"}},
      {"rollout --env frozenlake --map '' --actions " + kLakeActions, {"--map", "empty"}},
      {"search --value '' --env pendulum", {"--value", "empty"}},
  });
  BOOST_TEST(!fs::exists(d / "v.txt"));
  // The values used are the ones reported; an unset one is null (the
  // solver's own default), never a made-up number.
  const CliRun m = run("mpc --steps 2 --quiet --eps 0.01 --seed 7 --json " + q(d / "m.json"));
  BOOST_TEST_REQUIRE(m.code == 0, m.err);
  const auto j = nlohmann::json::parse(read_text_file((d / "m.json").string()));
  BOOST_TEST(j["eps"].get<double>() == 0.01);
  BOOST_TEST(j["seed"].get<int>() == 7);
  BOOST_TEST(j["samples"].is_null());
  BOOST_TEST(j["lqr_iter"].is_null());
  // --folds 0 says there was no cross-validation instead of printing a 0.
  const CliRun f = run("value-fit --grid 2x1 --horizon 10 --fourier 0 --degree 0 --folds 0 --out " +
                       q(d / "v0.txt"));
  BOOST_TEST_REQUIRE(f.code == 0, f.err);
  BOOST_TEST(f.out.find("no cross-validation") != std::string::npos, f.out);
  BOOST_TEST(f.out.find("0-fold") == std::string::npos, f.out);
}

// Class 9: every size has an upper bound or a pre-flight estimate, refused
// at once and naming the flags (a huge input too: refused by its size or
// its rows, the column streamed, never read whole).
BOOST_AUTO_TEST_CASE(class9_sizes_are_bounded_before_the_work) {
  const fs::path d = scratch("class9");
  {
    std::ofstream rows(d / "rows.csv");  // one row more than the limit
    rows << "action\n";
    std::string lines;
    for (int i = 0; i < 100000; ++i) lines += "0\n";
    for (int i = 0; i < 10; ++i) rows << lines;
    rows << "0\n";
  }
  put(d / "sparse.csv", "action\n");
  fs::resize_file(d / "sparse.csv", std::uintmax_t{600} << 20);  // 600 MB, no disk used
  {
    std::ofstream map(d / "map1000.txt");
    map << 'S' << std::string(999, 'F') << '\n';
    for (int r = 1; r < 1000; ++r) map << std::string(999, 'F') << (r == 999 ? 'G' : 'F') << '\n';
  }
  const auto start = std::chrono::steady_clock::now();
  expect_all_refused({
      {"mpc --samples 100000000 --solver cem", {"--samples", "100000000", "[1, 1000000]"}},
      {"mpc --solver cem --samples 1000000 --horizon 1000",
       {"--samples 1000000 x --horizon 1000", "GiB", "--max-memory"}},
      {"mpc --batch 100000000", {"--batch", "100000000"}},
      {"mpc --horizon 100000000", {"--horizon", "100000000"}},
      {"mpc --batch 100000 --steps 1000000", {"--batch 100000 x --steps 1000000", "GiB"}},
      {"mpc --max-memory 0.001 --steps 100000", {"--max-memory", "0.001 GiB"}},
      {"search --simulations 100000000", {"--simulations", "100000000"}},
      {"search --simulations 1000000", {"--simulations 1000000", "simulator steps"}},
      {"dyna --seeds 1000000000", {"--seeds", "1000000000"}},
      {"dyna --episodes 1000000000", {"--episodes", "1000000000"}},
      {"dyna --seeds 1000 --episodes 10000", {"--seeds 1000 x --episodes 10000"}},
      {"dyna --maze dyna-maze-k999", {"dyna-maze-k999", "k = 999", "28"}},
      {"value-fit --grid 1000000x1000000 --out " + q(d / "v.txt"), {"--grid", "1000000"}},
      {"value-fit --grid 1000x1000 --out " + q(d / "v.txt"), {"--grid", "1000000 start states"}},
      {"value-fit --grid 100x100 --horizon 1000 --out " + q(d / "v.txt"),
       {"--grid 100x100", "--horizon 1000"}},
      {"value-fit --basis bspline --theta-cells 512 --speed-cells 512 --grid 100x100 "
       "--tail-stride 1 --out " +
           q(d / "v.txt"),
       {"263680 weights", "GiB", "--max-memory"}},
      {"rollout --env frozenlake --map " + q(d / "map1000.txt") + " --actions " + kLakeActions,
       {"map1000.txt", "more than 256 rows"}},
      {"dyna --map " + q(d / "map1000.txt"), {"map1000.txt", "256"}},
      {"rollout --env pendulum --actions " + q(d / "rows.csv"),
       {"--actions", "rows.csv", "1000001 steps", "1000000"}},
      {"rollout --env pendulum --actions " + q(d / "sparse.csv"),
       {"--actions", "sparse.csv", "629145600 bytes", "512 MiB"}},
  });
  BOOST_TEST(seconds_of(start) < 20.0);
  BOOST_TEST(!fs::exists(d / "v.txt"));
}

// Class 10: what used to end in "internal error" (exit 3) is a result or a
// clear error.
BOOST_AUTO_TEST_CASE(class10_no_internal_errors) {
  const fs::path d = scratch("class10");
  // A non-UTF-8 output path: written, its JSON valid (U+FFFD for the byte).
  const fs::path odd = d / "\xff.json";
  for (const std::string& args : {"mpc --steps 2 --quiet --json " + q(odd),
                                  "dyna --seeds 1 --episodes 2 --quiet --json " + q(odd),
                                  "search --episodes 1 --max-steps 3 --quiet --json " + q(odd)}) {
    fs::remove(odd);
    const CliRun r = run(args);
    BOOST_TEST(r.code == 0, args << ": " << r.err);
    BOOST_TEST_REQUIRE(fs::exists(odd), args);
    BOOST_TEST(nlohmann::json::parse(read_text_file(odd.string())).is_object(), args);
  }
  // A value file whose weight is not a number but whose checksum is right.
  const CliRun fit =
      run("value-fit --grid 4x3 --horizon 20 --tail-stride 0 --fourier 1 --degree 1 "
          "--folds 0 --quiet --out " +
          q(d / "v.txt"));
  BOOST_TEST_REQUIRE(fit.code == 0, fit.err);
  std::string text = read_text_file((d / "v.txt").string());
  const auto at = text.find('\n', text.find("weights")) + 1;
  text.replace(at, text.find('\n', at) - at, "abc");
  std::string body = text.substr(0, text.rfind("checksum "));
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a, the file's checksum
  for (const unsigned char c : body) h = (h ^ c) * 0x100000001b3ULL;
  put(d / "bad_weight.txt", body + "checksum " + std::to_string(h) + "\n");
  expect_all_refused({
      {"mpc --steps 2 --terminal-value " + q(d / "bad_weight.txt"),
       {"bad_weight.txt", "weight 1 'abc' is not a finite number"}},
      {"search --env pendulum --episodes 1 --max-steps 2 --value " + q(d / "bad_weight.txt"),
       {"bad_weight.txt", "weight 1 'abc'"}},
      {"rollout --env pendulum --actions /dev/zero", {"--actions", "/dev/zero", "NUL byte"}},
      {"rollout --env frozenlake --actions " + kLakeActions + " --uniforms /dev/zero",
       {"--uniforms", "/dev/zero", "NUL byte"}},
      {"search --env pendulum --value /dev/zero", {"/dev/zero", "64 MiB"}},
      {"mpc --steps 2 --terminal-value /dev/zero", {"/dev/zero", "64 MiB"}},
  });
}

// Class 12: messages that say what is wrong: a directory is a directory, a
// read-only parent is not "missing", a full disk says so.
BOOST_AUTO_TEST_CASE(class12_messages_say_what_is_wrong) {
  const fs::path d = scratch("class12");
  fs::create_directories(d / "dir");
  expect_all_refused({
      {"rollout --env pendulum --actions " + q(d / "dir"), {"--actions", "dir", "is a directory"}},
      {"mpc --steps 2 --terminal-value " + q(d / "dir"), {"dir", "is a directory"}},
      {"dyna --map " + q(d / "dir"), {"dir", "is a directory"}},
      {"search --env frozenlake --map " + q(d / "dir"), {"dir", "is a directory"}},
      {"mpc --init nan,0", {"--init", "'nan'", "not a finite number"}},
  });
  const CliRun dir_actions = run("rollout --env pendulum --actions " + q(d / "dir"));
  BOOST_TEST(dir_actions.err.find("empty file") == std::string::npos, dir_actions.err);
  fs::create_directories(d / "ro");
  if (make_read_only(d / "ro")) {
    const CliRun r = run("value-fit --grid 2x1 --horizon 10 --out " + q(d / "ro" / "v.txt"));
    expect_refused(r, "value-fit into a read-only directory", {"--out", "not writable"});
    BOOST_TEST(r.err.find("does not exist") == std::string::npos, r.err);
    make_writable(d / "ro");
  }
  // A full disk: the reason, and the earlier file intact.
  FullFileSystem full(d / "full");
  if (full.mounted()) {
    full.fill_after("prev.csv", "earlier\n");
    const CliRun r = run("rollout --env pendulum --quiet --actions " + kPendulumActions +
                         " --out " + q(d / "full" / "prev.csv"));
    expect_refused(r, "rollout onto a full disk", {"--out", "No space left on device"});
    BOOST_TEST(read_text_file((d / "full" / "prev.csv").string()) == "earlier\n");
  } else {
    BOOST_TEST_MESSAGE(
        "cannot mount a small tmpfs here: the full-disk case is skipped "
        "(class 2 covers a failing write through a file-size limit)");
  }
}

// Found beyond the classes: binary input and endless lines are
// refused at once, and a CSV with a missing column is refused at its header
// before the rest is read.
BOOST_AUTO_TEST_CASE(beyond_binary_and_endless_input) {
  const fs::path d = scratch("beyond");
  put(d / "bin.csv", std::string("action\n0\n\0\0\0\n", 12));
  put(d / "long.csv", "action\n" + std::string(2 << 20, '1') + "\n");
  {
    std::ofstream nocol(d / "nocol.csv");
    nocol << "torque\n";
    for (int i = 0; i < 200000; ++i) nocol << "0.5\n";
    nocol << "garbage,that,would,fail\n";
  }
  expect_all_refused({
      {"rollout --env pendulum --actions " + q(d / "bin.csv"), {"bin.csv line 3", "NUL byte"}},
      {"rollout --env pendulum --actions " + q(d / "long.csv"),
       {"long.csv line 2", "longer than 1 MiB"}},
      {"rollout --env pendulum --actions " + q(d / "nocol.csv"),
       {"nocol.csv", "no column 'action'", "columns: torque"}},
  });
}

BOOST_AUTO_TEST_SUITE_END()
