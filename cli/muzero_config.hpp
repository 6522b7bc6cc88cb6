#pragma once
// `lookahead muzero`'s configuration file (internal to the program): every
// key of a MuZero TOML configuration read, range-checked and named on error
// (muzero_config.cpp), shared by train, eval and sweep's checks.

#include <string>

#include <lookahead/rl/muzero/trainer.hpp>

#include "cli_util.hpp"

namespace lookahead::cli {

// Ranges a flag and a configuration key share: the same value is accepted
// or refused wherever it is given.
// seed and --seed: the program's seed range (cli_util.hpp).
inline constexpr long long kMaxRunSeed = static_cast<long long>(kMaxFlagSeed);
inline constexpr int kMaxSimulations = 100000;   // agent.[gumbel_]simulations, eval --simulations
inline constexpr int kMaxEvalEpisodes = 100000;  // eval.episodes, eval --episodes

/// Every key of the configuration at `path` into options that start from
/// muzero::default_trainer_options(env); unknown keys are errors. `use_file`
/// false: the built-in configuration; `flag` names the file's origin in
/// errors about the file itself (a directory, a device). `actors`: the
/// self-play processes of the run (the MPI worker ranks, 1 without mpirun):
/// selfplay.episodes_per_round = 0 (the default) means actors x
/// selfplay.batch.
muzero::TrainerOptions load_config(const std::string& path, const std::string& env,
                                   const std::string& flag, bool use_file, int actors = 1);

}  // namespace lookahead::cli
