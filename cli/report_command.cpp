// `lookahead report`: runs the experiments of every task through the same
// code paths as `lookahead experiment`, then writes a report organised by the
// homework's questions (index.md, index.html, summary.json, figures/, data/)
// into a temporary directory and swaps it into place, so an interrupted run
// never leaves a half-written report and never destroys the previous one.
// The report is the lab's (lookahead/lab/report.hpp, also behind
// lookahead.report() in Python); here are the flags, the config file
// (report_plan.cpp) and the MPI ranks (report_ranks.cpp).
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <lookahead/dist/ranks.hpp>
#include <lookahead/dynamics/error.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"
#include "report_cli.hpp"

namespace lookahead::cli {

namespace {

namespace fs = std::filesystem;
using namespace report;

int run_report(const ReportArgs& a, const std::string& command_line) {
  ReportConfig rc = load_report_config(a);
  // Under mpirun every rank reads the same plan; rank 0 checks the output,
  // schedules the cells on the other ranks and writes the report.
  const dist::World& world = dist::world();
  if (!world.root()) {
    serve_plan(rc.plan);
    return 0;
  }
  std::optional<dist::Scheduler> scheduler;
  std::optional<RankCells> ranks;
  if (world.size > 1) {
    scheduler.emplace();  // stops the workers on every way out
    ranks.emplace(*scheduler);
  }
  ReportOutput output;
  output.out = a.out;
  output.quiet = a.quiet;
  output.latex = a.latex;
  output.command_line = command_line;
  output.identity = program_identity();
  const ReportWritten written = write_report(rc, output, ranks ? &*ranks : nullptr);
  if (scheduler) scheduler->stop();
  if (!a.quiet) {
    std::error_code ec;
    const fs::path shown = fs::absolute(a.out, ec);
    std::cout << "report: " << (shown / "index.md").string() << "\n"
              << "        " << (shown / "index.html").string() << " (self-contained)\n"
              << "        " << (shown / "summary.json").string() << "\n";
    if (!written.latex_note.empty()) std::cout << "        " << written.latex_note << "\n";
  }
  return 0;
}

}  // namespace

Runner add_report_command(CLI::App& app, const std::string& command_line) {
  auto a = std::make_shared<ReportArgs>();
  auto* cmd = app.add_subcommand(
      "report",
      "Run the experiments of every task and write a report organised by the homework's "
      "questions: DIR/index.md, DIR/index.html (self-contained), DIR/summary.json, "
      "DIR/figures/*.png, DIR/data/*.csv");
  auto* profile = cmd->add_option("--profile", a->profile,
                                  "tiny (seconds, for tests), quick (under 10 minutes on two "
                                  "cores; default) or full (the task issues' settings)")
                      ->check(CLI::IsMember({"tiny", "quick", "full"}));
  cmd->add_option("--out", a->out,
                  "Report directory (default results/report): absent, empty or an earlier "
                  "report holding only its own files; a link to one is written through");
  auto* seeds = add_number(cmd, "--seeds", a->seeds,
                           "Seeds per experiment where it averages (0, the default: the "
                           "profile's)",
                           0, lab::kMaxSeeds);
  auto* jobs = add_number(cmd, "--jobs", a->jobs, "Experiments run in parallel (default 2)", 1,
                          report::kMaxJobs);
  auto* seed =
      add_number(cmd, "--seed", a->seed, "Base seed (default 0)", 0LL, report::kMaxReportSeed);
  auto* config = cmd->add_option("--config", a->config,
                                 "TOML file of settings (see examples/configs/report.toml); "
                                 "unknown keys are errors");
  auto* only =
      cmd->add_option("--only", a->only,
                      "Comma-separated experiments or families (mpc, dyna, search, muzero) to run");
  cmd->add_flag("--latex", a->latex, "Also write report.tex (and report.pdf with pdflatex)");
  cmd->add_flag("--quiet", a->quiet, "No progress and no summary");
  return [a, profile, seeds, jobs, seed, config, only, command_line] {
    a->profile_set = profile->count() > 0;
    a->seeds_set = seeds->count() > 0;
    a->jobs_set = jobs->count() > 0;
    a->seed_set = seed->count() > 0;
    a->config_set = config->count() > 0;
    a->only_set = only->count() > 0;
    return run_report(*a, command_line);
  };
}

}  // namespace lookahead::cli
