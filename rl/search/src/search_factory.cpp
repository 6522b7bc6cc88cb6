#include <lookahead/rl/search/search_factory.hpp>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::search {

std::string_view search_algorithm_name(SearchAlgorithm algorithm) {
  switch (algorithm) {
    case SearchAlgorithm::Uct:
      return "uct";
    case SearchAlgorithm::Puct:
      return "puct";
    case SearchAlgorithm::Gumbel:
      return "gumbel";
    case SearchAlgorithm::Depth:
      return "depth";
    case SearchAlgorithm::Prior:
      return "prior";
  }
  return "unknown";
}

SearchAlgorithm parse_search_algorithm(std::string_view name) {
  for (const SearchAlgorithm a :
       {SearchAlgorithm::Uct, SearchAlgorithm::Puct, SearchAlgorithm::Gumbel,
        SearchAlgorithm::Depth, SearchAlgorithm::Prior})
    if (name == search_algorithm_name(a)) return a;
  // "naive" is the fixed-depth search's other common name.
  if (name == "naive") return SearchAlgorithm::Depth;
  throw make_error("search algorithm '", name,
                   "' is not one of uct, puct, gumbel, depth (or naive), prior");
}

std::unique_ptr<TreeSearch> make_search(const SearchConfig& config) {
  switch (config.algorithm) {
    case SearchAlgorithm::Uct:
      return std::make_unique<Uct>(config.uct);
    case SearchAlgorithm::Puct:
      return std::make_unique<Puct>(config.puct);
    case SearchAlgorithm::Gumbel:
      return std::make_unique<GumbelSearch>(config.gumbel);
    case SearchAlgorithm::Depth:
      return std::make_unique<DepthSearch>(config.depth);
    case SearchAlgorithm::Prior:
      return std::make_unique<PriorPolicy>(config.prior);
  }
  throw make_error("make_search: unknown algorithm ", static_cast<int>(config.algorithm));
}

}  // namespace lookahead::search
