// `lookahead muzero train|eval` on a tiny budget: training writes a
// checkpoint, log and a JSON summary with the promised fields, --resume
// continues, eval reads the checkpoint with every search, and bad input (an
// unknown config key, a damaged checkpoint, a mismatched config) exits 2
// with one line naming the problem.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>

#include "cli_test_support.hpp"

using namespace lookahead;
namespace fs = std::filesystem;

namespace {

std::string write_config(const std::string& name, const std::string& text) {
  const fs::path p = test::cli_tmp_dir("muzero") / name;
  write_file_atomic(p.string(), text);
  return p.string();
}

nlohmann::json read_json(const std::string& path) {
  return nlohmann::json::parse(read_text_file(path));
}

}  // namespace

BOOST_AUTO_TEST_SUITE(cli_muzero)

BOOST_AUTO_TEST_CASE(train_resume_and_eval_on_a_tiny_budget) {
  const fs::path out = test::cli_tmp_dir("muzero") / "run";
  fs::remove_all(out);
  const std::string config = write_config("tiny.toml", lookahead::test::kTinyMuzeroConfig);
  const std::string json = (test::cli_tmp_dir("muzero") / "train.json").string();
  const test::CliRun r =
      test::run_cli("muzero train --env cartpole --config " + test::quote(config) + " --out " +
                        test::quote(out.string()) + " --json " + test::quote(json) + " --quiet",
                    "train", "muzero");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(fs::exists(out / "checkpoint.bin"));
  BOOST_TEST(fs::exists(out / "log.csv"));
  // The marker that makes the directory a run (train refuses any other).
  BOOST_TEST(read_text_file((out / ".lookahead-run").string()).find("lookahead muzero train") !=
             std::string::npos);
  const nlohmann::json j = read_json(json);
  for (const char* key : {"env", "seed", "env_steps", "episodes", "training_steps", "wall_seconds",
                          "eval_mean_return", "env_steps_to_solve", "wall_seconds_to_solve"})
    BOOST_TEST(j.contains(key), key);
  BOOST_TEST(j["env"] == "CartPole-v1");
  BOOST_TEST(j["seed"] == 2);
  BOOST_TEST(j["env_steps"].get<int>() >= 200);
  BOOST_TEST(j["training_steps"].get<int>() == j["env_steps"].get<int>() / 2);
  // 200 steps of tiny networks do not reach 475: null, not a number.
  BOOST_TEST(j["env_steps_to_solve"].is_null());
  const CsvTable log = read_csv((out / "log.csv").string());
  BOOST_TEST(log.rows.size() == j["episodes"].get<std::size_t>());

  // Without --resume an existing checkpoint is not overwritten.
  const test::CliRun again = test::run_cli("muzero train --config " + test::quote(config) +
                                               " --out " + test::quote(out.string()) + " --quiet",
                                           "train_again", "muzero");
  BOOST_TEST(again.code == 2);
  BOOST_TEST(again.err.find("--resume") != std::string::npos, again.err);

  // Resume with a larger budget (the config's budget may change).
  const std::string bigger = write_config(
      "tiny_bigger.toml",
      std::string(lookahead::test::kTinyMuzeroConfig)
          .replace(std::string(lookahead::test::kTinyMuzeroConfig).find("200"), 3, "400"));
  const std::string json2 = (test::cli_tmp_dir("muzero") / "resume.json").string();
  const test::CliRun resumed =
      test::run_cli("muzero train --config " + test::quote(bigger) + " --out " +
                        test::quote(out.string()) + " --resume --json " + test::quote(json2),
                    "resume", "muzero");
  BOOST_TEST_REQUIRE(resumed.code == 0, resumed.err);
  const nlohmann::json j2 = read_json(json2);
  BOOST_TEST(j2["env_steps"].get<int>() >= 400);
  BOOST_TEST(j2["episodes"].get<int>() > j["episodes"].get<int>());
  // The kept network is the default: the summary says what is deployed.
  BOOST_TEST(
      resumed.out.find("deployed: the best evaluation's network (kept at ") != std::string::npos,
      resumed.out);
  BOOST_TEST(j2["final_eval_mean_return"].is_number());

  // A slippery lake's run resumes only on the slippery lake (the checkpoint
  // records Gymnasium's id, the same for both) and evaluates on it.
  const fs::path lake = test::cli_tmp_dir("muzero") / "slippery";
  fs::remove_all(lake);
  const test::CliRun sl =
      test::run_cli("muzero train --env frozenlake8x8-slippery --config " + test::quote(config) +
                        " --out " + test::quote(lake.string()) + " --quiet",
                    "slippery", "muzero");
  BOOST_TEST_REQUIRE(sl.code == 0, sl.err);
  const test::CliRun wrong =
      test::run_cli("muzero train --env frozenlake8x8 --config " + test::quote(bigger) + " --out " +
                        test::quote(lake.string()) + " --resume --quiet",
                    "slippery_resume", "muzero");
  BOOST_TEST(wrong.code == 2);
  BOOST_TEST(wrong.err.find("trained on --env frozenlake8x8-slippery, not frozenlake8x8") !=
                 std::string::npos,
             wrong.err);
  const std::string sj = (test::cli_tmp_dir("muzero") / "slippery_eval.json").string();
  const test::CliRun se = test::run_cli("muzero eval --checkpoint " + test::quote(lake.string()) +
                                            " --episodes 3 --quiet --json " + test::quote(sj),
                                        "slippery_eval", "muzero");
  BOOST_TEST_REQUIRE(se.code == 0, se.err);
  BOOST_TEST(read_json(sj)["env"] == "FrozenLake8x8-v1");

  for (const char* search : {"mcts", "gumbel", "naive", "policy"}) {
    const std::string ej = (test::cli_tmp_dir("muzero") / "eval.json").string();
    const test::CliRun e =
        test::run_cli("muzero eval --checkpoint " + test::quote(out.string()) +
                          " --episodes 2 --search " + search + " --json " + test::quote(ej),
                      "eval", "muzero");
    BOOST_TEST_CONTEXT(search) {
      BOOST_TEST_REQUIRE(e.code == 0, e.err);
      const nlohmann::json ev = read_json(ej);
      BOOST_TEST(ev["search"] == search);
      BOOST_TEST(ev["eval_episodes"] == 2);
      BOOST_TEST(ev["eval_returns"].size() == 2u);
      BOOST_TEST(ev["eval_lengths"].size() == 2u);
      BOOST_TEST(ev["env_steps"] == j2["env_steps"]);
      BOOST_TEST(e.out.find("mean return") != std::string::npos, e.out);
    }
  }
}

