// Hostile input to the commands that run experiments and training: `muzero
// train|eval`, `experiment`, `report`, and their config files. One case per
// class of issue 16, each input asserting exit code 2, one line on stderr
// naming the flag or file and the value, never "internal error", and the
// bytes of every file that must survive. Runs are tiny (the tiny profile, a
// 200-step MuZero budget): the whole suite takes seconds.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>

#include "cli_test_support.hpp"

using namespace lookahead;
using lookahead::test::quote;
namespace fs = std::filesystem;

namespace {

const char* const kSubdir = "hostile_runs";

fs::path scratch(const std::string& name) {
  const fs::path p = test::cli_tmp_dir(kSubdir) / name;
  fs::remove_all(p);
  return p;
}

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  write_file_atomic(p.string(), text);
}

std::string bytes(const fs::path& p) {
  return read_text_file(p.string());
}

// Every regular file under `dir` with its bytes: what must survive a refusal.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && !e.is_symlink())
      out[fs::relative(e.path(), dir).string()] = bytes(e.path());
  return out;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Runs `lookahead <args>` and checks that it is refused as bad input: exit 2,
// one line "lookahead: error: ..." holding every part of `names`.
test::CliRun refused(const std::string& args, const std::string& tag,
                     const std::vector<std::string>& names) {
  const test::CliRun r = test::run_cli(args, tag, kSubdir);
  BOOST_TEST_CONTEXT(tag << ": lookahead " << args) {
    BOOST_TEST(r.code == 2, r.err);
    BOOST_TEST(r.err.rfind("lookahead: error: ", 0) == 0u, r.err);
    BOOST_TEST(std::count(r.err.begin(), r.err.end(), '\n') == 1, r.err);
    BOOST_TEST(!contains(r.err, "internal error"), r.err);
    for (const std::string& n : names) BOOST_TEST(contains(r.err, n), "'" << n << "' in " << r.err);
  }
  return r;
}

// The same, and fast: a refusal that comes before any work. The commands
// given would run for minutes if they started.
void refused_at_once(const std::string& args, const std::string& tag,
                     const std::vector<std::string>& names) {
  const auto t0 = std::chrono::steady_clock::now();
  refused(args, tag, names);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST(s < 5.0, tag << ": refused after " << s << " s, so work ran first");
}

test::CliRun ok(const std::string& args, const std::string& tag) {
  const test::CliRun r = test::run_cli(args, tag, kSubdir);
  BOOST_TEST_REQUIRE(r.code == 0, tag << ": " << r.err);
  return r;
}

std::string tiny_config() {
  const fs::path p = test::cli_tmp_dir(kSubdir) / "tiny_muzero.toml";
  if (!fs::exists(p)) put(p, lookahead::test::kTinyMuzeroConfig);
  return p.string();
}

// One trained run for the cases that evaluate or resume (trained once).
fs::path tiny_run() {
  static const fs::path dir = [] {
    const fs::path d = scratch("trained");
    ok("muzero train --config " + quote(tiny_config()) + " --out " + quote(d.string()) + " --quiet",
       "train_tiny");
    return d;
  }();
  return dir;
}

// A tiny report of one experiment at `dir`.
void tiny_report(const fs::path& dir, const std::string& tag,
                 const std::string& only = "mpc-init") {
  ok("report --profile tiny --quiet --only " + only + " --out " + quote(dir.string()), tag);
}

std::string q(const fs::path& p) {
  return quote(p.string());
}

}  // namespace

BOOST_AUTO_TEST_SUITE(hostile_runs)

