#include <lookahead/rl/muzero/agent.hpp>

#include <algorithm>
#include <cmath>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/prior_policy.hpp>

namespace lookahead::muzero {

namespace {

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) {
  Rng rng(a ^ (0x9e3779b97f4a7c15ULL * (b + 0x632be59bd9b4e019ULL)));
  return rng();
}

Vec to_vec(const std::vector<double>& v) {
  Vec out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out(static_cast<Eigen::Index>(i)) = v[i];
  return out;
}

}  // namespace

std::string acting_mode_name(ActingMode mode) {
  switch (mode) {
    case ActingMode::Mcts:
      return "mcts";
    case ActingMode::Gumbel:
      return "gumbel";
    case ActingMode::Naive:
      return "naive";
    case ActingMode::Policy:
      return "policy";
  }
  return "?";
}

std::vector<std::string> acting_mode_names() {
  return {"mcts", "gumbel", "naive", "policy"};
}

ActingMode parse_acting_mode(const std::string& name) {
  if (name == "mcts" || name == "puct") return ActingMode::Mcts;
  if (name == "gumbel") return ActingMode::Gumbel;
  if (name == "naive" || name == "depth") return ActingMode::Naive;
  if (name == "policy" || name == "prior") return ActingMode::Policy;
  throw make_error("unknown search '", name, "' (valid: ", join(acting_mode_names()),
                   "; also puct, depth, prior)");
}

std::string schedule_by_name(TemperatureSchedule::By by) {
  return by == TemperatureSchedule::By::Episode ? "episode" : "training_step";
}

TemperatureSchedule::By parse_schedule_by(const std::string& name) {
  if (name == "episode") return TemperatureSchedule::By::Episode;
  if (name == "training_step") return TemperatureSchedule::By::TrainingStep;
  throw make_error("temperature schedule by '", name, "' (valid: episode, training_step)");
}

double TemperatureSchedule::at(std::int64_t episode, std::int64_t training_step) const {
  const std::int64_t t = by == By::Episode ? episode : training_step;
  double temperature = initial;
  for (const auto& [threshold, value] : steps) {
    if (t < threshold) break;
    temperature = value;
  }
  return temperature;
}

void TemperatureSchedule::validate() const {
  if (!(initial >= 0.0) || !std::isfinite(initial))
    throw make_error("TemperatureSchedule: initial = ", initial, " must be finite and >= 0");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].first < 0)
      throw make_error("TemperatureSchedule: steps[", i, "] threshold = ", steps[i].first,
                       " must be >= 0");
    if (i > 0 && steps[i].first <= steps[i - 1].first)
      throw make_error("TemperatureSchedule: steps[", i, "] threshold = ", steps[i].first,
                       " must be greater than the one before (", steps[i - 1].first, ")");
    if (!(steps[i].second >= 0.0) || !std::isfinite(steps[i].second))
      throw make_error("TemperatureSchedule: steps[", i, "] temperature = ", steps[i].second,
                       " must be finite and >= 0");
  }
}

TemperatureSchedule TemperatureSchedule::constant(double temperature) {
  TemperatureSchedule s;
  s.initial = temperature;
  return s;
}

void AgentOptions::validate() const {
  puct.validate();
  gumbel.validate();
  depth.validate();
}

int sample_with_temperature(const std::vector<double>& weights, double temperature, Rng& rng) {
  if (!(temperature >= 0.0) || !std::isfinite(temperature))
    throw make_error("sample_with_temperature: temperature = ", temperature,
                     " must be finite and >= 0");
  int best = -1;
  double best_w = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i)
    if (weights[i] > best_w) {
      best_w = weights[i];
      best = static_cast<int>(i);
    }
  if (best < 0) throw make_error("sample_with_temperature: no positive weight");
  if (temperature == 0.0) return best;
  // (w / w_max)^(1/τ) so small temperatures do not underflow every weight.
  std::vector<double> p(weights.size(), 0.0);
  double total = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (weights[i] > 0.0) p[i] = std::pow(weights[i] / best_w, 1.0 / temperature);
    total += p[i];
  }
  double u = rng.uniform() * total;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] <= 0.0) continue;
    u -= p[i];
    if (u < 0.0) return static_cast<int>(i);
  }
  return best;
}

Agent::Agent(AgentOptions options) : options_(std::move(options)) {
  options_.validate();
}

void Agent::begin_episode(std::uint64_t seed) {
  episode_seed_ = seed;
  move_ = 0;
  rng_.reseed(mix_seed(seed, 0xa9e47ULL));
}

search::PuctOptions Agent::next_puct_options(bool greedy) {
  search::PuctOptions o = options_.puct;
  o.temperature = 0.0;
  // Each move's search gets its own seed: no search state outlives a move.
  o.seed = mix_seed(episode_seed_, ++move_);
  if (greedy) o.dirichlet_fraction = 0.0;
  return o;
}

