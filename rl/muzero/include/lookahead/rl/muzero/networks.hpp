#pragma once
/// \file
/// MuZero's three networks (Schrittwieser et al. 2020) as MLPs from rl/nn:
///   representation h: observation (stack) -> latent state,
///   dynamics       g: (latent, one-hot action) -> (reward, next latent),
///   prediction     f: latent -> (policy logits, value),
/// every latent min-max scaled to [0, 1] per sample. Value and reward heads
/// are scalars or categorical (logits over the two-hot support of h(x)).
/// The networks are also a search::SearchModel, so Puct can plan with them.
///
/// With chance_outcomes = C > 0 they are Stochastic MuZero's (Antonoglou et
/// al. 2022): a transition is split at an afterstate,
///   afterstate dynamics   φ: (latent, one-hot action) -> afterstate,
///   afterstate prediction ψ: afterstate -> (σ logits over C outcomes, Q),
///   dynamics              g: (afterstate, one-hot outcome) -> (reward, next latent),
/// and an encoder e: [observation before; observation after] (stacks) -> C
/// logits names the outcome that happened (the one-hot of its argmax) for
/// training (the paper's e(o_{<=t+1}), cut to the transition's two ends);
/// the search asks σ.
///
/// Batch convention (as in rl/nn): one column per sample.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <lookahead/dynamics/types.hpp>
#include <lookahead/rl/nn/evaluator.hpp>
#include <lookahead/rl/nn/losses.hpp>
#include <lookahead/rl/nn/mlp.hpp>
#include <lookahead/rl/search/search_model.hpp>

namespace lookahead::muzero {

namespace detail {
class SearchEngine;  // the search inferences' evaluators and latents (networks.cpp)
struct SearchEngineDeleter {
  void operator()(SearchEngine* engine) const;
};
}  // namespace detail

/// The hidden activation of the three networks.
enum class Activation { Relu, Elu, Tanh };
/// "relu", "elu" or "tanh": rl/nn's layer names, also the checkpoint's record.
std::string to_string(Activation activation);
/// The names of to_string; otherwise throws Error "<field> = '<text>' (known:
/// relu, elu, tanh)".
Activation parse_activation(const std::string& text, const std::string& field);

/// The largest MuZeroNetworksOptions::chance_outcomes.
inline constexpr int kMaxChanceOutcomes = 64;

/// Sizes and heads of the three networks.
struct MuZeroNetworksOptions {
  /// Length of the representation's input (a stack of frames counts all of them; > 0).
  int observation_size = 0;
  /// Size of the discrete action set (>= 1).
  int num_actions = 0;
  /// Width of the latent state (>= 2: min-max scaling needs two features).
  int latent_size = 16;
  /// Hidden widths of each network (each > 0; may be empty for a linear map).
  std::vector<int> representation_hidden{64};
  std::vector<int> dynamics_hidden{64};
  std::vector<int> prediction_hidden{64};
  Activation activation = Activation::Elu;  ///< of every hidden layer
  /// LayerNorm before each hidden activation.
  bool layer_norm = false;
  /// 0: a scalar value head; S >= 1: 2S + 1 logits on the support of h(value).
  int value_support = 0;
  /// As value_support, for the reward head of the dynamics network.
  int reward_support = 0;
  /// eps of h(x) = sign(x)(sqrt(|x| + 1) - 1) + eps x for the categorical heads (> 0).
  double support_epsilon = 0.001;
  /// 0: deterministic dynamics (MuZero). 1..kMaxChanceOutcomes: Stochastic
  /// MuZero with that many chance outcomes per afterstate; φ takes
  /// dynamics_hidden, ψ prediction_hidden and the encoder
  /// representation_hidden.
  int chance_outcomes = 0;
  /// Seeds the parameter initialisation (each network from its own derived seed).
  std::uint64_t seed = 0;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// Min-max scaling of each column to [0, 1]: (x - min) / (max - min). Below a
/// range of kMinMaxRange the denominator is held at kMinMaxRange, so an
/// (almost) constant latent does not blow up to rounding noise.
inline constexpr double kMinMaxRange = 1e-5;
Mat min_max_scale(const Eigen::Ref<const Mat>& x);
/// dL/dx of min_max_scale at `x` given dL/ds (same shape). The column's
/// first minimum and first maximum carry the gradient of the range.
Mat min_max_scale_backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& ds);

/// The three networks and their forward passes. Not thread-safe (the MLPs
/// cache their last forward, and the search arena is shared): one per thread.
///
/// Two faces: represent/dynamics/predict are training's forward passes (they
/// keep what backward needs); the SearchModel inferences evaluate forward
/// only, in batches (one matrix product per layer for all leaves of a
/// recurrent_inference_batch), without allocating once warm, in the search
/// precision. In float64 (the default) they return exactly the numbers of
/// the training passes.
class MuZeroNetworks final : public search::SearchModel {
 public:
  /// Error if the options are invalid.
  explicit MuZeroNetworks(MuZeroNetworksOptions options);
  ~MuZeroNetworks() override;
  MuZeroNetworks(const MuZeroNetworks& other);
  MuZeroNetworks& operator=(const MuZeroNetworks& other);
  MuZeroNetworks(MuZeroNetworks&&) noexcept;
  MuZeroNetworks& operator=(MuZeroNetworks&&) noexcept;