// 1. Special output targets are refused, and stay what they were.
BOOST_AUTO_TEST_CASE(class1_special_targets_are_refused) {
  const fs::path d = scratch("special");
  fs::create_directories(d);
  BOOST_REQUIRE(::mkfifo((d / "fifo").c_str(), 0600) == 0);
  refused("muzero eval --checkpoint " + q(tiny_run()) + " --episodes 1 --json " + q(d / "fifo"),
          "eval_json_fifo", {"--json", "fifo", "is a FIFO"});
  refused("muzero train --config " + quote(tiny_config()) + " --out " + q(d / "run") +
              " --json /dev/null --quiet",
          "train_json_devnull", {"--json", "/dev/null", "character device"});
  refused("report --profile tiny --only mpc-init --out " + q(d / "fifo"), "report_fifo",
          {"--out", "fifo", "is a FIFO, not a directory"});
  // An experiment's figure target that is a FIFO: refused before it runs.
  fs::create_directories(d / "exp");
  BOOST_REQUIRE(::mkfifo((d / "exp" / "mpc-init.png").c_str(), 0600) == 0);
  refused("experiment mpc-init --profile tiny --quiet --out " + q(d / "exp"), "exp_fifo",
          {"--out", "mpc-init.png", "is a FIFO"});
  struct stat st {};
  BOOST_TEST((::stat((d / "fifo").c_str(), &st) == 0 && S_ISFIFO(st.st_mode)));
  BOOST_TEST((::stat((d / "exp" / "mpc-init.png").c_str(), &st) == 0 && S_ISFIFO(st.st_mode)));
  BOOST_TEST((::stat("/dev/null", &st) == 0 && S_ISCHR(st.st_mode)));
  BOOST_TEST(!fs::exists(d / "exp" / "mpc-init.csv"), "nothing ran, nothing was written");
  BOOST_TEST(!fs::exists(d / "run"));
}

// 2. A failed run destroys no earlier result: every CSV and PNG of an
// experiment commits together, so a figure that fails replaces nothing.
BOOST_AUTO_TEST_CASE(class2_a_failed_figure_replaces_nothing) {
  const fs::path d = scratch("failed_figure");
  ok("experiment dyna-maze --profile tiny --quiet --out " + q(d / "out"), "dyna_maze_first");
  const auto before = snapshot(d / "out");
  BOOST_REQUIRE(before.size() == 4u);  // two tables, two figures
  // A gnuplot that always fails, and one that draws the first figure and
  // fails on the second.
  const fs::path always = d / "always" / "gnuplot", second = d / "second" / "gnuplot";
  put(always, "#!/bin/sh\necho 'gnuplot: out of ink' >&2\nexit 1\n");
  put(second, "#!/bin/sh\nif [ -e '" + (d / "drew_one").string() +
                  "' ]; then echo 'gnuplot: out of ink' >&2; exit 1; fi\ntouch '" +
                  (d / "drew_one").string() + "'\nexec /usr/bin/gnuplot \"$@\"\n");
  fs::permissions(always, fs::perms::owner_all);
  fs::permissions(second, fs::perms::owner_all);
  const std::string path = std::getenv("PATH");
  for (const auto& [tag, bin] : {std::pair{"always", always}, std::pair{"second", second}}) {
    // The program finds gnuplot on the PATH it inherits from this process.
    ::setenv("PATH", (bin.parent_path().string() + ":" + path).c_str(), 1);
    // Other settings than the first run's: new bytes for every file.
    refused("experiment dyna-maze --profile tiny --quiet --set episodes=13 --out " + q(d / "out"),
            std::string("gnuplot_") + tag, {"gnuplot failed for", "dyna-maze", "out of ink"});
    ::setenv("PATH", path.c_str(), 1);
    BOOST_TEST((snapshot(d / "out") == before), tag << ": every earlier file is byte-identical");
  }
  BOOST_TEST(fs::exists(d / "drew_one"), "the second gnuplot drew one figure before failing");
}