search::GumbelOptions Agent::next_gumbel_options(bool greedy) {
  search::GumbelOptions o = options_.gumbel;
  o.seed = mix_seed(episode_seed_, ++move_);
  if (greedy) o.gumbel_scale = 0.0;
  return o;
}

Decision Agent::act(MuZeroNetworks& networks, const Vec& observation, double temperature) {
  if (!(temperature >= 0.0) || !std::isfinite(temperature))
    throw make_error("Agent::act: temperature = ", temperature, " must be finite and >= 0");
  const bool greedy = temperature == 0.0;
  if (options_.mode == ActingMode::Mcts)
    return decide(
        search::Puct(next_puct_options(greedy)).search_from_observation(networks, observation),
        temperature);
  if (options_.mode == ActingMode::Gumbel)
    return decide(search::GumbelSearch(next_gumbel_options(greedy))
                      .search_from_observation(networks, observation),
                  temperature);
  const std::uint64_t search_seed = mix_seed(episode_seed_, ++move_);
  search::SearchResult r;
  switch (options_.mode) {
    case ActingMode::Mcts:
    case ActingMode::Gumbel:
      break;  // above
    case ActingMode::Naive: {
      search::DepthSearchOptions o = options_.depth;
      o.seed = search_seed;
      if (greedy) o.epsilon = 0.0;
      r = search::DepthSearch(o).search_from_observation(networks, observation);
      break;
    }
    case ActingMode::Policy:
      r = search::PriorPolicy(search::PriorPolicyOptions{.temperature = 0.0, .seed = search_seed})
              .search_from_observation(networks, observation);
      break;
  }
  return decide(r, temperature);
}

Decision Agent::decide(const search::SearchResult& r, double temperature) {
  Decision d;
  d.root_value = r.root_value;
  if (options_.root_value_best && options_.mode == ActingMode::Mcts && !r.visit_counts.empty()) {
    const auto best = std::max_element(r.visit_counts.begin(), r.visit_counts.end());
    if (*best > 0)
      d.root_value = r.q_values[static_cast<std::size_t>(best - r.visit_counts.begin())];
  }
  d.policy = to_vec(r.policy);
  if (options_.mode == ActingMode::Mcts) {
    // Visit counts at the temperature (the root noise made the search explore).
    const std::vector<double> visits(r.visit_counts.begin(), r.visit_counts.end());
    d.action = sample_with_temperature(visits, temperature, rng_);
  } else if (options_.mode == ActingMode::Policy) {
    d.action = sample_with_temperature(r.policy, temperature, rng_);
  } else {
    // Gumbel explores by its Gumbel draw and the naive search by its own ε
    // (a random action with probability ε), not by temperature: their
    // backed-up values are returns, whose scale a temperature would have to
    // know.
    d.action = r.action;
  }
  return d;
}

void act_batch(std::span<Agent* const> agents, MuZeroNetworks& networks,
               std::span<const Vec> observations, std::span<const double> temperatures,
               std::vector<Decision>& out) {
  if (observations.size() != agents.size() || temperatures.size() != agents.size())
    throw make_error("act_batch: ", agents.size(), " agents, ", observations.size(),
                     " observations and ", temperatures.size(), " temperatures");
  out.resize(agents.size());
  if (agents.empty()) return;
  for (double t : temperatures)
    if (!(t >= 0.0) || !std::isfinite(t))
      throw make_error("act_batch: temperature = ", t, " must be finite and >= 0");
  const ActingMode mode = agents[0]->options_.mode;
  for (std::size_t i = 1; i < agents.size(); ++i)
    if (agents[i]->options_.mode != mode)
      throw make_error("act_batch: agent ", i, " acts by ",
                       acting_mode_name(agents[i]->options_.mode), ", agent 0 by ",
                       acting_mode_name(mode));
  // One agent, or a mode without a batched search: one act() after the other.
  if (agents.size() == 1 || (mode != ActingMode::Mcts && mode != ActingMode::Gumbel)) {
    for (std::size_t i = 0; i < agents.size(); ++i)
      out[i] = agents[i]->act(networks, observations[i], temperatures[i]);
    return;
  }
  std::vector<search::SearchResult> results;
  if (mode == ActingMode::Mcts) {
    std::vector<search::PuctOptions> options;
    options.reserve(agents.size());
    for (std::size_t i = 0; i < agents.size(); ++i)
      options.push_back(agents[i]->next_puct_options(temperatures[i] == 0.0));
    results =
        search::BatchedPuct(std::move(options)).search_from_observations(networks, observations);
  } else {
    std::vector<search::GumbelOptions> options;
    options.reserve(agents.size());
    for (std::size_t i = 0; i < agents.size(); ++i)
      options.push_back(agents[i]->next_gumbel_options(temperatures[i] == 0.0));
    results =
        search::BatchedGumbel(std::move(options)).search_from_observations(networks, observations);
  }
  for (std::size_t i = 0; i < agents.size(); ++i)
    out[i] = agents[i]->decide(results[i], temperatures[i]);
}

}  // namespace lookahead::muzero