  /// The arithmetic of the search inferences; changing it ends the current
  /// search (its state handles become invalid). float32 evaluates a float
  /// copy of the weights, refreshed when they change.
  void set_search_precision(nn::Precision precision);
  nn::Precision search_precision() const;

  const MuZeroNetworksOptions& options() const { return options_; }
  int observation_size() const { return options_.observation_size; }
  int latent_size() const { return options_.latent_size; }
  int num_actions() const override { return options_.num_actions; }
  /// chance_outcomes (0: deterministic dynamics).
  int num_chance_outcomes() const override { return options_.chance_outcomes; }
  bool stochastic() const { return options_.chance_outcomes > 0; }
  /// Rows of the value head: 1 (scalar) or 2S + 1 (categorical).
  int value_outputs() const;
  /// Rows of the reward head: 1 (scalar) or 2S + 1 (categorical).
  int reward_outputs() const;

  /// Latents s = scale(h(observations)) (latent_size x batch).
  Mat represent(const Eigen::Ref<const Mat>& observations);
  /// [latent; one-hot(action)] per column: the dynamics network's input.
  /// Error on an action outside [0, num_actions()) or mismatched sizes.
  Mat dynamics_input(const Eigen::Ref<const Mat>& latents, const Eigen::VectorXi& actions) const;
  struct DynamicsOutput {
    Mat reward;  ///< reward head output (reward_outputs() x batch)
    Mat latent;  ///< the scaled next latent (latent_size x batch)
  };
  /// One step of the learned model for a batch of latents and actions
  /// (Error for stochastic networks: afterstate() then chance_dynamics()).
  DynamicsOutput dynamics(const Eigen::Ref<const Mat>& latents, const Eigen::VectorXi& actions);

  // Stochastic networks only (Error otherwise).
  /// Afterstates scale(φ([latent; one-hot action])) (latent_size x batch).
  Mat afterstate(const Eigen::Ref<const Mat>& latents, const Eigen::VectorXi& actions);
  struct AfterstateOutput {
    Mat chance_logits;  ///< σ's logits, chance_outcomes x batch
    Mat value;          ///< Q head output (value_outputs() x batch)
  };
  AfterstateOutput predict_afterstate(const Eigen::Ref<const Mat>& afterstates);
  /// [afterstate; outcome rows] per column: g's input; `outcomes` is a
  /// chance_outcomes x batch matrix (one-hot codes, or any weights).
  Mat chance_input(const Eigen::Ref<const Mat>& afterstates,
                   const Eigen::Ref<const Mat>& outcomes) const;
  /// g on afterstates and one-hot outcome codes.
  DynamicsOutput chance_dynamics(const Eigen::Ref<const Mat>& afterstates,
                                 const Eigen::VectorXi& outcomes);
  /// The encoder's logits (chance_outcomes x batch) for transitions, each
  /// column [observation before; observation after] (2 observation_size rows).
  Mat encoder_logits(const Eigen::Ref<const Mat>& transitions);
  /// The outcome each transition is encoded as: argmax of its logits (the first on ties).
  Eigen::VectorXi encode(const Eigen::Ref<const Mat>& transitions);
  struct PredictionOutput {
    Mat policy_logits;  ///< num_actions x batch
    Mat value;          ///< value head output (value_outputs() x batch)
  };
  PredictionOutput predict(const Eigen::Ref<const Mat>& latents);

