#pragma once
// A deterministic learned-model stand-in: every state is a 64-bit hash of
// its action path, and reward, value and prior are fixed functions of that
// hash. Its answers do not depend on the order of calls, so a batched search
// and separate searches must agree exactly.

#include <cstdint>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/search_model.hpp>

namespace lookahead::search::test {

class HashModel final : public SearchModel {
 public:
  explicit HashModel(int num_actions = 3) : num_actions_(num_actions) {}
  std::string name() const override { return "HashModel"; }
  int num_actions() const override { return num_actions_; }
  void begin_search() override { arena_.clear(); }
  void initial_inference_from_observation(const Vec& observation, Inference& out) override {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (Eigen::Index i = 0; i < observation.size(); ++i)
      h = mix(h ^ static_cast<std::uint64_t>(observation(i) * 1e6 + 7));
    fill(h, 0.0, out);
  }
  void recurrent_inference(StateHandle state, int action, Inference& out) override {
    if (state < 0 || static_cast<std::size_t>(state) >= arena_.size())
      throw make_error("HashModel: state ", state, " is not in the arena");
    const std::uint64_t h = mix(arena_[static_cast<std::size_t>(state)] + 31 * (action + 1));
    fill(h, unit(h >> 3) - 0.3, out);
  }
  void recurrent_inference_batch(std::span<const StateHandle> states, std::span<const int> actions,
                                 std::span<Inference> out) override {
    ++batch_calls_;
    SearchModel::recurrent_inference_batch(states, actions, out);
  }
  int batch_calls() const { return batch_calls_; }
  int arena_size() const { return static_cast<int>(arena_.size()); }

 private:
  static std::uint64_t mix(std::uint64_t x) {
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ULL;
    x ^= x >> 33;
    return x;
  }
  static double unit(std::uint64_t x) { return static_cast<double>(x % 1000003) / 1000003.0; }
  void fill(std::uint64_t h, double reward, Inference& out) {
    arena_.push_back(h);
    out.state = static_cast<StateHandle>(arena_.size() - 1);
    out.reward = reward;
    out.terminal = false;
    out.value = 2.0 * unit(mix(h + 1)) - 1.0;
    out.prior.resize(static_cast<std::size_t>(num_actions_));
    double sum = 0.0;
    for (int a = 0; a < num_actions_; ++a) {
      const double p = 0.1 + unit(mix(h + 100 + static_cast<std::uint64_t>(a)));
      out.prior[static_cast<std::size_t>(a)] = p;
      sum += p;
    }
    for (double& p : out.prior) p /= sum;
  }

  int num_actions_;
  std::vector<std::uint64_t> arena_;
  int batch_calls_ = 0;
};

}  // namespace lookahead::search::test
