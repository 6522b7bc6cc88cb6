#include <lookahead/rl/muzero/networks.hpp>

#include <cmath>
#include <utility>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/losses.hpp>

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
      dynamics_(build(options_, options_.latent_size + options_.num_actions,
                      options_.dynamics_hidden,
                      options_.latent_size + head_rows(options_.reward_support), 1)),
      prediction_(build(options_, options_.latent_size, options_.prediction_hidden,
                        options_.num_actions + head_rows(options_.value_support), 2)) {}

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
  const Mat& out = dynamics_.forward(dynamics_input(latents, actions));
  return {out.bottomRows(reward_outputs()), min_max_scale(out.topRows(options_.latent_size))};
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
  return representation_.num_parameters() + dynamics_.num_parameters() +
         prediction_.num_parameters();
}

Vec MuZeroNetworks::all_parameters() const {
  Vec p(num_parameters());
  p << representation_.parameters(), dynamics_.parameters(), prediction_.parameters();
  return p;
}

void MuZeroNetworks::set_all_parameters(const Eigen::Ref<const Vec>& values) {
  if (values.size() != num_parameters())
    throw make_error("MuZeroNetworks: ", values.size(), " parameters given, expected ",
                     num_parameters());
  const Eigen::Index nh = representation_.num_parameters();
  const Eigen::Index ng = dynamics_.num_parameters();
  representation_.set_parameters(values.head(nh));
  dynamics_.set_parameters(values.segment(nh, ng));
  prediction_.set_parameters(values.tail(prediction_.num_parameters()));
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

search::StateHandle MuZeroNetworks::store(const Eigen::Ref<const Vec>& latent) {
  if (used_ == arena_.size()) arena_.emplace_back(latent.size());
  arena_[used_] = latent;
  return static_cast<search::StateHandle>(used_++);
}

void MuZeroNetworks::fill_prediction(const Eigen::Ref<const Vec>& latent, search::Inference& out) {
  const PredictionOutput p = predict(latent);
  out.value = decode_value(p.value)(0);
  const Mat prior = nn::softmax(p.policy_logits);
  out.prior.assign(prior.data(), prior.data() + prior.size());
  out.terminal = false;
}

void MuZeroNetworks::initial_inference_from_observation(const Vec& observation,
                                                        search::Inference& out) {
  if (observation.size() != options_.observation_size)
    throw make_error(name(), ": observation has ", observation.size(), " entries, expected ",
                     options_.observation_size);
  const Vec latent = represent(observation).col(0);
  out.state = store(latent);
  out.reward = 0.0;
  fill_prediction(latent, out);
}

void MuZeroNetworks::recurrent_inference(search::StateHandle state, int action,
                                         search::Inference& out) {
  if (state < 0 || static_cast<std::size_t>(state) >= used_)
    throw make_error(name(), ": state ", state, " is not in this search (", used_, " states)");
  Eigen::VectorXi a(1);
  a(0) = action;
  // Copy: the arena may grow (and move) when the next latent is stored.
  const Vec current = arena_[static_cast<std::size_t>(state)];
  const DynamicsOutput d = dynamics(current, a);
  out.reward = decode_reward(d.reward)(0);
  const Vec next = d.latent.col(0);
  out.state = store(next);
  fill_prediction(next, out);
}

}  // namespace lookahead::muzero
