#include <lookahead/rl/muzero/networks.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/losses.hpp>

#include "search_engine.hpp"

namespace lookahead::muzero {

namespace {

void check_hidden(const char* field, const std::vector<int>& hidden) {
  for (std::size_t i = 0; i < hidden.size(); ++i)
    if (hidden[i] <= 0)
      throw make_error("MuZeroNetworksOptions: ", field, "[", i, "] = ", hidden[i], " must be > 0");
}

int head_rows(int support) {
  return support == 0 ? 1 : 2 * support + 1;
}

// Each network gets its own seed so changing one architecture does not
// reshuffle the others' initial weights.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t which) {
  Rng rng(seed ^ (0x9e3779b97f4a7c15ULL * (which + 1)));
  return rng();
}

nn::Mlp build(const MuZeroNetworksOptions& o, int in, const std::vector<int>& hidden, int out,
              std::uint64_t which) {
  o.validate();
  std::vector<int> sizes{in};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(out);
  return nn::Mlp(nn::make_mlp_spec(sizes, to_string(o.activation), "none", o.layer_norm),
                 derive_seed(o.seed, which));
}

}  // namespace

std::string to_string(Activation activation) {
  switch (activation) {
    case Activation::Relu:
      return "relu";
    case Activation::Elu:
      return "elu";
    case Activation::Tanh:
      return "tanh";
  }
  return "unknown";
}

Activation parse_activation(const std::string& text, const std::string& field) {
  for (const Activation a : {Activation::Relu, Activation::Elu, Activation::Tanh})
    if (to_string(a) == text) return a;
  throw make_error(field, " = '", text, "' (known: relu, elu, tanh)");
}

void MuZeroNetworksOptions::validate() const {
  if (observation_size <= 0)
    throw make_error("MuZeroNetworksOptions: observation_size = ", observation_size,
                     " must be > 0");
  if (num_actions < 1)
    throw make_error("MuZeroNetworksOptions: num_actions = ", num_actions, " must be >= 1");
  if (latent_size < 2)
    throw make_error("MuZeroNetworksOptions: latent_size = ", latent_size, " must be >= 2");
  check_hidden("representation_hidden", representation_hidden);
  check_hidden("dynamics_hidden", dynamics_hidden);
  check_hidden("prediction_hidden", prediction_hidden);
  if (value_support < 0)
    throw make_error("MuZeroNetworksOptions: value_support = ", value_support, " must be >= 0");
  if (reward_support < 0)
    throw make_error("MuZeroNetworksOptions: reward_support = ", reward_support, " must be >= 0");
  if (!(support_epsilon > 0.0))
    throw make_error("MuZeroNetworksOptions: support_epsilon = ", support_epsilon, " must be > 0");
  if (chance_outcomes < 0 || chance_outcomes > kMaxChanceOutcomes)
    throw make_error("MuZeroNetworksOptions: chance_outcomes = ", chance_outcomes,
                     " must be in [0, ", kMaxChanceOutcomes, "] (0: deterministic dynamics)");
}

Mat min_max_scale(const Eigen::Ref<const Mat>& x) {
  Mat s(x.rows(), x.cols());
  for (Eigen::Index b = 0; b < x.cols(); ++b) {
    const double lo = x.col(b).minCoeff();
    const double range = std::fmax(x.col(b).maxCoeff() - lo, kMinMaxRange);
    s.col(b) = (x.col(b).array() - lo) / range;
  }
  return s;
}