// 3. `muzero train --out` writes only into its own run directories.
BOOST_AUTO_TEST_CASE(class3_train_refuses_a_directory_that_is_not_a_run) {
  const fs::path d = scratch("foreign");
  put(d / "mine" / "log.csv", "my,own\n1,2\n");
  put(d / "mine" / "config.toml", "# my settings\n");
  const auto before = snapshot(d / "mine");
  const std::string train = "muzero train --quiet --config " + quote(tiny_config()) + " --out ";
  refused(train + q(d / "mine"), "train_foreign",
          {"--out", "mine", "is not a MuZero run directory", "config.toml"});
  refused(train + q(d / "mine") + " --resume", "train_foreign_resume",
          {"--out", "is not a MuZero run directory"});
  BOOST_TEST((snapshot(d / "mine") == before));
  // A marker of something else is not a run's either.
  put(d / "other" / ".lookahead-run", "kind = \"something else\"\n");
  refused(train + q(d / "other"), "train_other_marker",
          {"--out", ".lookahead-run", "not the marker"});
  // --out onto a file is a clear error, and the file stays (class 10).
  put(d / "file", "a file\n");
  refused(train + q(d / "file"), "train_out_file", {"--out", "is a file, not a directory"});
  BOOST_TEST(bytes(d / "file") == "a file\n");
  // An empty directory is accepted and marked; the marked run resumes.
  fs::create_directories(d / "empty");
  ok(train + q(d / "empty"), "train_empty");
  BOOST_TEST(contains(bytes(d / "empty" / ".lookahead-run"), "lookahead muzero train"));
  put(d / "empty" / "notes.txt", "my notes on this run\n");
  ok(train + q(d / "empty") + " --resume", "train_resume_marked");
  BOOST_TEST(bytes(d / "empty" / "notes.txt") == "my notes on this run\n");
}

// 4. Two outputs on one file, or an output onto a run's own file or an input.
BOOST_AUTO_TEST_CASE(class4_an_output_never_replaces_a_run_file_or_an_input) {
  const fs::path run = tiny_run();
  const auto before = snapshot(run);
  refused(
      "muzero eval --checkpoint " + q(run) + " --episodes 1 --json " + q(run / "checkpoint.bin"),
      "eval_json_checkpoint", {"--json", "checkpoint.bin", "the run's"});
  // Through a link to the run directory: the same file.
  const fs::path link = scratch("run_link");
  fs::create_directory_symlink(run, link);
  refused("muzero eval --checkpoint " + q(run) + " --episodes 1 --json " + q(link / "log.csv"),
          "eval_json_log_link", {"--json", "log.csv", "the run's"});
  refused("muzero train --quiet --config " + quote(tiny_config()) + " --out " + q(run) +
              " --resume --json " + q(run / "checkpoint.bin"),
          "train_json_checkpoint", {"--json", "--out", "checkpoint.bin"});
  const fs::path d = scratch("json_is_config");
  put(d / "config.toml", lookahead::test::kTinyMuzeroConfig);
  refused("muzero train --quiet --config " + q(d / "config.toml") + " --out " + q(d / "run") +
              " --json " + q(d / "config.toml"),
          "train_json_config", {"--json", "--config"});
  BOOST_TEST(bytes(d / "config.toml") == lookahead::test::kTinyMuzeroConfig);
  BOOST_TEST((snapshot(run) == before));
}