  /// Scalars from a value head's output (identity, or h^-1 of the expectation).
  Vec decode_value(const Eigen::Ref<const Mat>& value_output) const;
  /// Scalars from a reward head's output.
  Vec decode_reward(const Eigen::Ref<const Mat>& reward_output) const;
  /// The supports of the categorical heads (meaningless for scalar heads).
  nn::CategoricalSupport value_support() const;
  nn::CategoricalSupport reward_support() const;

  /// The raw networks: their parameters and gradients are what training updates.
  /// The dynamics network's output is [raw next latent; reward head]; its
  /// input [latent; one-hot action], or [afterstate; outcome] when stochastic.
  nn::Mlp& representation() { return representation_; }
  nn::Mlp& dynamics_net() { return dynamics_; }
  nn::Mlp& prediction() { return prediction_; }
  const nn::Mlp& representation() const { return representation_; }
  const nn::Mlp& dynamics_net() const { return dynamics_; }
  const nn::Mlp& prediction() const { return prediction_; }
  /// φ (output: the raw afterstate), ψ (output: [σ logits; Q head]) and the
  /// encoder (output: logits); Error for deterministic networks.
  nn::Mlp& afterstate_dynamics();
  nn::Mlp& afterstate_prediction();
  nn::Mlp& encoder();
  const nn::Mlp& afterstate_dynamics() const;
  const nn::Mlp& afterstate_prediction() const;
  const nn::Mlp& encoder() const;
  /// Every network training updates: h, g, f, then φ, ψ, e when stochastic.
  /// parts()[kCoreParts..] are the stochastic model's.
  static constexpr std::size_t kCoreParts = 3;
  std::vector<nn::Mlp*> parts();
  std::vector<const nn::Mlp*> parts() const;
  /// Their names in the same order ("representation", "dynamics",
  /// "prediction", "afterstate dynamics", "afterstate prediction", "encoder").
  static const char* part_name(std::size_t index);
  /// Every parameter of the networks in one vector (h, g, f[, φ, ψ, e]), and back.
  Vec all_parameters() const;
  void set_all_parameters(const Eigen::Ref<const Vec>& values);
  Eigen::Index num_parameters() const;

  // search::SearchModel: the learned model never reports a terminal state;
  // states are latents kept in an arena that begin_search() empties.
  std::string name() const override;
  void begin_search() override;
  void initial_inference_from_observation(const Vec& observation, search::Inference& out) override;
  void recurrent_inference(search::StateHandle state, int action, search::Inference& out) override;
  void recurrent_inference_batch(std::span<const search::StateHandle> states,
                                 std::span<const int> actions,
                                 std::span<search::Inference> out) override;
  void initial_inference_batch(std::span<const Vec> observations,
                               std::span<search::Inference> out) override;
  using search::SearchModel::initial_inference_batch;

 private:
  MuZeroNetworksOptions options_;
  nn::Mlp representation_;
  nn::Mlp dynamics_;
  nn::Mlp prediction_;
  std::optional<nn::Mlp> afterstate_dynamics_, afterstate_prediction_, encoder_;
  std::unique_ptr<detail::SearchEngine, detail::SearchEngineDeleter> engine_;
};

}  // namespace lookahead::muzero