Mat min_max_scale_backward(const Eigen::Ref<const Mat>& x, const Eigen::Ref<const Mat>& ds) {
  if (x.rows() != ds.rows() || x.cols() != ds.cols())
    throw make_error("min_max_scale_backward: x is ", x.rows(), " x ", x.cols(), ", ds is ",
                     ds.rows(), " x ", ds.cols());
  Mat dx(x.rows(), x.cols());
  for (Eigen::Index b = 0; b < x.cols(); ++b) {
    Eigen::Index imin = 0;
    Eigen::Index imax = 0;
    const double lo = x.col(b).minCoeff(&imin);
    const double hi = x.col(b).maxCoeff(&imax);
    const double raw_range = hi - lo;
    const double range = std::fmax(raw_range, kMinMaxRange);
    // s_i = (x_i - lo) / range: every x_i moves its own s_i; lo moves all of
    // them; hi moves them through the range only while the range is not held.
    dx.col(b) = ds.col(b) / range;
    const double sum_ds = ds.col(b).sum();
    dx(imin, b) -= sum_ds / range;
    if (raw_range > kMinMaxRange) {
      const double weighted = ds.col(b).dot((x.col(b).array() - lo).matrix()) / (range * range);
      dx(imax, b) -= weighted;
      dx(imin, b) += weighted;
    }
  }
  return dx;
}

MuZeroNetworks::MuZeroNetworks(MuZeroNetworksOptions options)
    : options_(std::move(options)),
      representation_(build(options_, options_.observation_size, options_.representation_hidden,
                            options_.latent_size, 0)),
      dynamics_(build(
          options_,
          options_.latent_size +
              (options_.chance_outcomes > 0 ? options_.chance_outcomes : options_.num_actions),
          options_.dynamics_hidden, options_.latent_size + head_rows(options_.reward_support), 1)),
      prediction_(build(options_, options_.latent_size, options_.prediction_hidden,
                        options_.num_actions + head_rows(options_.value_support), 2)),
      engine_(detail::make_search_engine(nn::Precision::Float64).release()) {
  if (options_.chance_outcomes == 0) return;
  const int c = options_.chance_outcomes;
  afterstate_dynamics_ = build(options_, options_.latent_size + options_.num_actions,
                               options_.dynamics_hidden, options_.latent_size, 3);
  afterstate_prediction_ = build(options_, options_.latent_size, options_.prediction_hidden,
                                 c + head_rows(options_.value_support), 4);
  encoder_ = build(options_, 2 * options_.observation_size, options_.representation_hidden, c, 5);
}

int MuZeroNetworks::value_outputs() const {
  return head_rows(options_.value_support);
}
int MuZeroNetworks::reward_outputs() const {
  return head_rows(options_.reward_support);
}

nn::CategoricalSupport MuZeroNetworks::value_support() const {
  return {.support_size = options_.value_support, .epsilon = options_.support_epsilon};
}
nn::CategoricalSupport MuZeroNetworks::reward_support() const {
  return {.support_size = options_.reward_support, .epsilon = options_.support_epsilon};
}

Mat MuZeroNetworks::represent(const Eigen::Ref<const Mat>& observations) {
  return min_max_scale(representation_.forward(observations));
}

Mat MuZeroNetworks::dynamics_input(const Eigen::Ref<const Mat>& latents,
                                   const Eigen::VectorXi& actions) const {
  if (latents.rows() != options_.latent_size)
    throw make_error("MuZeroNetworks: latent has ", latents.rows(), " rows, expected ",
                     options_.latent_size);
  if (actions.size() != latents.cols())
    throw make_error("MuZeroNetworks: ", actions.size(), " actions for a batch of ",
                     latents.cols());
  Mat in = Mat::Zero(options_.latent_size + options_.num_actions, latents.cols());
  in.topRows(options_.latent_size) = latents;
  for (Eigen::Index b = 0; b < actions.size(); ++b) {
    const int a = actions(b);
    if (a < 0 || a >= options_.num_actions)
      throw make_error("MuZeroNetworks: action ", a, " outside [0, ", options_.num_actions, ")");
    in(options_.latent_size + a, b) = 1.0;
  }
  return in;
}

MuZeroNetworks::DynamicsOutput MuZeroNetworks::dynamics(const Eigen::Ref<const Mat>& latents,
                                                        const Eigen::VectorXi& actions) {
  if (stochastic())
    throw make_error("MuZeroNetworks: dynamics() of a stochastic model (chance_outcomes = ",
                     options_.chance_outcomes,
                     "): its step is afterstate() then chance_dynamics()");
  const Mat& out = dynamics_.forward(dynamics_input(latents, actions));
  return {out.bottomRows(reward_outputs()), min_max_scale(out.topRows(options_.latent_size))};
}