// 5. A report directory owns what its manifest lists, nothing else.
BOOST_AUTO_TEST_CASE(class5_a_report_replaces_only_its_own_files) {
  const fs::path d = scratch("owned");
  tiny_report(d / "report", "report_first");
  const std::string manifest = bytes(d / "report" / ".lookahead-report");
  BOOST_TEST(contains(manifest, "summary.json"));
  BOOST_TEST(contains(manifest, "figures/mpc-init.png"));
  // Replacing a report that holds only its own files is allowed.
  tiny_report(d / "report", "report_again", "mpc-init,mpc-episode");
  BOOST_TEST(fs::exists(d / "report" / "data" / "mpc-episode.csv"));
  // A file or directory a user added inside: refused, naming it; nothing is
  // deleted or replaced.
  const auto before = snapshot(d / "report");
  put(d / "report" / "figures" / "my_sketch.png", "not a report file");
  refused("report --profile tiny --quiet --only mpc-init --out " + q(d / "report"),
          "report_user_file", {"--out", "figures/my_sketch.png", "did not write"});
  BOOST_TEST(bytes(d / "report" / "figures" / "my_sketch.png") == "not a report file");
  fs::remove(d / "report" / "figures" / "my_sketch.png");
  fs::create_directories(d / "report" / "data" / "mine");
  refused("report --profile tiny --quiet --only mpc-init --out " + q(d / "report"),
          "report_user_dir", {"--out", "data/mine"});
  fs::remove(d / "report" / "data" / "mine");
  BOOST_TEST((snapshot(d / "report") == before));
  // A matching summary.json without a manifest is not a report.
  put(d / "lookalike" / "summary.json", "{\"schema\": \"lookahead-report/1\"}\n");
  put(d / "lookalike" / "thesis.tex", "precious");
  refused("report --profile tiny --quiet --only mpc-init --out " + q(d / "lookalike"),
          "report_lookalike", {"--out", "is not a lookahead report", ".lookahead-report"});
  BOOST_TEST(bytes(d / "lookalike" / "thesis.tex") == "precious");
  // A link to a report: the report is installed through it, the link stays.
  tiny_report(d / "target", "report_target");
  fs::create_directory_symlink(d / "target", d / "link");
  tiny_report(d / "link", "report_through_link", "mpc-episode");
  BOOST_TEST(fs::is_symlink(d / "link"));
  BOOST_TEST(fs::exists(d / "target" / "data" / "mpc-episode.csv"));
  BOOST_TEST(!fs::exists(d / "target" / "data" / "mpc-init.csv"), "the earlier report's file");
}

