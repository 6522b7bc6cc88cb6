#include <lookahead/rl/search/search_result.hpp>

namespace lookahead::search {

std::string_view phase_name(Phase phase) {
  switch (phase) {
    case Phase::Selection:
      return "selection";
    case Phase::Expansion:
      return "expansion";
    case Phase::Simulation:
      return "simulation";
    case Phase::Backup:
      return "backup";
  }
  return "unknown";
}

}  // namespace lookahead::search
