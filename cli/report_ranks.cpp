// `lookahead report` and `lookahead experiment` under mpirun: a worker
// rank runs the cells of the plan that rank 0 sends it.
#include <lookahead/dist/ranks.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/lab/cells.hpp>

#include "report_cli.hpp"

namespace lookahead::cli::report {

std::size_t serve_plan(const std::vector<Planned>& plan) {
  std::vector<std::string> errors;
  const std::vector<PlanCell> items = plan_cells(plan, errors);
  return dist::serve([&](std::uint64_t k) {
    if (k >= items.size())
      throw make_error("task ", k, " is past this rank's ", items.size(), " cells");
    const PlanCell& it = items[k];
    return lab::encode_result(
        lab::run_cell(*plan[it.experiment].spec, plan[it.experiment].settings, it.cell));
  });
}

}  // namespace lookahead::cli::report
