#pragma once
// `lookahead muzero`'s configuration file (internal to the program): the
// reader is rl/muzero's (lookahead/rl/muzero/config.hpp), shared with the
// Python package; these are the names the commands use for it.

#include <string>

#include <lookahead/rl/muzero/config.hpp>

#include "cli_util.hpp"

namespace lookahead::cli {

// Ranges a flag and a configuration key share: the same value is accepted
// or refused wherever it is given.
// seed and --seed: the program's seed range (cli_util.hpp).
inline constexpr long long kMaxRunSeed = muzero::kMaxConfigSeed;
static_assert(kMaxRunSeed == static_cast<long long>(kMaxFlagSeed));
inline constexpr int kMaxSimulations = muzero::kMaxSimulations;    // agent.[gumbel_]simulations
inline constexpr int kMaxEvalEpisodes = muzero::kMaxEvalEpisodes;  // eval.episodes

/// muzero::load_trainer_config under the program's name.
inline muzero::TrainerOptions load_config(const std::string& path, const std::string& env,
                                          const std::string& flag, bool use_file, int actors = 1) {
  return muzero::load_trainer_config(path, env, flag, use_file, actors);
}

}  // namespace lookahead::cli
