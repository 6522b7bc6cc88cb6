// Full reanalyse (MuZero Reanalyse): stored positions searched again with
// the current network, their root values and visit policies replaced,
// oldest first, at reanalyse_search_rate per env step.
#include <lookahead/rl/muzero/trainer.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <lookahead/dynamics/interrupt.hpp>

namespace lookahead::muzero {

void Trainer::reanalyse_searches() {
  if (!(options_.reanalyse_search_rate > 0.0)) return;
  const auto due_total = static_cast<std::int64_t>(
      std::floor(options_.reanalyse_search_rate * static_cast<double>(summary_.env_steps)));
  const std::int64_t due = due_total - summary_.reanalysed_searches;
  if (due <= 0) return;
  const std::vector<SamplePosition> positions =
      replay_.next_reanalyse_positions(static_cast<std::size_t>(due));
  // Each position's observation, and o_T after the last step of a truncation.
  struct Item {
    SamplePosition at;
    bool final;
  };
  std::vector<Item> items;
  items.reserve(positions.size());
  for (const SamplePosition& p : positions) {
    items.push_back({p, false});
    const Trajectory& tr = replay_.trajectory(p.trajectory);
    if (!tr.terminated && p.step + 1 == tr.steps()) items.push_back({p, true});
  }
  const int frames = options_.replay.stack_frames;
  const std::uint64_t base =
      derive_seed(options_.seed, 8, static_cast<std::uint64_t>(summary_.reanalysed_searches));
  std::vector<Agent*> acting;
  std::vector<Vec> inputs;
  std::vector<double> temperatures;
  std::vector<Decision> decisions;
  for (std::size_t from = 0; from < items.size(); from += kReanalyseBatch) {
    poll_interrupt();
    const std::size_t to = std::min(items.size(), from + kReanalyseBatch);
    acting.clear();
    inputs.clear();
    for (std::size_t i = from; i < to; ++i) {
      Agent& agent = reanalysers_[i - from];
      agent.begin_episode(derive_seed(base, 0, i));
      acting.push_back(&agent);
      const Item& it = items[i];
      const Trajectory& tr = replay_.trajectory(it.at.trajectory);
      inputs.push_back(stack_observations(tr, it.final ? tr.steps() : it.at.step, frames));
    }
    temperatures.assign(acting.size(), 0.0);
    act_batch(acting, networks_, inputs, temperatures, decisions);
    for (std::size_t i = from; i < to; ++i) {
      const Item& it = items[i];
      const Decision& d = decisions[i - from];
      if (it.final)
        replay_.set_final_value(it.at.trajectory, d.root_value);
      else
        replay_.set_search_statistics(it.at, d.root_value, d.policy);
    }
  }
  summary_.reanalysed_searches = due_total;
}

}  // namespace lookahead::muzero