BOOST_AUTO_TEST_CASE(unknown_or_out_of_range_config_keys_are_named) {
  const fs::path out = test::cli_tmp_dir("muzero") / "bad_key";
  fs::remove_all(out);
  const std::string typo = write_config("typo.toml", "[train]\nbach_size = 8\n");
  const test::CliRun r = test::run_cli(
      "muzero train --config " + test::quote(typo) + " --out " + test::quote(out.string()), "typo",
      "muzero");
  BOOST_TEST(r.code == 2);
  BOOST_TEST(r.err.rfind("lookahead: error: ", 0) == 0u, r.err);
  BOOST_TEST(r.err.find("train.bach_size") != std::string::npos, r.err);
  const std::string range = write_config("range.toml", "[replay]\nunroll_steps = 0\n");
  const test::CliRun r2 = test::run_cli(
      "muzero train --config " + test::quote(range) + " --out " + test::quote(out.string()),
      "range", "muzero");
  BOOST_TEST(r2.code == 2);
  BOOST_TEST(r2.err.find("replay.unroll_steps") != std::string::npos, r2.err);
  // The prioritised-replay and reanalyse keys are range-checked the same way.
  for (const std::string key :
       {"priority_alpha = 1.5", "priority_beta = -0.1", "reanalyse_fraction = 2",
        "capacity_trajectories = -1", "reanalyse_search_rate = 65", "reanalyse_simulations = -2"}) {
    const std::string name = key.substr(0, key.find(' '));
    const std::string file = write_config(name + ".toml", "[replay]\n" + key + "\n");
    const test::CliRun r3 = test::run_cli(
        "muzero train --config " + test::quote(file) + " --out " + test::quote(out.string()), name,
        "muzero");
    BOOST_TEST(r3.code == 2, key);
    BOOST_TEST(r3.err.find("replay." + name) != std::string::npos, r3.err);
  }
  // The speed keys likewise: the batch, the shards, the threads, the precision.
  for (const auto& [section, key] :
       std::vector<std::pair<std::string, std::string>>{{"selfplay", "batch = 0"},
                                                        {"selfplay", "batch = 1025"},
                                                        {"train", "shards = 65"},
                                                        {"train", "threads = 0"},
                                                        {"agent", "search_precision = \"half\""}}) {
    const std::string name = key.substr(0, key.find(' '));
    const std::string file =
        write_config(section + "_" + name + ".toml", "[" + section + "]\n" + key + "\n");
    const test::CliRun r4 = test::run_cli(
        "muzero train --config " + test::quote(file) + " --out " + test::quote(out.string()), name,
        "muzero");
    BOOST_TEST(r4.code == 2, key);
    BOOST_TEST(r4.err.find(section + "." + name) != std::string::npos, r4.err);
  }
  BOOST_TEST(!fs::exists(out / "checkpoint.bin"));
}

