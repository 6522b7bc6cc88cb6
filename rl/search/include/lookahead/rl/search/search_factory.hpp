#pragma once
/// \file
/// One switch over every searcher, so an agent (or the CLI) picks UCT, pUCT,
/// Gumbel, naive depth search or the prior alone by name and holds a
/// TreeSearch.

#include <memory>
#include <string_view>

#include <lookahead/rl/search/depth_search.hpp>
#include <lookahead/rl/search/gumbel.hpp>
#include <lookahead/rl/search/prior_policy.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/search_result.hpp>
#include <lookahead/rl/search/uct.hpp>

namespace lookahead::search {

enum class SearchAlgorithm { Uct, Puct, Gumbel, Depth, Prior };

/// "uct", "puct", "gumbel", "depth", "prior".
std::string_view search_algorithm_name(SearchAlgorithm algorithm);

/// The inverse of search_algorithm_name; also accepts "naive" for Depth.
/// Throws Error naming the bad name and the accepted ones.
SearchAlgorithm parse_search_algorithm(std::string_view name);

/// The chosen algorithm and the options of each (only the chosen one is read).
struct SearchConfig {
  SearchAlgorithm algorithm = SearchAlgorithm::Puct;
  UctOptions uct;
  PuctOptions puct;
  GumbelOptions gumbel;
  DepthSearchOptions depth;
  PriorPolicyOptions prior;
};

/// The searcher `config` names. Throws Error for its invalid options.
std::unique_ptr<TreeSearch> make_search(const SearchConfig& config);

}  // namespace lookahead::search
