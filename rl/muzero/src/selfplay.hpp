#pragma once
// Internal to rl/muzero: what the trainer and the self-play actors share
// (selfplay.cpp).

#include <memory>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

namespace lookahead::muzero::detail {

/// The networks' options with the sizes of `env` filled in and the run's seed.
MuZeroNetworksOptions resolve_networks(const TrainerOptions& o, const Environment& env);
/// `env`, or Error when its actions are not discrete.
const Environment& checked_discrete(const Environment& env);
/// A round's (or an actor's share's) episodes in lockstep groups of
/// options.selfplay_group(), with `agents` grown to a group's size.
std::vector<Trajectory> play_orders(const Environment& prototype, MuZeroNetworks& networks,
                                    std::vector<Agent>& agents, const TrainerOptions& options,
                                    const std::vector<EpisodeOrder>& orders);

}  // namespace lookahead::muzero::detail
