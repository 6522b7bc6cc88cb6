#pragma once
/// \file
/// SearchModel: the face a tree search calls. Initial inference turns the
/// root (an environment, or only its observation) into a state handle, a
/// value and a policy prior; recurrent inference turns (state, action) into
/// the reward, the next state, whether the episode ended there, its value and
/// its prior. A true simulator with rollouts (SimulatorModel) and a learned
/// MuZero model both implement it.
///
/// A stochastic model (Stochastic MuZero, Antonoglou et al. 2022) answers
/// recurrent_inference(state, action) with an *afterstate*, a chance node:
/// Inference::chance is set, `prior` is the distribution σ over the model's
/// num_chance_outcomes() outcomes and `value` is Q(state, action); the
/// afterstate's recurrent_inference(afterstate, outcome) is then the decision
/// state the outcome leads to, with the transition's reward.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/types.hpp>

namespace lookahead::search {

/// Index of a state in the model's per-search arena: copying it is free, and
/// it stays valid until the next `SearchModel::begin_search()`.
using StateHandle = std::int32_t;

/// What one inference returns. Searches reuse one Inference for every call, so
/// `prior` keeps its capacity and the hot loop does not allocate for it.
struct Inference {
  StateHandle state = -1;
  /// Reward of the transition into `state` (0 for initial inference).
  double reward = 0.0;
  /// The episode ends in `state` (terminated or truncated): it has no
  /// actions and `value` is 0.
  bool terminal = false;
  /// Estimate of the discounted return from `state` onwards.
  double value = 0.0;
  /// Policy prior over the num_actions() actions (non-negative, sums to 1);
  /// for a chance node the outcome distribution over num_chance_outcomes().
  std::vector<double> prior;
  /// `state` is an afterstate (only from a model with num_chance_outcomes()
  /// > 0): its reward is 0, it is not terminal, and its children are outcomes.
  bool chance = false;
};

/// The model a search plans with. Not thread-safe: one model per search thread.
class SearchModel {
 public:
  virtual ~SearchModel() = default;

  /// For messages, e.g. "SimulatorModel(CartPole-v1)".
  virtual std::string name() const = 0;
  /// Size of the discrete action set; every decision prior has this length.
  virtual int num_actions() const = 0;
  /// Outcomes of a chance node (0, the default: a deterministic model, whose
  /// inferences are never chance nodes).
  virtual int num_chance_outcomes() const { return 0; }
  /// Forgets every state of the previous search; a search calls it first.
  virtual void begin_search() = 0;
  /// Root inference from the acting environment. The default reads only the
  /// observation, which is all a learned model may use.
  virtual void initial_inference(const Environment& root, Inference& out) {
    initial_inference_from_observation(root.observation(), out);
  }
  /// Root inference from an observation alone (e.g. a replayed one). The
  /// default throws Error: a simulator needs the full environment.
  virtual void initial_inference_from_observation(const Vec& observation, Inference& out);
  /// Transition from `state` by `action` (in [0, num_actions())).
  virtual void recurrent_inference(StateHandle state, int action, Inference& out) = 0;

  /// Recurrent inference for many (state, action) pairs at once, e.g. the
  /// leaves of several trees searched together; out[i] answers
  /// (states[i], actions[i]). A model whose inference batches (a network)
  /// overrides it; the default calls recurrent_inference in order, so any
  /// model works. The spans have equal sizes (Error otherwise).
  virtual void recurrent_inference_batch(std::span<const StateHandle> states,
                                         std::span<const int> actions, std::span<Inference> out);
  /// Initial inference for many observations at once (same contract; the
  /// default calls initial_inference_from_observation in order).
  virtual void initial_inference_batch(std::span<const Vec> observations, std::span<Inference> out);
  /// Initial inference for many acting environments at once (the default
  /// calls initial_inference in order).
  virtual void initial_inference_batch(std::span<const Environment* const> roots,
                                       std::span<Inference> out);

  /// True when `state` (a handle of this model, possibly from an earlier
  /// search that was not followed by begin_search()) is exactly the state
  /// `root` is in, so a search may keep the subtree below it. The default,
  /// for models that cannot tell (a learned model), is false.
  virtual bool same_state(StateHandle /*state*/, const Environment& /*root*/) const {
    return false;
  }
};

/// Throws Error naming `model` when an inference is malformed: a non-finite
/// reward or value, or a prior of the wrong size (num_actions(), or
/// num_chance_outcomes() for a chance node), with a negative or non-finite
/// entry, or summing to 0; a chance node from a deterministic model, or one
/// with a reward or marked terminal. Renormalises the prior to sum 1.
void check_inference(const SearchModel& model, Inference& inference);

/// Throws Error when `model` has chance outcomes: `search` (e.g. "Gumbel")
/// plans over deterministic models only, and pUCT is the search that
/// handles chance nodes.
void require_deterministic(const SearchModel& model, const char* search);

}  // namespace lookahead::search
