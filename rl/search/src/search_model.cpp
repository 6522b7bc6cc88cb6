#include <lookahead/rl/search/search_model.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::search {

void SearchModel::initial_inference_from_observation(const Vec& /*observation*/,
                                                     Inference& /*out*/) {
  throw make_error(name(), ": needs the environment to start a search, not only an observation");
}

namespace {

void check_batch_sizes(const SearchModel& model, const char* what, std::size_t inputs,
                       std::size_t outputs) {
  if (inputs != outputs)
    throw make_error(model.name(), ": ", what, " has ", inputs, " inputs but ", outputs,
                     " outputs");
}

}  // namespace

void SearchModel::recurrent_inference_batch(std::span<const StateHandle> states,
                                            std::span<const int> actions,
                                            std::span<Inference> out) {
  check_batch_sizes(*this, "recurrent_inference_batch", states.size(), out.size());
  check_batch_sizes(*this, "recurrent_inference_batch (actions)", actions.size(), out.size());
  for (std::size_t i = 0; i < states.size(); ++i)
    recurrent_inference(states[i], actions[i], out[i]);
}

void SearchModel::initial_inference_batch(std::span<const Vec> observations,
                                          std::span<Inference> out) {
  check_batch_sizes(*this, "initial_inference_batch", observations.size(), out.size());
  for (std::size_t i = 0; i < observations.size(); ++i)
    initial_inference_from_observation(observations[i], out[i]);
}

void SearchModel::initial_inference_batch(std::span<const Environment* const> roots,
                                          std::span<Inference> out) {
  check_batch_sizes(*this, "initial_inference_batch", roots.size(), out.size());
  for (std::size_t i = 0; i < roots.size(); ++i) {
    if (roots[i] == nullptr)
      throw make_error(name(), ": initial_inference_batch root ", i, " is null");
    initial_inference(*roots[i], out[i]);
  }
}

void check_inference(const SearchModel& model, Inference& inference) {
  if (!std::isfinite(inference.reward))
    throw make_error(model.name(), ": reward = ", inference.reward, " is not finite");
  if (!std::isfinite(inference.value))
    throw make_error(model.name(), ": value = ", inference.value, " is not finite");
  if (inference.chance) {
    if (model.num_chance_outcomes() < 1)
      throw make_error(model.name(), ": a chance node from a model without chance outcomes");
    if (inference.reward != 0.0 || inference.terminal)
      throw make_error(model.name(), ": a chance node has reward ", inference.reward,
                       inference.terminal ? " and is terminal" : "",
                       " (an afterstate has neither: the outcome's transition carries them)");
  }
  const auto n = static_cast<std::size_t>(inference.chance ? model.num_chance_outcomes()
                                                           : model.num_actions());
  if (inference.prior.size() != n)
    throw make_error(model.name(), ": ", inference.chance ? "chance distribution" : "prior",
                     " has ", inference.prior.size(), " entries, expected ", n);
  double sum = 0.0;
  for (std::size_t a = 0; a < n; ++a) {
    const double p = inference.prior[a];
    if (!std::isfinite(p) || p < 0)
      throw make_error(model.name(), ": prior[", a, "] = ", p, " is not a probability");
    sum += p;
  }
  if (!(sum > 0)) throw make_error(model.name(), ": prior sums to ", sum);
  // Learned priors are softmax outputs that miss 1 by rounding; the score
  // formula assumes a distribution, so renormalise rather than reject.
  if (sum != 1.0)
    for (double& p : inference.prior) p /= sum;
}

void require_deterministic(const SearchModel& model, const char* search) {
  if (model.num_chance_outcomes() > 0)
    throw make_error(search, " plans over deterministic models only; ", model.name(), " has ",
                     model.num_chance_outcomes(),
                     " chance outcomes per afterstate (pUCT searches chance nodes)");
}

}  // namespace lookahead::search
