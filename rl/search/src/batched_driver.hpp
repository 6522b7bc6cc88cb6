#pragma once
// Internal: what BatchedPuct and BatchedGumbel share. B trees take their
// roots from one initial_inference_batch; then every simulation selects a
// leaf in each tree still searching, evaluates the leaves that need the model
// in one recurrent_inference_batch call and finishes them, in tree order, so
// each tree makes the draws its single search would.

#include <cstddef>
#include <span>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/search_model.hpp>

namespace lookahead::search::detail {

/// The buffers of one batched search and its call counters.
struct BatchBuffers {
  std::vector<Inference> inferences;  // the roots', then each call's answers
  std::vector<StateHandle> states;
  std::vector<int> actions;
  std::vector<int> waiting;  // trees whose leaf is in the current call
  long long calls = 0;
  long long leaves = 0;
};

/// The roots' inferences into b.inferences; Error naming `who` when there is
/// not one root per tree.
template <class Roots>
void infer_roots(SearchModel& model, Roots roots, std::size_t trees, BatchBuffers& b,
                 const char* who, const char* what) {
  if (roots.size() != trees)
    throw make_error(who, ": ", roots.size(), " ", what, " for ", trees, " trees");
  model.begin_search();
  b.inferences.resize(trees);
  model.initial_inference_batch(roots, b.inferences);
}

/// Runs `most` simulations over `trees` trees. Steps provides, for tree i
/// at simulation s: live(i, s) (it searches at s), select(i, s) (true when
/// its leaf needs the model), parent(i) and action(i) of that leaf,
/// expand(i, inference, s) and revisit(i, s).
template <class Steps>
void run_simulations(SearchModel& model, int most, std::size_t trees, Steps& steps,
                     BatchBuffers& b) {
  b.calls = 0;
  b.leaves = 0;
  for (int s = 0; s < most; ++s) {
    b.waiting.clear();
    b.states.clear();
    b.actions.clear();
    for (std::size_t i = 0; i < trees; ++i) {
      if (!steps.live(i, s)) continue;
      if (steps.select(i, s)) {
        b.waiting.push_back(static_cast<int>(i));
        b.states.push_back(steps.parent(i));
        b.actions.push_back(steps.action(i));
      } else {
        steps.revisit(i, s);
      }
    }
    if (b.waiting.empty()) continue;
    const std::span<Inference> out(b.inferences.data(), b.waiting.size());
    model.recurrent_inference_batch(b.states, b.actions, out);
    ++b.calls;
    b.leaves += static_cast<long long>(b.waiting.size());
    for (std::size_t k = 0; k < b.waiting.size(); ++k) {
      check_inference(model, out[k]);
      steps.expand(static_cast<std::size_t>(b.waiting[k]), out[k], s);
    }
  }
}

}  // namespace lookahead::search::detail