BOOST_AUTO_TEST_CASE(bad_checkpoints_exit_2) {
  const fs::path out = test::cli_tmp_dir("muzero") / "damaged";
  fs::remove_all(out);
  const std::string config = write_config("tiny_damaged.toml", lookahead::test::kTinyMuzeroConfig);
  const test::CliRun r = test::run_cli("muzero train --config " + test::quote(config) + " --out " +
                                           test::quote(out.string()) + " --quiet",
                                       "train_damaged", "muzero");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  // Resuming with another configuration names the field that differs.
  const std::string other =
      write_config("tiny_other.toml", std::string(lookahead::test::kTinyMuzeroConfig) +
                                          "[temperature]\ninitial = 0.5\n");
  const test::CliRun m = test::run_cli("muzero train --config " + test::quote(other) + " --out " +
                                           test::quote(out.string()) + " --resume --quiet",
                                       "mismatch", "muzero");
  BOOST_TEST(m.code == 2);
  BOOST_TEST(m.err.find("temperature.initial") != std::string::npos, m.err);
  // A damaged file.
  std::string bytes = read_text_file((out / "checkpoint.bin").string());
  bytes[bytes.size() / 3] = static_cast<char>(bytes[bytes.size() / 3] ^ 0x21);
  write_file_atomic((out / "checkpoint.bin").string(), bytes);
  const test::CliRun d =
      test::run_cli("muzero eval --checkpoint " + test::quote(out.string()) + " --episodes 1",
                    "damaged", "muzero");
  BOOST_TEST(d.code == 2);
  BOOST_TEST(d.err.rfind("lookahead: error: ", 0) == 0u, d.err);
  BOOST_TEST(d.err.find("checksum") != std::string::npos, d.err);
  // Not a training directory at all.
  const test::CliRun n = test::run_cli(
      "muzero eval --checkpoint " + test::quote((out / "nowhere").string()), "nowhere", "muzero");
  BOOST_TEST(n.code == 2);
  BOOST_TEST(n.err.find("run.toml") != std::string::npos, n.err);
}

BOOST_AUTO_TEST_CASE(a_run_written_before_the_marker_still_resumes) {
  const fs::path out = test::cli_tmp_dir("muzero") / "legacy";
  fs::remove_all(out);
  const std::string config = write_config("tiny_legacy.toml", lookahead::test::kTinyMuzeroConfig);
  const std::string train = "muzero train --quiet --config " + test::quote(config) + " --out " +
                            test::quote(out.string());
  BOOST_TEST_REQUIRE(test::run_cli(train, "legacy_first", "muzero").code == 0);
  // What an earlier version left: the run's files without the marker.
  fs::remove(out / ".lookahead-run");
  const test::CliRun again = test::run_cli(train, "legacy_again", "muzero");
  BOOST_TEST(again.code == 2);
  BOOST_TEST(again.err.find("--resume") != std::string::npos, again.err);
  const test::CliRun resumed = test::run_cli(train + " --resume", "legacy_resume", "muzero");
  BOOST_TEST(resumed.code == 0, resumed.err);
  BOOST_TEST(fs::exists(out / ".lookahead-run"));
  // One file of someone else's beside them, and it is no longer a run.
  fs::remove(out / ".lookahead-run");
  write_file_atomic((out / "notes.txt").string(), "mine");
  const test::CliRun foreign = test::run_cli(train + " --resume", "legacy_foreign", "muzero");
  BOOST_TEST(foreign.code == 2);
  BOOST_TEST(foreign.err.find("not a MuZero run directory") != std::string::npos, foreign.err);
  BOOST_TEST(read_text_file((out / "notes.txt").string()) == "mine");
}

BOOST_AUTO_TEST_SUITE_END()
