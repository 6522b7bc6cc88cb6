#include <lookahead/rl/search/search_result.hpp>

#include <lookahead/dynamics/error.hpp>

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

SearchResult TreeSearch::search(SearchModel& model, const Environment& root) {
  infer_root(model, &root, nullptr);
  return run_fresh(model);
}

SearchResult TreeSearch::search_from_observation(SearchModel& model, const Vec& observation) {
  infer_root(model, nullptr, &observation);
  return run_fresh(model);
}

int TreeSearch::infer_root(SearchModel& model, const Environment* root, const Vec* observation) {
  model.begin_search();
  if (root != nullptr)
    model.initial_inference(*root, root_);
  else
    model.initial_inference_from_observation(*observation, root_);
  check_inference(model, root_);
  const int b = model.num_actions();
  if (b < 1) throw make_error(model.name(), ": num_actions() = ", b);
  return b;
}

}  // namespace lookahead::search
