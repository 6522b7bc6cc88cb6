// `mpirun -n N lookahead muzero train`'s self-play: muzero_selfplay.hpp.
#include "muzero_selfplay.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::cli {

muzero::RoundPlayer remote_round_player(dist::Scheduler& remote, SelfPlayTraffic& traffic,
                                        int group) {
  const auto per_group = static_cast<std::size_t>(std::max(1, group));
  return [&remote, &traffic, per_group](const Vec& parameters,
                                        const std::vector<muzero::EpisodeOrder>& orders) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto actors = static_cast<std::size_t>(remote.workers());
    std::vector<std::vector<muzero::EpisodeOrder>> share(actors);
    // Episode j is in group j / per_group, which goes to actor (j / per_group) mod A.
    const auto actor_of = [&](std::size_t j) { return (j / per_group) % actors; };
    std::vector<std::size_t> slot(orders.size());
    for (std::size_t j = 0; j < orders.size(); ++j) {
      slot[j] = share[actor_of(j)].size();
      share[actor_of(j)].push_back(orders[j]);
    }
    std::vector<std::vector<muzero::Trajectory>> got(share.size());
    std::vector<std::string> errors(share.size());
    std::vector<double> sent(share.size(), 0.0), received(share.size(), 0.0);
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < share.size(); ++k) {
      if (share[k].empty()) continue;
      threads.emplace_back([&, k] {
        try {
          const std::string request = muzero::encode_round(parameters, share[k]);
          const std::string reply = remote.run(static_cast<int>(k) + 1,
                                               static_cast<std::uint64_t>(traffic.rounds), request);
          sent[k] = static_cast<double>(request.size());
          received[k] = static_cast<double>(reply.size());
          got[k] = muzero::decode_trajectories(reply);
          if (got[k].size() != share[k].size())
            throw make_error("rank ", k + 1, " returned ", got[k].size(), " episodes for ",
                             share[k].size());
        } catch (const std::exception& e) {
          errors[k] = e.what();
        }
      });
    }
    for (auto& t : threads) t.join();
    for (const auto& e : errors)
      if (!e.empty()) throw make_error("self-play round ", traffic.rounds, ": ", e);
    std::vector<muzero::Trajectory> out(orders.size());
    for (std::size_t j = 0; j < orders.size(); ++j) out[j] = std::move(got[actor_of(j)][slot[j]]);
    for (std::size_t k = 0; k < share.size(); ++k) {
      traffic.bytes_sent += sent[k];
      traffic.bytes_received += received[k];
    }
    ++traffic.rounds;
    traffic.episodes += static_cast<std::int64_t>(orders.size());
    traffic.seconds_waiting +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
}

void serve_self_play(const Environment& env, const muzero::TrainerOptions& options) {
  muzero::SelfPlayActor actor(env, options);
  dist::serve([&actor](std::uint64_t, const std::string& request) {
    Vec parameters;
    std::vector<muzero::EpisodeOrder> orders;
    muzero::decode_round(request, parameters, orders);
    return muzero::encode_trajectories(actor.play(parameters, orders));
  });
}

nlohmann::json selfplay_json(const SelfPlayTraffic& traffic, int actors, int episodes_per_round,
                             int batch, const muzero::TrainerSummary& summary) {
  const double bytes = traffic.bytes_sent + traffic.bytes_received;
  const double steps = static_cast<double>(summary.training_steps);
  return {
      {"actors", actors},
      {"episodes_per_round", episodes_per_round},
      {"batch", batch},
      {"rounds", traffic.rounds},
      {"bytes_sent", traffic.bytes_sent},
      {"bytes_received", traffic.bytes_received},
      {"bytes_per_episode", traffic.episodes > 0 ? nlohmann::json(bytes / double(traffic.episodes))
                                                 : nlohmann::json(nullptr)},
      {"bytes_per_training_step",
       actors > 0 && steps > 0 ? nlohmann::json(bytes / steps) : nlohmann::json(nullptr)},
      {"seconds_in_self_play", traffic.seconds_waiting},
      {"env_steps_per_second",
       summary.wall_seconds > 0 ? double(summary.env_steps) / summary.wall_seconds : 0.0}};
}

}  // namespace lookahead::cli
