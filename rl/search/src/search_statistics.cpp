#include <lookahead/rl/search/search_statistics.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::search {

std::vector<ValueSpread> root_value_spread(
    const std::function<SearchResult(int simulations, std::uint64_t seed)>& run,
    std::span<const int> simulation_counts, int seeds, std::uint64_t first_seed) {
  if (!run) throw Error("root_value_spread: no search function");
  if (seeds < 1) throw make_error("root_value_spread: seeds = ", seeds, " must be >= 1");
  std::vector<ValueSpread> out;
  for (const int n : simulation_counts) {
    if (n < 1) throw make_error("root_value_spread: simulations = ", n, " must be >= 1");
    ValueSpread row;
    row.simulations = n;
    row.seeds = seeds;
    std::vector<double> values;
    std::map<int, int> actions;
    for (int s = 0; s < seeds; ++s) {
      const SearchResult r = run(n, first_seed + static_cast<std::uint64_t>(s));
      values.push_back(r.root_value);
      ++actions[r.action];
    }
    double sum = 0.0;
    for (const double v : values) sum += v;
    row.mean = sum / seeds;
    double ss = 0.0;
    for (const double v : values) ss += (v - row.mean) * (v - row.mean);
    row.variance = seeds > 1 ? ss / (seeds - 1) : 0.0;
    row.std_dev = std::sqrt(row.variance);
    int most = 0;
    for (const auto& [action, count] : actions) most = std::max(most, count);
    row.action_agreement = static_cast<double>(most) / seeds;
    out.push_back(row);
  }
  return out;
}

std::vector<ValueSpread> uct_root_value_spread(const Environment& root, const UctOptions& uct,
                                               const SimulatorModelOptions& model,
                                               std::span<const int> simulation_counts, int seeds) {
  uct.validate();
  model.validate();
  const auto run = [&](int simulations, std::uint64_t seed) {
    UctOptions o = uct;
    o.simulations = simulations;
    o.seed = uct.seed + seed;
    SimulatorModelOptions mo = model;
    mo.seed = model.seed + seed;
    SimulatorModel m(root, mo);
    Uct search(o);
    return search.search(m, root);
  };
  return root_value_spread(run, simulation_counts, seeds);
}

TreeShape measure_tree_shape(TreeSearch& search, SearchModel& model, const Environment& root) {
  search.search(model, root);
  return search.tree_shape();
}

}  // namespace lookahead::search
