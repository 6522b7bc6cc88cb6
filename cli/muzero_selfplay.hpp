#pragma once
// `mpirun -n N lookahead muzero train` (internal to the program): the
// learner's round player that deals each self-play round to the actor ranks,
// the actors' side, and what crossed between them for the JSON summary.

#include <cstdint>

#include <nlohmann/json.hpp>

#include <lookahead/dist/ranks.hpp>
#include <lookahead/dynamics/environment.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

namespace lookahead::cli {

/// What crossed between the learner and its actors under mpirun.
struct SelfPlayTraffic {
  std::int64_t rounds = 0, episodes = 0;
  double bytes_sent = 0, bytes_received = 0, seconds_waiting = 0;
};

/// The learner's round player: the round cut into self-play groups of
/// `group` consecutive episodes (TrainerOptions::selfplay_group), the groups
/// dealt to the actor ranks in turn (group g to actor g mod A, so an actor
/// plays exactly the groups one process would), each actor sent the weights
/// once per round with its share, the trajectories put back in episode
/// order; `traffic` counts what was sent.
muzero::RoundPlayer remote_round_player(dist::Scheduler& remote, SelfPlayTraffic& traffic,
                                        int group);

/// An actor rank's part: plays the rounds rank 0 sends until it says stop.
void serve_self_play(const Environment& env, const muzero::TrainerOptions& options);

/// The summary's `selfplay` object (`actors` 0 without mpirun).
nlohmann::json selfplay_json(const SelfPlayTraffic& traffic, int actors, int episodes_per_round,
                             int batch, const muzero::TrainerSummary& summary);

}  // namespace lookahead::cli
