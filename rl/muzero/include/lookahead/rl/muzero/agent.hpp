#pragma once
/// \file
/// The MuZero agent: chooses an action from a (stacked) observation by
/// planning with the learned model. Four ways to act, selectable by name:
/// pUCT search ("mcts"), Gumbel root search ("gumbel"), naive full-width
/// depth search ("naive") and the policy prior alone ("policy"). The move is
/// drawn with a temperature that follows a schedule over episodes or
/// training steps (e.g. 1.0 until episode 250, then lower).

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/dynamics/types.hpp>
#include <lookahead/rl/muzero/networks.hpp>
#include <lookahead/rl/search/depth_search.hpp>
#include <lookahead/rl/search/gumbel.hpp>
#include <lookahead/rl/search/puct.hpp>

namespace lookahead::muzero {

/// How the agent acts.
enum class ActingMode { Mcts, Gumbel, Naive, Policy };
/// "mcts", "gumbel", "naive", "policy".
std::string acting_mode_name(ActingMode mode);
/// The inverse of acting_mode_name; also accepts "puct" (Mcts), "depth"
/// (Naive) and "prior" (Policy). Error naming the value and the accepted names.
ActingMode parse_acting_mode(const std::string& name);
/// The names parse_acting_mode accepts first ("mcts", "gumbel", "naive", "policy").
std::vector<std::string> acting_mode_names();

/// A piecewise-constant temperature: `initial` before the first threshold,
/// then steps[i].second from steps[i].first on. Thresholds count episodes or
/// training steps, as `by` says, and must increase strictly.
struct TemperatureSchedule {
  enum class By { Episode, TrainingStep };
  By by = By::Episode;
  double initial = 1.0;
  std::vector<std::pair<std::int64_t, double>> steps;
  /// The temperature for the episode / training step counters (>= 0).
  double at(std::int64_t episode, std::int64_t training_step) const;
  /// Error naming the bad field: a negative or non-finite temperature, or
  /// thresholds that are negative or not strictly increasing.
  void validate() const;
  /// A fixed temperature.
  static TemperatureSchedule constant(double temperature);
};
/// "episode" or "training_step".
std::string schedule_by_name(TemperatureSchedule::By by);
/// The inverse of schedule_by_name; Error naming the value.
TemperatureSchedule::By parse_schedule_by(const std::string& name);

struct AgentOptions {
  ActingMode mode = ActingMode::Mcts;
  /// pUCT's options (Mcts). Its temperature and seed are ignored: the agent
  /// draws the move itself, and seeds every search from begin_episode's seed.
  /// The min-max floor of 1 (a step's reward on CartPole) keeps an untrained
  /// network's near-equal values from becoming a full preference: it solved
  /// CartPole-v1 on 17 of seeds 1-20 against plain min-max's 16, and the
  /// four seeds plain min-max stalls on (docs/rl.md, "The min-max floor").
  search::PuctOptions puct{.simulations = 50, .dirichlet_alpha = 0.25, .min_max_range = 1.0};
  /// Gumbel's options (Gumbel); gumbel_scale applies while exploring, a
  /// greedy move uses scale 0.
  search::GumbelOptions gumbel{
      .simulations = 16, .interior = search::GumbelInterior::Puct, .min_max_range = 1.0};
  /// Naive depth search (Naive); its epsilon applies while exploring only.
  search::DepthSearchOptions depth{.depth = 3};
  /// The root value an Mcts decision reports (what the replay stores and
  /// the n-step targets bootstrap from): false, MuZero's, the root's mean
  /// backed-up value over every simulation, exploring ones included; true,
  /// the Q of the most visited move (the first on ties), the value of the
  /// move the search prefers.
  bool root_value_best = false;
  /// Throws Error naming the bad field.
  void validate() const;
};

/// What the agent decided at one observation.
struct Decision {
  int action = 0;
  /// The search's root value (the model's value for Policy).
  double root_value = 0.0;
  /// The policy target: root visit distribution (Mcts), the improved policy
  /// (Gumbel), the greedy distribution over backed-up values (Naive), the
  /// prior (Policy).
  Vec policy;
};

/// Chooses actions. Every episode starts with begin_episode(seed), which
/// reseeds the searches and the move draw, so an episode's decisions depend
/// only on the networks, the observations and that seed (which is what lets
/// the trainer resume exactly without saving search state).
class Agent {
 public:
  /// Error if the options are invalid.
  explicit Agent(AgentOptions options);
  const AgentOptions& options() const { return options_; }

  /// Reseeds everything random in the agent.
  void begin_episode(std::uint64_t seed);
  /// Plans from `observation` (a stack the representation takes) with the
  /// networks' model and draws the action: argmax for temperature 0 (and no
  /// root noise or Gumbel sampling: the greedy evaluation move), else from
  /// the visits (or prior) raised to 1/temperature. Error for a negative
  /// temperature.
  Decision act(MuZeroNetworks& networks, const Vec& observation, double temperature);

 private:
  friend void act_batch(std::span<Agent* const> agents, MuZeroNetworks& networks,
                        std::span<const Vec> observations, std::span<const double> temperatures,
                        std::vector<Decision>& out);
  /// The options of this move's pUCT search (advances the move counter).
  search::PuctOptions next_puct_options(bool greedy);
  /// The options of this move's Gumbel search (advances the move counter).
  search::GumbelOptions next_gumbel_options(bool greedy);
  /// The move drawn from a search's result.
  Decision decide(const search::SearchResult& result, double temperature);

  AgentOptions options_;
  Rng rng_;
  std::uint64_t episode_seed_ = 0;
  std::uint64_t move_ = 0;
};

/// Acts for several episodes at once, each with its own agent: out[i] is
/// agents[i]'s decision at observations[i] with temperatures[i] (all agents
/// share one AgentOptions, networks and search precision). In "mcts" mode the
/// searches run together as one search::BatchedPuct (one
/// recurrent_inference_batch per simulation for all the trees), in "gumbel"
/// mode one search::BatchedGumbel; the other modes act one agent after the
/// other. All agents must act by the same mode. Each agent draws exactly what its
/// act() would; the decisions equal act()'s except for the rounding of the
/// batched inferences (a batch of one is act() itself). Error for mismatched
/// sizes or a negative temperature.
void act_batch(std::span<Agent* const> agents, MuZeroNetworks& networks,
               std::span<const Vec> observations, std::span<const double> temperatures,
               std::vector<Decision>& out);

/// Draws an index from weights^(1/temperature) (argmax, lowest index on ties,
/// for temperature 0). Error for no positive weight or a negative temperature.
int sample_with_temperature(const std::vector<double>& weights, double temperature, Rng& rng);

}  // namespace lookahead::muzero
