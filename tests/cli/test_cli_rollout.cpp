// `lookahead rollout` reproduces every reference trajectory from the command
// line, and reports bad input as one line with exit code 2 and no output file.
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <lookahead/dynamics/csv.hpp>

#include "../test_support.hpp"
#include "cli_test_support.hpp"

namespace bdata = boost::unit_test::data;
namespace fs = std::filesystem;
using namespace lookahead;

namespace {

using Run = test::CliRun;
using test::quote;
using test::run_cli;
fs::path tmp_dir() {
  return test::cli_tmp_dir();
}

std::string ref(const std::string& file) {
  return quote(test::reference_path(file));
}

std::string init_of(const CsvTable& t, std::size_t first, std::size_t count) {
  std::string s;
  for (std::size_t i = 0; i < count; ++i) s += (i ? "," : "") + format_number(t.rows[0][first + i]);
  return s;
}

// Expects the CLI's CSV on stdout to be byte-identical to the reference file.
void expect_identical(const std::string& file, const std::string& args) {
  const Run r = run_cli(args + " --quiet", file);
  BOOST_TEST_REQUIRE(r.code == 0, file << ": " << r.err);
  BOOST_TEST(r.out == read_text_file(test::reference_path(file)), file << " differs");
}

const char* const kTrajectories[] = {
    "pendulum_a_sin_from_pi.csv",
    "pendulum_a_sin_from_pi_float32action.csv",
    "pendulum_b_seed0_uniform.csv",
    "pendulum_c_clip_torque.csv",
    "pendulum_d_speed_clip.csv",
    "pendulum_d2_start_above_max_speed.csv",
    "pendulum_e_reset_options_seed123.csv",
    "cartpole_1_all_right.csv",
    "cartpole_2_alternate.csv",
    "cartpole_3_x_limit.csv",
    "cartpole_4_truncation_500.csv",
    "cartpole_5_start_outside_threshold.csv",
    "frozenlake_traj_4x4_nonslippery_to_goal.csv",
    "frozenlake_traj_4x4_nonslippery_truncation.csv",
    "frozenlake_traj_4x4_slippery_seed0_left.csv",
    "frozenlake_traj_4x4_slippery_seed1_goal.csv",
    "frozenlake_traj_4x4_slippery_seed2_truncation.csv",
};

const char* const kOdeFiles[] = {"ode_pendulum_th0p1_b0_u0.csv",
                                 "ode_pendulum_th0p1_b0_u0p5.csv",
                                 "ode_pendulum_th0p1_b0p1_u0.csv",
                                 "ode_pendulum_th0p1_b0p1_u0p5.csv",
                                 "ode_pendulum_th1_b0_u0.csv",
                                 "ode_pendulum_th1_b0_u0p5.csv",
                                 "ode_pendulum_th1_b0p1_u0.csv",
                                 "ode_pendulum_th1_b0p1_u0p5.csv",
                                 "ode_gympendulum_th_pi_minus_0p1_u0.csv"};

// The text after `key` up to the next '_' or '.', e.g. after("..._b0p1_u0p5.csv", "_b") = "0p1".
std::string after(const std::string& s, const std::string& key) {
  const auto at = s.find(key);
  BOOST_REQUIRE_MESSAGE(at != std::string::npos, key << " not in " << s);
  const auto from = at + key.size();
  return s.substr(from, s.find_first_of("_.", from) - from);
}

double tag_value(const std::string& s) {
  std::string t = s;
  for (auto& c : t)
    if (c == 'p') c = '.';
  return std::stod(t);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(cli_rollout)

// The reference file itself is the --actions (and --uniforms) input: its row 0
// is skipped, and the output must equal the file byte for byte.
BOOST_DATA_TEST_CASE(reproduces_reference_trajectory, bdata::make(kTrajectories), file_c) {
  const std::string file = file_c;
  const CsvTable t = test::reference_table(file);
  if (file.rfind("pendulum", 0) == 0) {
    expect_identical(
        file, "rollout --env pendulum --init " + init_of(t, 1, 2) + " --actions " + ref(file));
  } else if (file.rfind("cartpole", 0) == 0) {
    expect_identical(
        file, "rollout --env cartpole --init " + init_of(t, 1, 4) + " --actions " + ref(file));
  } else {
    const bool slippery = file.find("_slippery") != std::string::npos;
    const std::string seed =
        file.find("seed") == std::string::npos ? std::string("0") : after(file, "seed");
    expect_identical(file, "rollout --env frozenlake --map 4x4" +
                               std::string(slippery ? " --slippery" : "") + " --seed " + seed +
                               " --actions " + ref(file) + " --uniforms " + ref(file));
  }
}

// The ODE files have no action column: the test writes the constant torque as
// an actions file. CVODE (rtol = atol = 1e-12) must stay within 1e-8 of DOP853.
BOOST_DATA_TEST_CASE(reproduces_ode_reference, bdata::make(kOdeFiles), file_c) {
  const std::string file = file_c;
  const CsvTable t = test::reference_table(file);
  const bool gym = file.find("gympendulum") != std::string::npos;
  double u = 0.0, b = 0.0;
  if (!gym) {
    b = tag_value(after(file, "_b"));
    u = tag_value(after(file, "_u"));
  }
  CsvTable actions;
  actions.header = {"action"};
  for (std::size_t i = 1; i < t.rows.size(); ++i) actions.rows.push_back({u});
  const fs::path actions_path = tmp_dir() / (file + ".actions.csv");
  write_file_atomic(actions_path.string(), to_csv(actions));
  const std::string args =
      std::string("rollout --env ") +
      (gym ? "pendulum-ode-gym" : "pendulum-ode --param b=" + format_number(b)) +
      " --dt 0.01 --init " + init_of(t, 1, 2) + " --actions " + quote(actions_path.string()) +
      " --quiet";
  const Run r = run_cli(args, file);
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const CsvTable got = parse_csv(r.out, "stdout");
  BOOST_TEST(got.header == t.header, boost::test_tools::per_element());
  BOOST_REQUIRE_EQUAL(got.rows.size(), t.rows.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    BOOST_TEST(got.rows[i][0] == t.rows[i][0]);  // t_i = i / 100 exactly
    for (int c = 1; c < 4; ++c) worst = std::max(worst, std::abs(got.rows[i][c] - t.rows[i][c]));
  }
  BOOST_TEST_MESSAGE(file << ": largest deviation from DOP853 " << worst);
  BOOST_TEST(worst <= 1e-8);
}

BOOST_AUTO_TEST_CASE(writes_output_atomically_and_prints_summary) {
  const fs::path out = tmp_dir() / "summary_case" / "traj.csv";
  fs::remove_all(out.parent_path());
  const Run r = run_cli("rollout --env pendulum --init 3.141592653589793,0 --actions " +
                            ref("pendulum_a_sin_from_pi.csv") + " --out " + quote(out.string()),
                        "summary");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(read_text_file(out.string()) ==
             read_text_file(test::reference_path("pendulum_a_sin_from_pi.csv")));
  BOOST_TEST(r.out.find("200 steps, truncated") != std::string::npos, r.out);
  BOOST_TEST(r.out.find("total reward") != std::string::npos, r.out);
}

BOOST_AUTO_TEST_CASE(bad_input_exits_2_with_one_line_and_keeps_old_output) {
  const fs::path dir = tmp_dir() / "bad_input";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "keep.csv";
  write_file_atomic(out.string(), "earlier result\n");
  write_file_atomic((dir / "bad.csv").string(), "action\n0.5\nabc\n");
  write_file_atomic((dir / "noaction.csv").string(), "torque\n0.5\n");
  const std::string o = " --out " + quote(out.string());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"rollout --env acrobot --actions " + ref("pendulum_c_clip_torque.csv"), "acrobot"},
      {"rollout --env pendulum --actions " + quote((dir / "bad.csv").string()) + o,
       "line 3, column 'action': 'abc' is not a number"},
      {"rollout --env pendulum --actions " + quote((dir / "noaction.csv").string()) + o,
       "no column 'action'"},
      {"rollout --env pendulum --actions /nonexistent.csv" + o, "/nonexistent.csv"},
      {"rollout --env pendulum --init 1,2,3 --actions " + ref("pendulum_c_clip_torque.csv") + o,
       "3 entries, expected 2"},
      {"rollout --env pendulum --init 1,x --actions " + ref("pendulum_c_clip_torque.csv") + o,
       "'x' is not a number"},
      {"rollout --env pendulum --param gravity=9 --actions " + ref("pendulum_c_clip_torque.csv") +
           o,
       "unknown parameter 'gravity'"},
      {"rollout --env frozenlake --map /nonexistent.txt --actions " +
           ref("frozenlake_traj_4x4_nonslippery_to_goal.csv") + o,
       "/nonexistent.txt"},
      {"rollout --env cartpole --dt 0.1 --actions " + ref("cartpole_1_all_right.csv") + o,
       "--dt applies to"},
      {"rollout --env pendulum-ode --dt -1 --actions " + ref("pendulum_c_clip_torque.csv") + o,
       "dt"},
      {"rollout --env pendulum --time-limit 0.5 --actions " + ref("pendulum_c_clip_torque.csv") + o,
       "--time-limit"},
      {"rollout --env cartpole --actions " + ref("pendulum_c_clip_torque.csv") + o,
       "not an integer"},
      {"rollout --env pendulum --bogus 1 --actions " + ref("pendulum_c_clip_torque.csv"), "bogus"},
  };
  int i = 0;
  for (const auto& [args, expected] : cases) {
    const Run r = run_cli(args, "bad" + std::to_string(i++));
    BOOST_TEST_CONTEXT(args) {
      BOOST_TEST(r.code == 2);
      BOOST_TEST(r.err.find(expected) != std::string::npos, r.err);
      BOOST_TEST(std::count(r.err.begin(), r.err.end(), '\n') == 1, r.err);
      BOOST_TEST(r.err.rfind("lookahead: error: ", 0) == 0u, r.err);
    }
  }
  BOOST_TEST(read_text_file(out.string()) == "earlier result\n");
  BOOST_TEST(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 3);
}

