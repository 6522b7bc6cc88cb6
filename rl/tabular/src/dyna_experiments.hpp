#pragma once
// The experiments of run_dyna_experiment other than dyna-planning (internal:
// the public face is run_dyna_experiment in dyna_runner.hpp).

#include <lookahead/rl/tabular/dyna_runner.hpp>

namespace lookahead::rl::detail {

DynaExperiment dyna_maze_experiment(const DynaExperimentSettings& s);
DynaExperiment dyna_ps_maze_experiment(const DynaExperimentSettings& s);
DynaExperiment dyna_slippery_experiment(const DynaExperimentSettings& s);
DynaExperiment dyna_improvements_experiment(const DynaExperimentSettings& s);

}  // namespace lookahead::rl::detail
