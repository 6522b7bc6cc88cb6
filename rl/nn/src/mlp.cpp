#include <lookahead/rl/nn/mlp.hpp>

#include <atomic>
#include <sstream>
#include <utility>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::nn {

int MlpSpec::output_size() const {
  int width = input_size;
  for (const LayerSpec& l : layers) {
    if (l.kind == LayerKind::Linear) width = l.size;
  }
  return width;
}

void MlpSpec::validate() const {
  if (input_size <= 0) throw make_error("MlpSpec: input_size = ", input_size, " must be > 0");
  if (layers.empty()) throw make_error("MlpSpec: no layers");
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const LayerSpec& l = layers[i];
    const std::string_view name = layer_kind_name(l.kind);
    if (name == "unknown")
      throw make_error("MlpSpec: layer ", i, " has unknown kind ",
                       static_cast<std::uint32_t>(l.kind));
    if (l.kind == LayerKind::Linear && l.size <= 0)
      throw make_error("MlpSpec: layer ", i, " (linear) size = ", l.size, " must be > 0");
  }
}

std::string MlpSpec::describe() const {
  std::ostringstream os;
  os << input_size;
  for (const LayerSpec& l : layers) {
    os << " -> " << layer_kind_name(l.kind);
    if (l.kind == LayerKind::Linear) os << ' ' << l.size;
  }
  return os.str();
}

namespace {

// "none" is only meaningful in the convenience builder, so it is not a layer kind.
bool append_activation(std::vector<LayerSpec>& layers, std::string_view name, int width,
                       const char* role) {
  if (name == "none") return false;
  if (name != "relu" && name != "tanh" && name != "elu")
    throw make_error("make_mlp_spec: unknown ", role, " '", name,
                     "' (known: relu, tanh, elu, none)");
  layers.push_back({layer_kind_from_name(name), width});
  return true;
}

}  // namespace

MlpSpec make_mlp_spec(const std::vector<int>& sizes, std::string_view hidden_activation,
                      std::string_view output_activation, bool layer_norm) {
  if (sizes.size() < 2)
    throw make_error("make_mlp_spec: need at least input and output sizes, got ", sizes.size());
  MlpSpec spec;
  spec.input_size = sizes.front();
  for (std::size_t i = 1; i < sizes.size(); ++i) {
    spec.layers.push_back({LayerKind::Linear, sizes[i]});
    const bool last = i + 1 == sizes.size();
    if (last) {
      append_activation(spec.layers, output_activation, sizes[i], "output activation");
    } else {
      if (layer_norm) spec.layers.push_back({LayerKind::LayerNorm, sizes[i]});
      append_activation(spec.layers, hidden_activation, sizes[i], "hidden activation");
    }
  }
  spec.validate();
  return spec;
}

std::uint64_t Mlp::next_parameter_stamp() {
  static std::atomic<std::uint64_t> counter{0};
  return counter.fetch_add(1, std::memory_order_relaxed) + 1;
}

Mlp::Mlp(MlpSpec spec, std::uint64_t seed)
    : spec_(std::move(spec)), stamp_(next_parameter_stamp()) {
  spec_.validate();
  build();
  Rng rng(seed);
  for (auto& layer : layers_) layer->initialize(rng);
}

Mlp::Mlp(const Mlp& other) : spec_(other.spec_), stamp_(other.stamp_) {
  build();
  params_ = other.params_;
  grads_ = other.grads_;
}

Mlp& Mlp::operator=(const Mlp& other) {
  if (this != &other) {
    Mlp copy(other);
    *this = std::move(copy);
  }
  return *this;
}

void Mlp::build() {
  layers_.clear();
  Eigen::Index width = spec_.input_size;
  for (std::size_t i = 0; i < spec_.layers.size(); ++i) {
    LayerSpec& l = spec_.layers[i];
    switch (l.kind) {
      case LayerKind::Linear: {
        // He keeps ReLU/ELU pre-activations at unit variance; Glorot suits
        // tanh and linear outputs.
        Init init = Init::Glorot;
        for (std::size_t j = i + 1; j < spec_.layers.size(); ++j) {
          const LayerKind next = spec_.layers[j].kind;
          if (next == LayerKind::LayerNorm) continue;
          if (next == LayerKind::Relu || next == LayerKind::Elu) init = Init::He;
          break;
        }
        layers_.push_back(std::make_unique<Linear>(width, l.size, init));
        width = l.size;
        break;
      }
      case LayerKind::Relu:
        layers_.push_back(std::make_unique<Relu>(width));
        break;
      case LayerKind::Tanh:
        layers_.push_back(std::make_unique<Tanh>(width));
        break;
      case LayerKind::Elu:
        layers_.push_back(std::make_unique<Elu>(width));
        break;
      case LayerKind::LayerNorm:
        layers_.push_back(std::make_unique<LayerNorm>(width));
        break;
    }
    l.size = static_cast<int>(width);
  }
  Eigen::Index total = 0;
  for (const auto& layer : layers_) total += layer->num_parameters();
  params_ = Vec::Zero(total);
  grads_ = Vec::Zero(total);
  Eigen::Index offset = 0;
  for (auto& layer : layers_) {
    layer->bind(params_.data() + offset, grads_.data() + offset);
    offset += layer->num_parameters();
  }
}

const Mat& Mlp::forward(const Eigen::Ref<const Mat>& x) {
  if (x.rows() != spec_.input_size)
    throw make_error("Mlp::forward: input has ", x.rows(), " rows, network ", spec_.describe(),
                     " expects ", spec_.input_size);
  input_ = x;
  const Mat* h = &input_;
  for (auto& layer : layers_) h = &layer->forward(*h);
  return *h;
}

const Mat& Mlp::backward(const Eigen::Ref<const Mat>& dy) {
  const Mat& out = layers_.back()->output();
  if (dy.rows() != out.rows() || dy.cols() != out.cols() || out.cols() != input_.cols())
    throw make_error("Mlp::backward: output gradient is ", dy.rows(), " x ", dy.cols(),
                     ", last forward produced ", out.rows(), " x ", out.cols());
  const Eigen::Ref<const Mat>* g = &dy;
  // Each layer's input is the previous layer's cached output (or X for the first).
  const Mat* grad = nullptr;
  for (std::size_t i = layers_.size(); i-- > 0;) {
    const Mat& x = i == 0 ? input_ : layers_[i - 1]->output();
    grad = grad == nullptr ? &layers_[i]->backward(x, *g) : &layers_[i]->backward(x, *grad);
  }
  return *grad;
}

void Mlp::swap_cache(ForwardCache& cache) {
  input_.swap(cache.input);
  cache.layers.resize(layers_.size());
  for (std::size_t i = 0; i < layers_.size(); ++i) layers_[i]->swap_cache(cache.layers[i]);
}

void Mlp::set_parameters(const Eigen::Ref<const Vec>& values) {
  if (values.size() != params_.size())
    throw make_error("Mlp::set_parameters: got ", values.size(), " values, network ",
                     spec_.describe(), " has ", params_.size(), " parameters");
  params_ = values;
  stamp_ = next_parameter_stamp();
}

}  // namespace lookahead::nn
