#pragma once
// The program's side of `lookahead report` (the report itself is the lab's,
// lookahead/lab/report.hpp): the flags and the TOML config read into a
// request (report_plan.cpp), and the MPI ranks as the report's remote
// workers (report_ranks.cpp).

#include <cstddef>
#include <string>
#include <vector>

#include <lookahead/dist/ranks.hpp>
#include <lookahead/lab/report.hpp>

namespace lookahead::cli::report {

using namespace lab::report;

struct ReportArgs {
  std::string profile = "quick";
  std::string out = "results/report";
  int seeds = 0;
  int jobs = 2;
  long long seed = 0;
  std::string config;
  std::string only;
  bool quiet = false;
  bool latex = false;
  // Which flags were given (they override the config file; a given --only or
  // --config must not be empty).
  bool profile_set = false, seeds_set = false, jobs_set = false, seed_set = false;
  bool only_set = false, config_set = false;
};

/// The plan: flags over the config file over the specs' defaults. Error
/// naming the flag, file and key for anything unknown or out of range.
ReportConfig load_report_config(const ReportArgs& a);

/// An MPI worker rank's part of a report: runs the cells rank 0 sends (by
/// their index in plan_cells) until it says stop; returns how many.
std::size_t serve_plan(const std::vector<Planned>& plan);

/// The worker ranks 1..N-1 of an MPI run as the report's remote workers
/// (worker i is rank i + 1).
class RankCells final : public RemoteCells {
 public:
  explicit RankCells(dist::Scheduler& scheduler) : scheduler_(scheduler) {}
  int workers() const override { return scheduler_.workers(); }
  std::string run(int worker, std::size_t index) override {
    return scheduler_.run(worker + 1, index);
  }
  std::string name(int worker) const override { return "rank " + std::to_string(worker + 1); }

 private:
  dist::Scheduler& scheduler_;
};

}  // namespace lookahead::cli::report
