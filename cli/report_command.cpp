// `lookahead report`: runs the experiments of every task through the same
// code paths as `lookahead experiment`, then writes a report organised by the
// homework's questions (index.md, index.html, summary.json, figures/, data/)
// into a temporary directory and swaps it into place, so an interrupted run
// never leaves a half-written report and never destroys the previous one.
// The parts are in report_*.cpp (see report.hpp).
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <lookahead/dist/ranks.hpp>
#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"
#include "plot.hpp"
#include "report.hpp"

namespace lookahead::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace report;

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// Writes the finished report into the fresh temporary directory `tmp`.
// Returns the note on report.tex / report.pdf ("" without --latex).
std::string write_report(const ReportArgs& a, const ReportInputs& in, const fs::path& tmp) {
  const ReportDocument doc = build_document(in);
  OutputSet files;
  const auto md = files.add("--out", (tmp / "index.md").string());
  const auto html = files.add("--out", (tmp / "index.html").string());
  const auto summary = files.add("--out", (tmp / "summary.json").string());
  files.set(md, render_markdown(doc));
  files.set(html, render_html(doc, tmp.string()));
  // Paths and the command line may hold bytes that are not UTF-8: JSON
  // shows them as U+FFFD instead of failing.
  files.set(summary,
            summary_json(in).dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  if (a.latex) files.set(files.add("--out", (tmp / "report.tex").string()), render_latex(doc));
  files.commit();
  if (!a.latex) return "";
  if (!have_program("pdflatex"))
    return "report.tex written; install pdflatex (Debian: texlive-latex-recommended) for "
           "report.pdf";
  const std::string cmd = "cd '" + tmp.string() +
                          "' && pdflatex -interaction=nonstopmode -halt-on-error report.tex "
                          ">pdflatex.log 2>&1 && pdflatex -interaction=nonstopmode "
                          "-halt-on-error report.tex >>pdflatex.log 2>&1";
  return std::system(cmd.c_str()) == 0
             ? "report.pdf written"
             : "pdflatex failed (see pdflatex.log); report.tex is complete";
}

int run_report(const ReportArgs& a, const std::string& command_line) {
  ReportConfig rc = load_report_config(a);
  // Under mpirun every rank reads the same plan; rank 0 checks the output,
  // schedules the cells on the other ranks and writes the report.
  const dist::World& world = dist::world();
  if (!world.root()) {
    serve_plan(rc.plan);
    return 0;
  }
  std::optional<dist::Scheduler> remote;
  if (world.size > 1) remote.emplace();  // stops the workers on every way out
  // Every check of the output comes before the first experiment.
  const fs::path out = report_directory(a.out);
  check_replaceable(out, a.out);
  if (!gnuplot_available())
    throw Error("report: gnuplot is not installed (run scripts/setup; Debian package gnuplot-nox)");
  if (const int stale = remove_stale_temporaries(out); stale > 0 && !a.quiet)
    std::cerr << "report: removed " << stale << " temporary director" << (stale == 1 ? "y" : "ies")
              << " left by an interrupted run\n";
  const std::string started = utc_now();
  const auto t0 = Clock::now();
  if (!a.quiet)
    std::cerr << "report: " << rc.plan.size() << " experiments, profile "
              << lab::to_string(rc.profile) << ", "
              << (remote ? std::to_string(remote->workers()) + " MPI worker ranks"
                         : std::to_string(rc.jobs) + " in parallel")
              << " -> " << a.out << "\n";
  std::error_code ec;
  fs::create_directories(out.parent_path(), ec);
  if (ec)
    throw make_error("--out: cannot create '", out.parent_path().string(), "': ", ec.message());
  // Finished cells are kept beside the report until it is installed: a
  // killed run, rerun with the same command, runs only what is left.
  const fs::path cells_dir = cells_directory_for(out);
  const lab::CellStore store(cells_dir.string(), program_identity());
  const std::vector<Outcome> outcomes =
      run_plan(rc.plan, rc.jobs, a.quiet, &store, remote ? &*remote : nullptr);
  if (remote) remote->stop();
  std::vector<std::string> failed;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (!outcomes[i].error.empty())
      failed.push_back(rc.plan[i].spec->name + ": " + outcomes[i].error);
  if (!failed.empty())
    throw make_error("report: ", failed.size(), " experiment(s) failed, no report written (",
                     join(failed, "; "), "); the finished cells are kept in '", cells_dir.string(),
                     "' for a rerun");
  const fs::path tmp = temporary_for(out);
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp / "figures", ec);
  if (!ec) fs::create_directories(tmp / "data", ec);
  if (ec)
    throw make_error("--out: cannot create the temporary report '", tmp.string(),
                     "': ", ec.message());
  try {
    ReportInputs in;
    in.config = &rc;
    in.outcomes = &outcomes;
    in.command_line = command_line;
    in.started = started;
    in.machine = machine_json();
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const auto& o = outcomes[i];
      auto files = write_experiment_files(*rc.plan[i].spec, o.result, (tmp / "data").string(),
                                          (tmp / "figures").string());
      // Paths in the report are relative to it.
      for (auto& f : files) {
        f.csv = fs::relative(f.csv, tmp).string();
        if (!f.png.empty()) f.png = fs::relative(f.png, tmp).string();
      }
      in.files[o.result.name] = files;
    }
    in.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string latex_note = write_report(a, in, tmp);
    write_manifest(tmp);
    const auto kept = install_report(tmp, out);
    fs::remove_all(cells_dir, ec);  // the report holds every cell's numbers now
    if (kept)
      std::cerr << "report: files that the earlier report did not write were added to '" << a.out
                << "' while this one ran; they are kept in '" << kept->string() << "'\n";
    if (!a.quiet) {
      const fs::path shown = fs::absolute(a.out, ec);
      std::cout << "report: " << (shown / "index.md").string() << "\n"
                << "        " << (shown / "index.html").string() << " (self-contained)\n"
                << "        " << (shown / "summary.json").string() << "\n";
      if (!latex_note.empty()) std::cout << "        " << latex_note << "\n";
    }
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    throw make_error("--out: cannot write the report at '", a.out, "': ", e.code().message());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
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
                           0, kMaxSeeds);
  auto* jobs =
      add_number(cmd, "--jobs", a->jobs, "Experiments run in parallel (default 2)", 1, kMaxJobs);
  auto* seed = add_number(cmd, "--seed", a->seed, "Base seed (default 0)", 0LL, kMaxReportSeed);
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
