#pragma once
/// \file
/// MuZero's TOML configuration (the file of `lookahead muzero train
/// --config`, examples/configs/muzero_cartpole.toml): every key read into
/// TrainerOptions, range-checked and named on error, unknown keys refused.
/// One reader for the program and the Python package, so a key means the
/// same and is accepted or refused the same wherever it is given.
///
/// A run directory (`muzero train --out`) holds what rebuilds the run: the
/// marker that says it is one, config.toml (the configuration as given, empty
/// for the built-in one), run.toml (the environment, the seed and the round
/// settings) and the trainer's checkpoint.bin and log.csv. load_run reads
/// such a directory back.

#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/config_file.hpp>
#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

namespace lookahead::muzero {

/// Ranges a configuration key and a command-line flag share.
inline constexpr long long kMaxConfigSeed = 4294967295LL;  ///< seed (the program's seed range)
inline constexpr int kMaxSimulations = 100000;             ///< agent.[gumbel_]simulations
inline constexpr int kMaxEvalEpisodes = 100000;            ///< eval.episodes

/// Every key of `file` into options that start from
/// default_trainer_options(env); unknown keys are errors (ConfigFile::finish).
/// `actors`: the self-play processes of the run (1 without MPI):
/// selfplay.episodes_per_round = 0 (the default) means actors x
/// selfplay.batch. Error naming the file and the key for a bad value.
TrainerOptions read_trainer_config(ConfigFile& file, const std::string& env, int actors = 1);
/// The file at `path` (`use_file` false: the built-in configuration); `flag`
/// names the file's origin in errors about the file itself (a directory, a
/// device).
TrainerOptions load_trainer_config(const std::string& path, const std::string& env,
                                   const std::string& flag, bool use_file, int actors = 1);
/// TOML text; `source` names it in errors.
TrainerOptions parse_trainer_config(const std::string& text, const std::string& source,
                                    const std::string& env, int actors = 1);

/// The environments MuZero trains on: cartpole, cartpole-v0, frozenlake,
/// frozenlake8x8 (the registry's, the lakes non-slippery) and
/// frozenlake-slippery, frozenlake8x8-slippery (the same lakes slippery).
const std::vector<std::string>& muzero_environment_names();
/// The registry's spec of a MuZero environment name: the registry name
/// ("frozenlake8x8" for "frozenlake8x8-slippery"), slippery, and the lakes'
/// observations one-hot (the networks' input). Error listing the valid
/// names for another.
EnvSpec muzero_environment_spec(const std::string& name);
/// make_environment(muzero_environment_spec(name)).
std::unique_ptr<Environment> make_muzero_environment(const std::string& name);

/// The run directory's marker file and its text, and the run's own files.
inline constexpr const char* kRunMarker = ".lookahead-run";
inline constexpr const char* kRunMarkerText = "kind = \"lookahead muzero train\"\nformat = 1\n";
const std::vector<std::string>&
run_file_names();  ///< checkpoint.bin, log.csv, diagnostics.csv, config.toml, run.toml

/// Error unless `out` may be a run directory: absent, empty, or marked by an
/// earlier run (kRunMarker). A directory written before the marker existed
/// (nothing but the run's own files, a checkpoint among them) is a run too.
/// Anything else is someone's directory: refused, naming its first file, so
/// nothing of theirs is replaced. `flag` starts the messages ("--out").
void check_run_directory(const std::string& out, const std::string& flag);
/// run.toml's text: what, with config.toml, rebuilds the run's options.
std::string run_file_text(const std::string& env, const TrainerOptions& options);

/// A run directory read back.
struct SavedRun {
  std::string env;  ///< registry name (muzero_environment_names())
  TrainerOptions options;
  /// What the options were read from, for messages: config.toml, or run.toml
  /// for a run on the built-in configuration.
  std::string source;
};
/// Reads `dir`'s run.toml and config.toml. Error starting with `flag` when
/// `dir` is not a directory or holds no run.toml, and naming the file and
/// key of a bad value. The checkpoint itself is left to
/// Trainer::load_checkpoint.
SavedRun load_run(const std::string& dir, const std::string& flag);

}  // namespace lookahead::muzero