Mat MuZeroNetworks::afterstate(const Eigen::Ref<const Mat>& latents,
                               const Eigen::VectorXi& actions) {
  return min_max_scale(afterstate_dynamics().forward(dynamics_input(latents, actions)));
}

MuZeroNetworks::AfterstateOutput MuZeroNetworks::predict_afterstate(
    const Eigen::Ref<const Mat>& afterstates) {
  const Mat& out = afterstate_prediction().forward(afterstates);
  return {out.topRows(options_.chance_outcomes), out.bottomRows(value_outputs())};
}

Mat MuZeroNetworks::chance_input(const Eigen::Ref<const Mat>& afterstates,
                                 const Eigen::Ref<const Mat>& outcomes) const {
  if (!stochastic()) throw make_error("MuZeroNetworks: chance_input() of a deterministic model");
  if (afterstates.rows() != options_.latent_size || outcomes.rows() != options_.chance_outcomes ||
      outcomes.cols() != afterstates.cols())
    throw make_error("MuZeroNetworks: chance_input of ", afterstates.rows(), " x ",
                     afterstates.cols(), " afterstates and ", outcomes.rows(), " x ",
                     outcomes.cols(), " outcomes (expected ", options_.latent_size, " and ",
                     options_.chance_outcomes, " rows, equal columns)");
  Mat in(options_.latent_size + options_.chance_outcomes, afterstates.cols());
  in.topRows(options_.latent_size) = afterstates;
  in.bottomRows(options_.chance_outcomes) = outcomes;
  return in;
}

MuZeroNetworks::DynamicsOutput MuZeroNetworks::chance_dynamics(
    const Eigen::Ref<const Mat>& afterstates, const Eigen::VectorXi& outcomes) {
  if (outcomes.size() != afterstates.cols())
    throw make_error("MuZeroNetworks: ", outcomes.size(), " outcomes for ", afterstates.cols(),
                     " afterstates");
  Mat codes = Mat::Zero(options_.chance_outcomes, afterstates.cols());
  for (Eigen::Index b = 0; b < outcomes.size(); ++b) {
    if (outcomes(b) < 0 || outcomes(b) >= options_.chance_outcomes)
      throw make_error("MuZeroNetworks: outcome ", outcomes(b), " outside [0, ",
                       options_.chance_outcomes, ")");
    codes(outcomes(b), b) = 1.0;
  }
  const Mat& out = dynamics_.forward(chance_input(afterstates, codes));
  return {out.bottomRows(reward_outputs()), min_max_scale(out.topRows(options_.latent_size))};
}

Mat MuZeroNetworks::encoder_logits(const Eigen::Ref<const Mat>& transitions) {
  return encoder().forward(transitions);
}

Eigen::VectorXi MuZeroNetworks::encode(const Eigen::Ref<const Mat>& transitions) {
  const Mat logits = encoder_logits(transitions);
  Eigen::VectorXi codes(logits.cols());
  for (Eigen::Index b = 0; b < logits.cols(); ++b) {
    Eigen::Index best = 0;
    logits.col(b).maxCoeff(&best);
    codes(b) = static_cast<int>(best);
  }
  return codes;
}

namespace {

template <class Net>
auto& present(Net& net, const char* which) {
  if (!net) throw make_error("MuZeroNetworks: no ", which, " network (chance_outcomes = 0)");
  return *net;
}

}  // namespace

nn::Mlp& MuZeroNetworks::afterstate_dynamics() {
  return present(afterstate_dynamics_, "afterstate dynamics");
}
nn::Mlp& MuZeroNetworks::afterstate_prediction() {
  return present(afterstate_prediction_, "afterstate prediction");
}
nn::Mlp& MuZeroNetworks::encoder() {
  return present(encoder_, "encoder");
}
const nn::Mlp& MuZeroNetworks::afterstate_dynamics() const {
  return present(afterstate_dynamics_, "afterstate dynamics");
}
const nn::Mlp& MuZeroNetworks::afterstate_prediction() const {
  return present(afterstate_prediction_, "afterstate prediction");
}
const nn::Mlp& MuZeroNetworks::encoder() const {
  return present(encoder_, "encoder");
}

