#include <lookahead/rl/muzero/networks.hpp>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/kernels.hpp>
#include <lookahead/rl/nn/losses.hpp>

namespace lookahead::muzero {

namespace {

void check_hidden(const char* field, const std::vector<int>& hidden) {
  for (std::size_t i = 0; i < hidden.size(); ++i)
    if (hidden[i] <= 0)
      throw make_error("MuZeroNetworksOptions: ", field, "[", i, "] = ", hidden[i], " must be > 0");
}

std::unique_ptr<detail::SearchEngine> make_engine(nn::Precision precision);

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
      engine_(make_engine(nn::Precision::Float64).release()) {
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

namespace detail {

// The search face of MuZeroNetworks: forward-only evaluators of the three
// networks, the latents of the current search (one column per state handle)
// and the batch buffers, all kept between calls.
class SearchEngine {
 public:
  virtual ~SearchEngine() = default;
  virtual std::unique_ptr<SearchEngine> clone() const = 0;
  virtual nn::Precision precision() const = 0;
  virtual void begin() = 0;
  virtual void initial(const MuZeroNetworks& net, std::span<const Vec> observations,
                       std::span<search::Inference> out) = 0;
  virtual void recurrent(const MuZeroNetworks& net, std::span<const search::StateHandle> states,
                         std::span<const int> actions, std::span<search::Inference> out) = 0;
};

void SearchEngineDeleter::operator()(SearchEngine* engine) const {
  delete engine;
}

}  // namespace detail

namespace {

template <class S>
class Engine final : public detail::SearchEngine {
 public:
  using Matrix = nn::kernels::Matrix<S>;
  using Row = nn::kernels::RowVector<S>;

  std::unique_ptr<SearchEngine> clone() const override { return std::make_unique<Engine>(*this); }
  nn::Precision precision() const override {
    return std::is_same_v<S, float> ? nn::Precision::Float32 : nn::Precision::Float64;
  }
  void begin() override { used_ = 0; }

  void initial(const MuZeroNetworks& net, std::span<const Vec> observations,
               std::span<search::Inference> out) override {
    const auto batch = static_cast<Eigen::Index>(observations.size());
    observations_.resize(net.observation_size(), batch);
    for (Eigen::Index b = 0; b < batch; ++b) {
      const Vec& o = observations[static_cast<std::size_t>(b)];
      if (o.size() != net.observation_size())
        throw make_error(net.name(), ": observation has ", o.size(), " entries, expected ",
                         net.observation_size());
      observations_.col(b) = o.template cast<S>();
    }
    scale(h_.evaluate(net.representation(), observations_), latents_);
    for (search::Inference& o : out) o.reward = 0.0;
    predict_and_store(net, out);
  }

  void recurrent(const MuZeroNetworks& net, std::span<const search::StateHandle> states,
                 std::span<const int> actions, std::span<search::Inference> out) override {
    if (net.stochastic()) {
      stochastic_recurrent(net, states, actions, out);
      return;
    }
    const auto batch = static_cast<Eigen::Index>(states.size());
    const Eigen::Index latent = net.latent_size();
    input_.resize(latent + net.num_actions(), batch);
    input_.bottomRows(net.num_actions()).setZero();
    for (Eigen::Index b = 0; b < batch; ++b) {
      const search::StateHandle s = states[static_cast<std::size_t>(b)];
      if (s < 0 || s >= used_)
        throw make_error(net.name(), ": state ", s, " is not in this search (", used_, " states)");
      const int a = actions[static_cast<std::size_t>(b)];
      if (a < 0 || a >= net.num_actions())
        throw make_error("MuZeroNetworks: action ", a, " outside [0, ", net.num_actions(), ")");
      input_.col(b).head(latent) = arena_.col(s);
      input_(latent + a, b) = S(1);
    }
    const Matrix& raw = g_.evaluate(net.dynamics_net(), input_);
    scale(raw.topRows(latent), latents_);
    for (Eigen::Index b = 0; b < batch; ++b)
      out[static_cast<std::size_t>(b)].reward =
          decode(raw.col(b).tail(net.reward_outputs()), net.reward_support());
    predict_and_store(net, out);
  }

 private:
  // A stochastic model's leaves: decision states go through φ and ψ to
  // afterstates (chance nodes), afterstates through g and f to decision
  // states; each group in one batch, afterstates first.
  void stochastic_recurrent(const MuZeroNetworks& net, std::span<const search::StateHandle> states,
                            std::span<const int> actions, std::span<search::Inference> out) {
    const Eigen::Index latent = net.latent_size();
    const int num_actions = net.num_actions();
    const int outcomes = net.num_chance_outcomes();
    decisions_.clear();
    afterstates_.clear();
    for (std::size_t i = 0; i < states.size(); ++i) {
      const search::StateHandle s = states[i];
      if (s < 0 || s >= used_)
        throw make_error(net.name(), ": state ", s, " is not in this search (", used_, " states)");
      const bool after = afterstate_[static_cast<std::size_t>(s)] != 0;
      const int limit = after ? outcomes : num_actions;
      if (actions[i] < 0 || actions[i] >= limit)
        throw make_error("MuZeroNetworks: ", after ? "outcome " : "action ", actions[i],
                         " outside [0, ", limit, ")");
      (after ? afterstates_ : decisions_).push_back(i);
    }
    const auto gather = [&](const std::vector<std::size_t>& group, int width) {
      input_.resize(latent + width, static_cast<Eigen::Index>(group.size()));
      input_.bottomRows(width).setZero();
      for (std::size_t j = 0; j < group.size(); ++j) {
        const auto b = static_cast<Eigen::Index>(j);
        input_.col(b).head(latent) = arena_.col(states[group[j]]);
        input_(latent + actions[group[j]], b) = S(1);
      }
    };
    if (!decisions_.empty()) {
      gather(decisions_, num_actions);
      scale(phi_.evaluate(net.afterstate_dynamics(), input_), latents_);
      const Matrix& p = psi_.evaluate(net.afterstate_prediction(), latents_);
      reserve(latents_.cols());
      for (std::size_t j = 0; j < decisions_.size(); ++j) {
        const auto b = static_cast<Eigen::Index>(j);
        search::Inference& o = out[decisions_[j]];
        o.state = store(latents_.col(b), true);
        o.reward = 0.0;
        o.terminal = false;
        o.chance = true;
        o.value = decode(p.col(b).tail(net.value_outputs()), net.value_support());
        fill_prior(p.col(b).head(outcomes), o);
      }
    }
    if (!afterstates_.empty()) {
      gather(afterstates_, outcomes);
      const Matrix& raw = g_.evaluate(net.dynamics_net(), input_);
      scale(raw.topRows(latent), latents_);
      for (std::size_t j = 0; j < afterstates_.size(); ++j)
        out[afterstates_[j]].reward = decode(
            raw.col(static_cast<Eigen::Index>(j)).tail(net.reward_outputs()), net.reward_support());
      predict_and_store(net, out, &afterstates_);
    }
  }

  void reserve(Eigen::Index batch) {
    if (used_ + batch > arena_.cols()) {
      arena_.conservativeResize(latents_.rows(),
                                std::max<Eigen::Index>(2 * arena_.cols(), used_ + batch + 64));
      afterstate_.resize(static_cast<std::size_t>(arena_.cols()), 0);
    }
  }

  search::StateHandle store(const Eigen::Ref<const Matrix>& latent, bool afterstate) {
    arena_.col(used_) = latent;
    afterstate_[static_cast<std::size_t>(used_)] = afterstate ? 1 : 0;
    return static_cast<search::StateHandle>(used_++);
  }

  void fill_prior(const Eigen::Ref<const Matrix>& logits, search::Inference& o) {
    nn::kernels::softmax<S>(logits, prior_, max_, sum_);
    o.prior.resize(static_cast<std::size_t>(logits.rows()));
    for (Eigen::Index a = 0; a < logits.rows(); ++a)
      o.prior[static_cast<std::size_t>(a)] = static_cast<double>(prior_(a, 0));
  }

  // min_max_scale, column by column, into `s`.
  static void scale(const Eigen::Ref<const Matrix>& x, Matrix& s) {
    s.resize(x.rows(), x.cols());
    for (Eigen::Index b = 0; b < x.cols(); ++b) {
      const S lo = x.col(b).minCoeff();
      const S range = std::fmax(x.col(b).maxCoeff() - lo, static_cast<S>(kMinMaxRange));
      s.col(b) = (x.col(b).array() - lo) / range;
    }
  }

  // A head's scalar: the output itself, or h^-1 of the expectation of the
  // softmax over the support (CategoricalSupport::decode_logits).
  double decode(const Eigen::Ref<const Matrix>& head, const nn::CategoricalSupport& support) {
    if (support.support_size == 0) return static_cast<double>(head(0, 0));
    nn::kernels::softmax<S>(head, probabilities_, max_, sum_);
    double expectation = 0.0;
    if constexpr (std::is_same_v<S, double>) {
      expectation = nn::two_hot_to_scalar(probabilities_.col(0), support.support_size);
    } else {
      for (Eigen::Index i = 0; i < probabilities_.rows(); ++i)
        expectation += static_cast<double>(probabilities_(i, 0)) *
                       static_cast<double>(i - support.support_size);
    }
    return nn::inverse_support_transform(expectation, support.epsilon);
  }

  // Prediction for latents_, which become the new (decision) states of
  // `out` — column b answers out[b], or out[(*which)[b]].
  void predict_and_store(const MuZeroNetworks& net, std::span<search::Inference> out,
                         const std::vector<std::size_t>* which = nullptr) {
    const Matrix& p = f_.evaluate(net.prediction(), latents_);
    const Eigen::Index batch = latents_.cols();
    reserve(batch);
    const int actions = net.num_actions();
    for (Eigen::Index b = 0; b < batch; ++b) {
      search::Inference& o =
          out[which ? (*which)[static_cast<std::size_t>(b)] : static_cast<std::size_t>(b)];
      o.state = store(latents_.col(b), false);
      o.terminal = false;
      o.chance = false;
      o.value = decode(p.col(b).tail(net.value_outputs()), net.value_support());
      fill_prior(p.col(b).head(actions), o);
    }
  }

  nn::MlpEvaluator<S> h_, g_, f_, phi_, psi_;
  Matrix arena_;  // latents of the current search, one column per state handle
  std::vector<unsigned char> afterstate_;             // per state handle: 1 for an afterstate
  std::vector<std::size_t> decisions_, afterstates_;  // a batch's leaves by their parent's kind
  Eigen::Index used_ = 0;
  Matrix observations_;  // the batch's representation input
  Matrix input_;         // the batch's dynamics input [latent; one-hot action]
  Matrix latents_;       // the batch's scaled latents
  Matrix probabilities_, prior_;
  Row max_, sum_;
};

std::unique_ptr<detail::SearchEngine> make_engine(nn::Precision precision) {
  if (precision == nn::Precision::Float32) return std::make_unique<Engine<float>>();
  return std::make_unique<Engine<double>>();
}

}  // namespace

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

void MuZeroNetworks::set_search_precision(nn::Precision precision) {
  if (precision != engine_->precision()) engine_.reset(make_engine(precision).release());
}

nn::Precision MuZeroNetworks::search_precision() const {
  return engine_->precision();
}

void MuZeroNetworks::begin_search() {
  engine_->begin();
}

void MuZeroNetworks::initial_inference_from_observation(const Vec& observation,
                                                        search::Inference& out) {
  engine_->initial(*this, std::span<const Vec>(&observation, 1),
                   std::span<search::Inference>(&out, 1));
}

void MuZeroNetworks::recurrent_inference(search::StateHandle state, int action,
                                         search::Inference& out) {
  engine_->recurrent(*this, std::span<const search::StateHandle>(&state, 1),
                     std::span<const int>(&action, 1), std::span<search::Inference>(&out, 1));
}

void MuZeroNetworks::recurrent_inference_batch(std::span<const search::StateHandle> states,
                                               std::span<const int> actions,
                                               std::span<search::Inference> out) {
  if (states.size() != out.size() || actions.size() != out.size())
    throw make_error(name(), ": recurrent_inference_batch has ", states.size(), " states and ",
                     actions.size(), " actions for ", out.size(), " outputs");
  engine_->recurrent(*this, states, actions, out);
}

void MuZeroNetworks::initial_inference_batch(std::span<const Vec> observations,
                                             std::span<search::Inference> out) {
  if (observations.size() != out.size())
    throw make_error(name(), ": initial_inference_batch has ", observations.size(),
                     " observations for ", out.size(), " outputs");
  engine_->initial(*this, observations, out);
}

}  // namespace lookahead::muzero