// 6. Every output target is checked before any experiment or training runs
// (these would run for minutes if they started).
BOOST_AUTO_TEST_CASE(class6_unusable_outputs_are_found_before_the_work) {
  const fs::path d = scratch("before_work");
  put(d / "file", "x");
  const std::string full = "report --profile full --quiet --only mpc --out ";
  refused_at_once(full + "''", "report_empty_out", {"--out", "empty"});
  refused_at_once(full + q(d / "file"), "report_out_file", {"--out", "is a file, not a directory"});
  refused_at_once(full + q(d / "file" / "sub"), "report_out_under_file", {"--out", "file"});
  refused_at_once(full + q(d / "file") + "/", "report_out_file_slash", {"--out", "file"});
  refused_at_once("experiment mpc-horizon --quiet --out " + q(d / "file"), "experiment_out_file",
                  {"--out", "is a file, not a directory"});
  refused_at_once("experiment mpc-horizon --quiet --out ''", "experiment_empty_out",
                  {"--out", "empty"});
  refused_at_once("muzero train --quiet --out " + q(d / "file" / "run"), "train_out_under_file",
                  {"--out", "file"});
  refused_at_once("muzero train --quiet --out " + q(d / "run") + " --json " + q(d / "file" / "x"),
                  "train_json_under_file", {"--json", "file"});
  refused_at_once("muzero train --quiet --out " + q(d / "run") + " --json " + q(d) + "/",
                  "train_json_slash", {"--json", "ends in '/'"});
  BOOST_TEST(!fs::exists(d / "run"), "training never started");
  if (::geteuid() != 0) {  // root writes into read-only directories
    fs::create_directories(d / "ro");
    fs::permissions(d / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    refused_at_once(full + q(d / "ro" / "report"), "report_read_only", {"--out", "not writable"});
    fs::permissions(d / "ro", fs::perms::owner_all);
  }
  // A trailing slash on a directory is that directory.
  tiny_report(d / "slash/", "report_slash");
  BOOST_TEST(fs::exists(d / "slash" / "summary.json"));
  BOOST_TEST(fs::exists(d / "slash" / ".lookahead-report"));
}

// 8. Numbers are parsed strictly, range-checked like their config keys, and
// used as given or refused; a given list or path is never "everything".
BOOST_AUTO_TEST_CASE(class8_invalid_values_are_refused_not_replaced) {
  refused_at_once("report --jobs 1000", "jobs_1000", {"--jobs", "1000", "[1, 64]"});
  refused_at_once("report --jobs 2.5", "jobs_fraction", {"--jobs", "2.5"});
  refused_at_once("report --seed -1", "report_seed_negative", {"--seed", "-1"});
  refused_at_once("report --seeds 0x10", "seeds_hex", {"--seeds", "0x10"});
  refused_at_once("report --only ''", "only_empty", {"--only", "empty"});
  refused_at_once("report --only mpc,", "only_trailing_comma", {"--only", "mpc,"});
  refused_at_once("report --config ''", "report_config_empty", {"--config", "empty"});
  refused_at_once("muzero train --out x --seed -1", "train_seed_negative", {"--seed", "-1"});
  refused_at_once("muzero train --out x --config ''", "train_config_empty", {"--config", "empty"});
  refused_at_once("muzero eval --checkpoint " + q(tiny_run()) + " --simulations 0",
                  "eval_simulations_0", {"--simulations", "0", "[1, 100000]"});
  refused_at_once("muzero eval --checkpoint " + q(tiny_run()) + " --episodes 0", "eval_episodes_0",
                  {"--episodes", "0"});
  refused_at_once("muzero eval --checkpoint " + q(tiny_run()) + " --search policy --simulations 5",
                  "eval_simulations_unused", {"--simulations", "policy"});
  refused_at_once("experiment mpc-init --threads 1e3", "threads_exponent", {"--threads", "1e3"});
  refused_at_once("experiment mpc-lqr-iter --set lqr_iter=1,2,", "set_trailing_comma",
                  {"--set", "lqr_iter", "ends in ','"});
  // The config file's keys have the flags' ranges.
  const fs::path d = scratch("config_ranges");
  put(d / "jobs.toml", "jobs = 1000\n");
  refused_at_once("report --config " + q(d / "jobs.toml"), "config_jobs_1000",
                  {"jobs", "1000", "[1, 64]"});
  put(d / "seeds.toml", "seeds = 101\n");
  refused_at_once("report --config " + q(d / "seeds.toml"), "config_seeds_101",
                  {"seeds", "101", "[0, 100]"});
}

// 9. Every size has a limit or a pre-flight estimate that refuses what
// cannot fit.
BOOST_AUTO_TEST_CASE(class9_sizes_are_bounded) {
  refused_at_once("report --seeds 1000000000", "report_seeds_1e9", {"--seeds", "1000000000"});
  std::string many = "1";
  for (int i = 2; i <= 101; ++i) many += "," + std::to_string(i);
  refused_at_once("experiment mpc-lqr-iter --set lqr_iter=" + many, "set_101_values",
                  {"--set", "lqr_iter", "101 values"});
  refused_at_once("experiment mpc-horizon --set horizon=1e9", "set_out_of_range",
                  {"mpc-horizon.horizon", "out of range"});
  const fs::path d = scratch("bounds");
  put(d / "replay.toml",
      "[replay]\ncapacity_steps = 1000000000\n[budget]\nmax_env_steps = 1000000000\n");
  put(d / "batch.toml",
      "[train]\nbatch_size = 65536\n[replay]\nunroll_steps = 100\n[network]\nlatent_size = 4096\n"
      "dynamics_hidden = [4096]\n");
  put(d / "forever.toml", "[budget]\nmax_env_steps = 0\nmax_episodes = 0\n");
  put(d / "sweep.toml", "[experiment.mpc-lqr-iter]\nlqr_iter = [" + many + "]\n");
  const std::string train = "muzero train --quiet --out " + q(d / "run") + " --config ";
  refused_at_once(train + q(d / "replay.toml"), "train_replay_memory",
                  {"replay.toml", "GiB", "replay.capacity_steps"});
  refused_at_once(train + q(d / "batch.toml"), "train_batch_memory",
                  {"batch.toml", "GiB", "train.batch_size"});
  refused_at_once(train + q(d / "forever.toml"), "train_no_budget",
                  {"forever.toml", "budget.max_env_steps", "never end"});
  refused_at_once(
      "muzero eval --checkpoint " + q(tiny_run()) + " --episodes 100000 --simulations 100000",
      "eval_days_of_work", {"--episodes 100000", "100000 simulations", "days"});
  refused_at_once("report --config " + q(d / "sweep.toml"), "config_101_values",
                  {"sweep.toml", "lqr_iter", "101 values"});
  BOOST_TEST(!fs::exists(d / "run"));
}

// 10. What used to be "internal error": link loops, devices, text that is
// not UTF-8, outputs onto files.
BOOST_AUTO_TEST_CASE(class10_no_internal_errors) {
  const fs::path d = scratch("internal");
  fs::create_directories(d);
  fs::copy(tiny_run(), d / "loop", fs::copy_options::recursive);
  fs::remove(d / "loop" / "checkpoint.bin");
  fs::create_symlink("other", d / "loop" / "checkpoint.bin");
  fs::create_symlink("checkpoint.bin", d / "loop" / "other");
  refused("muzero eval --checkpoint " + q(d / "loop"), "eval_checkpoint_loop",
          {"checkpoint.bin", "symbolic links"});
  refused(
      "muzero train --quiet --config " + quote(tiny_config()) + " --resume --out " + q(d / "loop"),
      "train_checkpoint_loop", {"checkpoint.bin", "loop of symbolic links"});
  fs::create_symlink("self", d / "self");
  refused("muzero eval --checkpoint " + q(d / "self"), "eval_dir_loop",
          {"--checkpoint", "self", "symbolic links"});
  fs::copy(tiny_run(), d / "device", fs::copy_options::recursive);
  fs::remove(d / "device" / "checkpoint.bin");
  fs::create_symlink("/dev/zero", d / "device" / "checkpoint.bin");
  refused("muzero eval --checkpoint " + q(d / "device"), "eval_checkpoint_device",
          {"checkpoint.bin", "not a regular file"});
  refused("report --config /dev/zero", "report_config_device",
          {"--config", "/dev/zero", "not a regular file"});
  refused("muzero eval --checkpoint " + quote(tiny_config()), "eval_checkpoint_file",
          {"--checkpoint", "is not a directory"});
  // Paths that are not UTF-8 go into the JSON summaries as U+FFFD.
  const std::string run = (d / "run\xff").string(), json = (d / "summary\xfe.json").string();
  ok("muzero train --quiet --config " + quote(tiny_config()) + " --out " + quote(run) + " --json " +
         quote(json),
     "train_not_utf8");
  const auto j = nlohmann::json::parse(bytes(json));
  BOOST_TEST(contains(j.at("command").get<std::string>(), "run\xEF\xBF\xBD"));
  const std::string eval_json = (d / "eval\xfe.json").string();
  ok("muzero eval --quiet --episodes 1 --checkpoint " + quote(run) + " --json " + quote(eval_json),
     "eval_not_utf8");
  BOOST_TEST(nlohmann::json::parse(bytes(eval_json)).at("eval_episodes") == 1);
}

// 11. A directory is not a configuration file (it used to read as empty).
BOOST_AUTO_TEST_CASE(class11_a_config_directory_is_an_error) {
  const fs::path d = scratch("config_dir");
  fs::create_directories(d / "conf");
  refused_at_once("report --profile full --config " + q(d / "conf"), "report_config_dir",
                  {"--config", "conf", "is a directory"});
  refused_at_once("muzero train --quiet --config " + q(d / "conf") + " --out " + q(d / "run"),
                  "train_config_dir", {"--config", "conf", "is a directory"});
  refused_at_once(
      "muzero train --quiet --config " + q(d / "absent.toml") + " --out " + q(d / "run"),
      "train_config_absent", {"--config", "absent.toml", "No such file"});
  BOOST_TEST(!fs::exists(d / "run"));
}

BOOST_AUTO_TEST_SUITE_END()
