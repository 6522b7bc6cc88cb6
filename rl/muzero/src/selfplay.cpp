// MuZero self-play: episodes played in lockstep groups (the trainer's own
// rounds and SelfPlayActor's shares) and the round/trajectory bytes sent
// between processes; declared in trainer.hpp and selfplay.hpp.
#include "selfplay.hpp"

#include <algorithm>
#include <memory>
#include <span>
#include <utility>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/binary_io.hpp>

#include "trajectory_io.hpp"

namespace lookahead::muzero {

namespace detail {

MuZeroNetworksOptions resolve_networks(const TrainerOptions& o, const Environment& env) {
  MuZeroNetworksOptions n = o.networks;
  if (n.observation_size == 0) n.observation_size = env.observation_dim() * o.replay.stack_frames;
  if (n.num_actions == 0) n.num_actions = env.action_space().n;
  n.seed = derive_seed(o.seed, 1);
  return n;
}

const Environment& checked_discrete(const Environment& env) {
  if (!env.action_space().is_discrete())
    throw make_error("Trainer: ", env.name(), " has action space ", env.action_space().describe(),
                     "; MuZero here needs a discrete one");
  return env;
}

}  // namespace detail

namespace {

// A group of self-play episodes played in lockstep: every move one act_batch
// over the live episodes. Each episode's numbers depend only on the weights in
// `networks`, the run's options, its index and its group (through the
// rounding of the batched inferences); a group of one is the serial episode.
std::vector<Trajectory> play_group(const Environment& prototype, MuZeroNetworks& networks,
                                   std::vector<Agent>& agents, const TrainerOptions& options,
                                   std::span<const EpisodeOrder> orders) {
  const std::size_t n = orders.size();
  while (agents.size() < n) agents.emplace_back(options.agent);
  const int frames = options.replay.stack_frames;
  std::vector<std::unique_ptr<Environment>> envs(n);
  std::vector<Trajectory> out(n);
  std::vector<std::size_t> live;
  for (std::size_t i = 0; i < n; ++i) {
    const auto index = static_cast<std::uint64_t>(orders[i].index);
    envs[i] = prototype.clone();
    out[i].observations.push_back(envs[i]->reset(derive_seed(options.seed, 3, index)));
    agents[i].begin_episode(derive_seed(options.seed, 4, index));
    live.push_back(i);
  }
  std::vector<Agent*> acting;
  std::vector<Vec> inputs;
  std::vector<double> temperatures;
  std::vector<Decision> decisions;
  while (!live.empty()) {
    acting.clear();
    inputs.clear();
    temperatures.clear();
    for (std::size_t i : live) {
      acting.push_back(&agents[i]);
      inputs.push_back(stack_observations(out[i], out[i].observations.size() - 1, frames));
      temperatures.push_back(orders[i].temperature);
    }
    act_batch(acting, networks, inputs, temperatures, decisions);
    std::size_t kept = 0;
    for (std::size_t k = 0; k < live.size(); ++k) {
      const std::size_t i = live[k];
      Trajectory& tr = out[i];
      const Decision& d = decisions[k];
      const Step s = envs[i]->step(Vec::Constant(1, static_cast<double>(d.action)));
      tr.actions.push_back(d.action);
      tr.rewards.push_back(s.reward);
      tr.root_values.push_back(d.root_value);
      tr.policies.push_back(d.policy);
      tr.observations.push_back(s.observation);
      if (s.terminated) {
        tr.terminated = true;
      } else if (s.truncated) {
        // The return goes on past the time limit: bootstrap from the model's value there.
        tr.terminated = false;
        search::Inference inf;
        networks.begin_search();
        networks.initial_inference_from_observation(
            stack_observations(tr, tr.observations.size() - 1, frames), inf);
        tr.final_value = inf.value;
      } else {
        live[kept++] = i;
      }
    }
    live.resize(kept);
  }
  return out;
}

}  // namespace

namespace detail {

// A round's (or an actor's share's) episodes in groups of options.selfplay_group().
std::vector<Trajectory> play_orders(const Environment& prototype, MuZeroNetworks& networks,
                                    std::vector<Agent>& agents, const TrainerOptions& options,
                                    const std::vector<EpisodeOrder>& orders) {
  const auto group = static_cast<std::size_t>(options.selfplay_group());
  std::vector<Trajectory> out;
  out.reserve(orders.size());
  for (std::size_t j = 0; j < orders.size(); j += group) {
    const std::span<const EpisodeOrder> g(orders.data() + j, std::min(group, orders.size() - j));
    for (Trajectory& tr : play_group(prototype, networks, agents, options, g))
      out.push_back(std::move(tr));
  }
  return out;
}

}  // namespace detail

SelfPlayActor::SelfPlayActor(const Environment& environment, TrainerOptions options)
    : env_(detail::checked_discrete(environment).clone()),
      options_((options.validate(), std::move(options))),
      networks_(detail::resolve_networks(options_, *env_)) {
  networks_.set_search_precision(options_.search_precision);
}

SelfPlayActor::~SelfPlayActor() = default;

std::vector<Trajectory> SelfPlayActor::play(const Vec& parameters,
                                            const std::vector<EpisodeOrder>& orders) {
  if (parameters.size() != networks_.num_parameters())
    throw make_error("SelfPlayActor: ", parameters.size(), " weights for networks of ",
                     networks_.num_parameters());
  networks_.set_all_parameters(parameters);
  return detail::play_orders(*env_, networks_, agents_, options_, orders);
}

namespace {

constexpr std::uint64_t kRoundMagic = 0x31646e756f72786dULL;       // "mxround1"
constexpr std::uint64_t kTrajectoriesMagic = 0x316a617274786dULL;  // "mxtraj1"

}  // namespace

std::string encode_round(const Vec& parameters, const std::vector<EpisodeOrder>& orders) {
  nn::BinaryWriter w;
  w.u64(kRoundMagic);
  w.vec(parameters);
  w.u64(orders.size());
  for (const EpisodeOrder& o : orders) {
    w.i64(o.index);
    w.f64(o.temperature);
  }
  return w.take();
}

void decode_round(const std::string& bytes, Vec& parameters, std::vector<EpisodeOrder>& orders) {
  nn::BinaryReader r(bytes, "self-play round", "round request");
  if (r.u64() != kRoundMagic) throw Error("self-play round: not a round request");
  parameters = r.vec();
  orders.assign(r.count(16), EpisodeOrder{});
  for (EpisodeOrder& o : orders) {
    o.index = r.i64();
    o.temperature = r.f64();
  }
  if (!r.at_end()) throw Error("self-play round: bytes after the orders");
}

std::string encode_trajectories(const std::vector<Trajectory>& trajectories) {
  nn::BinaryWriter w;
  w.u64(kTrajectoriesMagic);
  w.u64(trajectories.size());
  for (const Trajectory& tr : trajectories) detail::write_trajectory(w, tr);
  return w.take();
}

std::vector<Trajectory> decode_trajectories(const std::string& bytes) {
  nn::BinaryReader r(bytes, "self-play trajectories", "trajectories");
  if (r.u64() != kTrajectoriesMagic) throw Error("self-play trajectories: not trajectories");
  std::vector<Trajectory> out(r.count(8));
  for (Trajectory& tr : out) tr = detail::read_trajectory(r);
  if (!r.at_end()) throw Error("self-play trajectories: bytes after the last one");
  return out;
}

}  // namespace lookahead::muzero
