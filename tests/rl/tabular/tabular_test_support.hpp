#pragma once
// Lakes for the tabular suites: a FrozenLake in its registered time limit and
// the exact MDP of the same table, built together so they cannot disagree.

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>

namespace lookahead::tabular::test {

struct Lake {
  TabularMdp mdp;
  TimeLimit env;
};

inline Lake make_lake(const std::string& map, bool slippery) {
  FrozenLakeOptions options;
  options.slippery = slippery;
  auto env = std::make_unique<FrozenLakeEnv>(FrozenLakeMap::named(map), options);
  TabularMdp mdp = TabularMdp::from_frozen_lake(*env);
  // FrozenLake-v1 is registered with 100 steps, FrozenLake8x8-v1 with 200.
  const int limit = map == "8x8" ? 200 : 100;
  return {std::move(mdp), TimeLimit(std::move(env), limit)};
}

template <typename T>
double median(std::vector<T> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? static_cast<double>(v[n / 2])
                    : 0.5 * (static_cast<double>(v[n / 2 - 1]) + static_cast<double>(v[n / 2]));
}

}  // namespace lookahead::tabular::test