std::vector<nn::Mlp*> MuZeroNetworks::parts() {
  std::vector<nn::Mlp*> p{&representation_, &dynamics_, &prediction_};
  if (stochastic())
    p.insert(p.end(), {&*afterstate_dynamics_, &*afterstate_prediction_, &*encoder_});
  return p;
}

std::vector<const nn::Mlp*> MuZeroNetworks::parts() const {
  std::vector<const nn::Mlp*> p{&representation_, &dynamics_, &prediction_};
  if (stochastic())
    p.insert(p.end(), {&*afterstate_dynamics_, &*afterstate_prediction_, &*encoder_});
  return p;
}

const char* MuZeroNetworks::part_name(std::size_t index) {
  static const char* const names[] = {
      "representation",        "dynamics", "prediction", "afterstate dynamics",
      "afterstate prediction", "encoder"};
  return index < std::size(names) ? names[index] : "unknown";
}

MuZeroNetworks::PredictionOutput MuZeroNetworks::predict(const Eigen::Ref<const Mat>& latents) {
  const Mat& out = prediction_.forward(latents);
  return {out.topRows(options_.num_actions), out.bottomRows(value_outputs())};
}

Vec MuZeroNetworks::decode_value(const Eigen::Ref<const Mat>& value_output) const {
  if (options_.value_support == 0) return value_output.row(0).transpose();
  return value_support().decode_logits(value_output);
}

Vec MuZeroNetworks::decode_reward(const Eigen::Ref<const Mat>& reward_output) const {
  if (options_.reward_support == 0) return reward_output.row(0).transpose();
  return reward_support().decode_logits(reward_output);
}

Eigen::Index MuZeroNetworks::num_parameters() const {
  Eigen::Index n = 0;
  for (const nn::Mlp* p : parts()) n += p->num_parameters();
  return n;
}

Vec MuZeroNetworks::all_parameters() const {
  Vec v(num_parameters());
  Eigen::Index at = 0;
  for (const nn::Mlp* p : parts()) {
    v.segment(at, p->num_parameters()) = p->parameters();
    at += p->num_parameters();
  }
  return v;
}

void MuZeroNetworks::set_all_parameters(const Eigen::Ref<const Vec>& values) {
  if (values.size() != num_parameters())
    throw make_error("MuZeroNetworks: ", values.size(), " parameters given, expected ",
                     num_parameters());
  Eigen::Index at = 0;
  for (nn::Mlp* p : parts()) {
    p->set_parameters(values.segment(at, p->num_parameters()));
    at += p->num_parameters();
  }
}

std::string MuZeroNetworks::name() const {
  std::string s = "MuZeroNetworks(obs ";
  s += std::to_string(options_.observation_size);
  s += ", latent ";
  s += std::to_string(options_.latent_size);
  s += ", actions ";
  s += std::to_string(options_.num_actions);
  s += ")";
  return s;
}

MuZeroNetworks::~MuZeroNetworks() = default;
MuZeroNetworks::MuZeroNetworks(MuZeroNetworks&&) noexcept = default;
MuZeroNetworks& MuZeroNetworks::operator=(MuZeroNetworks&&) noexcept = default;

MuZeroNetworks::MuZeroNetworks(const MuZeroNetworks& other)
    : search::SearchModel(other),
      options_(other.options_),
      representation_(other.representation_),
      dynamics_(other.dynamics_),
      prediction_(other.prediction_),
      afterstate_dynamics_(other.afterstate_dynamics_),
      afterstate_prediction_(other.afterstate_prediction_),
      encoder_(other.encoder_),
      engine_(other.engine_->clone().release()) {}

MuZeroNetworks& MuZeroNetworks::operator=(const MuZeroNetworks& other) {
  if (this != &other) {
    MuZeroNetworks copy(other);
    *this = std::move(copy);
  }
  return *this;
}

}  // namespace lookahead::muzero
