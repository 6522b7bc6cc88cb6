#pragma once
// Internal: the search face of MuZeroNetworks (search_engine.cpp), which
// networks.cpp holds through MuZeroNetworks::engine_ and copies with clone().

#include <memory>
#include <span>

#include <lookahead/rl/muzero/networks.hpp>

namespace lookahead::muzero::detail {

// The search face of MuZeroNetworks: forward-only evaluators of the networks
// a search calls (h, g, f, and φ, ψ for a stochastic model), the latents of
// the current search (one column per state handle) and the batch buffers,
// all kept between calls.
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

/// A fresh engine evaluating in `precision`.
std::unique_ptr<SearchEngine> make_search_engine(nn::Precision precision);

}  // namespace lookahead::muzero::detail
