#pragma once
// A trajectory as bytes, exact: what the checkpoint's replay buffer and the
// self-play rounds between processes both store (internal to rl/muzero).

#include <lookahead/rl/muzero/replay_buffer.hpp>
#include <lookahead/rl/nn/binary_io.hpp>

namespace lookahead::muzero::detail {

inline void write_trajectory(nn::BinaryWriter& w, const Trajectory& tr) {
  w.u64(tr.steps());
  for (const Vec& o : tr.observations) w.vec(o);
  for (std::size_t t = 0; t < tr.steps(); ++t) {
    w.i64(tr.actions[t]);
    w.f64(tr.rewards[t]);
    w.f64(tr.root_values[t]);
    w.vec(tr.policies[t]);
  }
  w.u32(tr.terminated ? 1 : 0);
  w.f64(tr.final_value);
}

inline Trajectory read_trajectory(nn::BinaryReader& r) {
  Trajectory tr;
  const std::size_t steps = r.count(8);
  for (std::size_t t = 0; t <= steps; ++t) tr.observations.push_back(r.vec());
  for (std::size_t t = 0; t < steps; ++t) {
    tr.actions.push_back(static_cast<int>(r.i64()));
    tr.rewards.push_back(r.f64());
    tr.root_values.push_back(r.f64());
    tr.policies.push_back(r.vec());
  }
  tr.terminated = r.u32() != 0;
  tr.final_value = r.f64();
  return tr;
}

}  // namespace lookahead::muzero::detail
