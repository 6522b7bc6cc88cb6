#pragma once
// A two-armed, depth-2 deterministic MDP with known values, as a SearchModel.
//
//   root --a0, r=0.0--> A --a0, r=0.9--> end      Q*(root, 0) = 0 + γ·0.9 = 0.81
//                         --a1, r=0.1--> end
//        --a1, r=0.2--> B --a0, r=0.4--> end      Q*(root, 1) = 0.2 + γ·0.5 = 0.65
//                         --a1, r=0.5--> end      (γ = 0.9)
//
// Random rollouts mislead at first: from A they average 0.5, from B 0.45, so
// the rollout estimates of the two arms are 0.45 and 0.605 and only search
// below A reveals arm 0 as the better one.

#include <array>
#include <memory>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/search_model.hpp>

namespace lookahead::search::test {

inline constexpr double kToyDiscount = 0.9;
inline constexpr double kToyBestValue = 0.81;
inline constexpr int kToyBestArm = 0;

class ToyTreeModel final : public SearchModel {
 public:
  enum class Leaf { Rollout, TrueValue };
  explicit ToyTreeModel(Leaf leaf = Leaf::Rollout, std::uint64_t seed = 1)
      : leaf_(leaf), rng_(seed) {}

  std::string name() const override { return "ToyTreeModel"; }
  int num_actions() const override { return 2; }
  void begin_search() override {}
  void initial_inference(const Environment& /*root*/, Inference& out) override {
    fill(0, 0.0, out);
  }
  void initial_inference_from_observation(const Vec& /*observation*/, Inference& out) override {
    fill(0, 0.0, out);
  }
  void recurrent_inference(StateHandle state, int action, Inference& out) override {
    ++calls_;
    if (state == 0) {
      fill(action == 0 ? 1 : 2, action == 0 ? 0.0 : 0.2, out);
    } else if (state == 1 || state == 2) {
      fill(3, kLeafRewards[static_cast<std::size_t>(state - 1)][static_cast<std::size_t>(action)],
           out);
    } else {
      throw make_error("ToyTreeModel: state ", state, " is terminal");
    }
  }
  int calls() const { return calls_; }

 private:
  static constexpr std::array<std::array<double, 2>, 2> kLeafRewards{{{0.9, 0.1}, {0.4, 0.5}}};

  void fill(StateHandle state, double reward, Inference& out) {
    out.state = state;
    out.reward = reward;
    out.terminal = state == 3;
    out.prior.assign(2, 0.5);
    out.value = value_of(state);
  }
  double value_of(StateHandle state) {
    if (state == 3) return 0.0;
    if (leaf_ == Leaf::TrueValue) return state == 0 ? kToyBestValue : (state == 1 ? 0.9 : 0.5);
    // A random rollout: one random action per level to the end.
    if (state == 0) {
      const int a = static_cast<int>(rng_.below(2));
      const double r = a == 0 ? 0.0 : 0.2;
      return r + kToyDiscount * value_of(a == 0 ? 1 : 2);
    }
    return kLeafRewards[static_cast<std::size_t>(state - 1)][rng_.below(2)];
  }

  Leaf leaf_;
  Rng rng_;
  int calls_ = 0;
};

// EnvSpec has members without default initialisers, so designated
// initialisers would trip -Wmissing-field-initializers.
inline std::unique_ptr<Environment> make_cartpole() {
  EnvSpec spec;
  spec.name = "cartpole";
  return make_environment(spec);
}

inline std::unique_ptr<Environment> make_frozen_lake_4x4() {
  EnvSpec spec;
  spec.name = "frozenlake";
  spec.map = "4x4";
  spec.slippery = false;
  return make_environment(spec);
}

inline std::unique_ptr<Environment> make_named(const std::string& name) {
  EnvSpec spec;
  spec.name = name;
  return make_environment(spec);
}

}  // namespace lookahead::search::test