BOOST_AUTO_TEST_CASE(version_and_help) {
  const Run v = run_cli("--version", "version");
  BOOST_TEST(v.code == 0);
  BOOST_TEST(v.out.rfind("lookahead ", 0) == 0u, v.out);
  BOOST_TEST(v.out.find(" build)") != std::string::npos, v.out);  // e.g. "(portable build)"
  const Run h = run_cli("rollout --help", "help");
  BOOST_TEST(h.code == 0);
  for (const char* flag : {"--env", "--map", "--slippery", "--init", "--seed", "--actions",
                           "--uniforms", "--out", "--param", "--dt", "--time-limit"})
    BOOST_TEST(h.out.find(flag) != std::string::npos, flag);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(cli_mpc)

BOOST_AUTO_TEST_CASE(homework_mpc_writes_trajectory_and_summary) {
  const fs::path dir = tmp_dir() / "mpc";
  fs::remove_all(dir);
  const std::string csv = (dir / "traj.csv").string(), json = (dir / "summary.json").string();
  const Run r = run_cli(
      "mpc --solver ilqr --horizon 10 --lqr-iter 10 --out " + quote(csv) + " --json " + quote(json),
      "mpc_ok");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  const CsvTable t = read_csv(csv);
  BOOST_TEST(t.rows.size() == 201u);
  double total = 0.0;
  for (std::size_t k = 1; k < t.rows.size(); ++k) total += t.rows[k][t.column("reward")];
  BOOST_TEST(std::abs(total - (-412.30)) < 0.01);  // mpc.pytorch's score in this setting
  const std::string summary = read_text_file(json);
  // The keys the MPC issue documents for the JSON summary.
  for (const char* key :
       {"\"solver\"", "\"horizon\"", "\"lqr_iter\"", "\"steps\"", "\"total_reward\"",
        "\"step_time_us_median\"", "\"step_time_us_p90\"", "\"swing_up_step\"",
        "\"held_upright\": true", "\"final_angle\"", "\"solver_failures\"", "\"batch\"",
        "\"problems_per_second\"", "\"command\""})
    BOOST_TEST(summary.find(key) != std::string::npos, key);
  BOOST_TEST(r.out.find("total reward -412.3") != std::string::npos, r.out);
}

BOOST_AUTO_TEST_CASE(mpc_bad_input_exits_2) {
  for (const auto& [args, expected] : std::vector<std::pair<std::string, std::string>>{
           {"mpc --solver magic", "magic"},
           {"mpc --horizon 0", "--horizon"},
           {"mpc --init 1,2,3", "3 entries"},
           {"mpc --solver nlopt:LN_MAGIC", "LN_MAGIC"},
           {"mpc --model learned-by-magic", "--model"},
           {"mpc --batch 0", "--batch"},
           {"mpc --solver cem --samples -5", "samples"}}) {
    const Run r = run_cli(args, "mpc_bad");
    BOOST_TEST_CONTEXT(args) {
      BOOST_TEST(r.code == 2);
      BOOST_TEST(r.err.find(expected) != std::string::npos, r.err);
      BOOST_TEST(std::count(r.err.begin(), r.err.end(), '\n') == 1, r.err);
    }
  }
}

BOOST_AUTO_TEST_CASE(value_fit_then_mpc_with_the_terminal_value) {
  const fs::path dir = tmp_dir() / "value";
  fs::remove_all(dir);
  const std::string file = (dir / "v.txt").string();
  const Run fit = run_cli(
      "value-fit --grid 4x3 --horizon 40 --fourier 2 --degree 2 --out " + quote(file), "value_fit");
  BOOST_TEST_REQUIRE(fit.code == 0, fit.err);
  BOOST_TEST(fit.out.find("fold CV") != std::string::npos, fit.out);
  const Run mpc =
      run_cli("mpc --terminal-value " + quote(file) + " --steps 20 --quiet", "value_mpc");
  BOOST_TEST(mpc.code == 0, mpc.err);
  // A damaged file, and one fitted for other dynamics, are errors naming the file.
  std::string text = read_text_file(file);
  text[text.find("weights") + 12] ^= 1;
  write_file_atomic((dir / "damaged.txt").string(), text);
  const Run damaged =
      run_cli("mpc --terminal-value " + quote((dir / "damaged.txt").string()), "value_damaged");
  BOOST_TEST(damaged.code == 2);
  BOOST_TEST(damaged.err.find("damaged.txt") != std::string::npos, damaged.err);
  std::string other = read_text_file(file);
  const auto tag = other.find("Pendulum-v1");
  other.replace(tag, 11, "CartPole-v1");
  // Re-checksum is not possible from here, so the mismatch shows as damage
  // first; either way the run must refuse the file.
  write_file_atomic((dir / "other.txt").string(), other);
  const Run foreign =
      run_cli("mpc --terminal-value " + quote((dir / "other.txt").string()), "value_foreign");
  BOOST_TEST(foreign.code == 2);
  BOOST_TEST(run_cli("value-fit --grid 4 --out " + quote(file), "value_badgrid").code == 2);
}

BOOST_AUTO_TEST_CASE(value_fit_from_the_grid_dp_and_a_foreign_basis_version) {
  const fs::path dir = tmp_dir() / "value_dp";
  fs::remove_all(dir);
  const std::string file = (dir / "v.txt").string();
  const Run fit = run_cli(
      "value-fit --targets dp --dp-grid 64x41 --theta-cells 16 --speed-cells "
      "12 --folds 0 --out " +
          quote(file),
      "value_fit_dp");
  BOOST_TEST_REQUIRE(fit.code == 0, fit.err);
  BOOST_TEST(fit.out.find("64x41 DP nodes") != std::string::npos, fit.out);
  BOOST_TEST(fit.out.find("16 angle x 12 speed cells") != std::string::npos, fit.out);
  const Run mpc =
      run_cli("mpc --terminal-value " + quote(file) + " --steps 20 --quiet", "value_dp_mpc");
  BOOST_TEST(mpc.code == 0, mpc.err);
  // The same file claiming another basis version, under a valid checksum.
  std::string body = read_text_file(file);
  body = body.substr(0, body.rfind("checksum "));
  body.replace(body.find("basis-version 1"), 15, "basis-version 7");
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : body) h = (h ^ c) * 0x100000001b3ULL;
  const std::string other = (dir / "other-basis.txt").string();
  write_file_atomic(other, body + "checksum " + std::to_string(h) + "\n");
  const Run refused = run_cli("mpc --terminal-value " + quote(other), "value_dp_basis");
  BOOST_TEST(refused.code == 2);
  BOOST_TEST(refused.err.find("other-basis.txt") != std::string::npos, refused.err);
  BOOST_TEST(
      refused.err.find("basis version 7, this build evaluates version 1") != std::string::npos,
      refused.err);
  // Options of the other target source are refused, not ignored.
  BOOST_TEST(run_cli("value-fit --expectile 0.2 --out " + quote(file), "value_exp").code == 2);
  BOOST_TEST(
      run_cli("value-fit --targets dp --basis fourier-legendre --out " + quote(file), "value_dp_fl")
          .code == 2);
  BOOST_TEST(
      run_cli("value-fit --targets dp --dp-grid 4x41 --out " + quote(file), "value_dp_g").code ==
      2);
}

