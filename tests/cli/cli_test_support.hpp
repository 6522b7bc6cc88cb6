#pragma once
// Running the `lookahead` program from a test: ctest sets LOOKAHEAD_CLI (the
// binary) and LOOKAHEAD_TMP (a scratch directory).

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <boost/test/unit_test.hpp>

#include <lookahead/dynamics/csv.hpp>

namespace lookahead::test {

struct CliRun {
  int code = -1;
  std::string out, err;
};

/// LOOKAHEAD_TMP/<subdir>, created.
inline std::filesystem::path cli_tmp_dir(const std::string& subdir = "") {
  const char* dir = std::getenv("LOOKAHEAD_TMP");
  const std::filesystem::path base =
      dir ? std::filesystem::path(dir)
          : std::filesystem::temp_directory_path() / "lookahead_cli_test";
  const std::filesystem::path p = subdir.empty() ? base : base / subdir;
  std::filesystem::create_directories(p);
  return p;
}

inline std::string quote(const std::string& s) {
  return "'" + s + "'";
}

/// Runs `<launcher> lookahead <args>` (`launcher` e.g. "mpirun -n 2", or
/// nothing); stdout and stderr go through files named by `tag`.
inline CliRun run_cli(const std::string& args, const std::string& tag,
                      const std::string& subdir = "", const std::string& launcher = "") {
  const char* cli = std::getenv("LOOKAHEAD_CLI");
  BOOST_REQUIRE_MESSAGE(cli, "LOOKAHEAD_CLI is not set (ctest sets it)");
  const std::filesystem::path out = cli_tmp_dir(subdir) / (tag + ".stdout");
  const std::filesystem::path err = cli_tmp_dir(subdir) / (tag + ".stderr");
  const std::string cmd = (launcher.empty() ? "" : launcher + " ") + quote(cli) + " " + args +
                          " >" + quote(out.string()) + " 2>" + quote(err.string());
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text_file(out.string());
  r.err = read_text_file(err.string());
  return r;
}

/// A `muzero train` config of a few hundred steps of small networks: a
/// second or two.
inline const char* const kTinyMuzeroConfig = R"(seed = 2
[network]
latent_size = 8
representation_hidden = [16]
dynamics_hidden = [16]
prediction_hidden = [16]
value_support = 5
reward_support = 2
[replay]
unroll_steps = 3
td_steps = 5
[train]
batch_size = 8
training_ratio = 0.5
[agent]
simulations = 6
[budget]
max_env_steps = 200
[eval]
interval_steps = 100
episodes = 2
)";

}  // namespace lookahead::test
