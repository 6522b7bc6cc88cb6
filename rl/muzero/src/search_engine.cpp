// The search face of MuZeroNetworks: batched, forward-only inferences over a
// per-search arena of latents (decision states and, for a stochastic model,
// afterstates), in float64 or float32.
#include "search_engine.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/nn/kernels.hpp>
#include <lookahead/rl/nn/losses.hpp>

namespace lookahead::muzero {

namespace detail {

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

}  // namespace

namespace detail {

std::unique_ptr<SearchEngine> make_search_engine(nn::Precision precision) {
  if (precision == nn::Precision::Float32) return std::make_unique<Engine<float>>();
  return std::make_unique<Engine<double>>();
}

}  // namespace detail

void MuZeroNetworks::set_search_precision(nn::Precision precision) {
  if (precision != engine_->precision())
    engine_.reset(detail::make_search_engine(precision).release());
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