BOOST_AUTO_TEST_CASE(value_fit_grid_is_the_dp_nodes) {
  const fs::path dir = tmp_dir() / "value_grid";
  fs::remove_all(dir);
  const std::string file = (dir / "g.txt").string();
  const Run fit = run_cli(
      "value-fit --targets dp --basis grid --dp-grid 64x41 --dp-tolerance "
      "1e-3 --folds 0 --out " +
          quote(file),
      "value_fit_grid");
  BOOST_TEST_REQUIRE(fit.code == 0, fit.err);
  BOOST_TEST(fit.out.find("grid of the DP's nodes, 64 x 41") != std::string::npos, fit.out);
  BOOST_TEST(read_text_file(file).find("\nbasis grid 64 40 8\n") != std::string::npos);
  const Run mpc =
      run_cli("mpc --terminal-value " + quote(file) + " --steps 20 --quiet", "value_grid_mpc");
  BOOST_TEST(mpc.code == 0, mpc.err);
  // What a grid does not have is refused, naming the flag.
  for (const std::string flag : {"--theta-cells 16", "--speed-cells 12", "--ridge 1e-3",
                                 "--expectile 0.2", "--upright-weight 5"}) {
    const Run r = run_cli(
        "value-fit --targets dp --basis grid --dp-grid 64x41 " + flag + " --out " + quote(file),
        "value_grid_flag");
    BOOST_TEST(r.code == 2, flag);
    BOOST_TEST(r.err.find(flag.substr(0, flag.find(' ')) + " does not apply") != std::string::npos,
               r.err);
  }
  // The first tick's own budget goes with the value; a solver without a cap refuses it.
  const Run cold = run_cli("mpc --terminal-value " + quote(file) +
                               " --horizon 30 --lqr-iter 3 --cold-start-iter 20 --steps 20 --quiet",
                           "value_grid_cold");
  BOOST_TEST(cold.code == 0, cold.err);
  const Run cem = run_cli("mpc --solver cem --cold-start-iter 5 --steps 5", "value_grid_cem");
  BOOST_TEST(cem.code == 2);
  BOOST_TEST(cem.err.find("--cold-start-iter 5: only with --solver ilqr") != std::string::npos,
             cem.err);
  const Run solves = run_cli("value-fit --basis grid --out " + quote(file), "value_grid_solves");
  BOOST_TEST(solves.code == 2);
  BOOST_TEST(solves.err.find("--basis grid: only with --targets dp") != std::string::npos,
             solves.err);
  const Run big = run_cli(
      "value-fit --targets dp --basis grid --dp-grid 4096x4096 --dp-torques 2 --out " + quote(file),
      "value_grid_big");
  BOOST_TEST(big.code == 2);
  BOOST_TEST(big.err.find("2100000") != std::string::npos, big.err);
}

BOOST_AUTO_TEST_SUITE_END()
