#pragma once
/// \file
/// The report of `lookahead report` and `lookahead.report()`: the plan
/// (which experiments, with which settings), running it on parallel jobs
/// (report_run.cpp; other processes through RemoteCells), the document
/// organised by the questions (report_build.cpp), summary.json
/// (report_summary.cpp), installing the finished report in place of an
/// earlier one (report_install.cpp), and the whole single-process flow
/// (write_report, report_write.cpp). Nothing here knows an experiment by
/// name, nor MPI: everything comes from the specs, and the program (cli/)
/// reads flags and config files and brings the MPI ranks.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <lookahead/lab/cells.hpp>
#include <lookahead/lab/experiment.hpp>
#include <lookahead/lab/experiment_output.hpp>
#include <lookahead/lab/report_document.hpp>

namespace lookahead::lab::report {

inline constexpr const char* kSchema = "lookahead-report/1";
/// The report's own file in its directory: the first line names the format,
/// every further line a file the report wrote (relative). What it lists is
/// all a later report may replace there.
inline constexpr const char* kManifestName = ".lookahead-report";
inline constexpr const char* kManifestFormat = "lookahead-report-manifest/1";
/// `--jobs` and a config's `jobs`: experiments side by side.
inline constexpr int kMaxJobs = 64;
/// `--seed` and a config's `seed`: the base seed, in the program's seed
/// range (2^32 - 1, the CLI's largest --seed).
inline constexpr long long kMaxReportSeed = 4294967295LL;

struct Planned {
  const lab::ExperimentSpec* spec = nullptr;
  lab::ExperimentSettings settings;
};

struct Outcome {
  lab::ExperimentResult result;
  double wall_seconds = 0.0;
  /// Other experiments running when it started and when it ended (0 for a
  /// spec that measures time: it runs alone), and the 1-minute load average
  /// of the machine at both moments (-1 when /proc/loadavg is unreadable).
  int others_at_start = 0, others_at_end = 0;
  double load_at_start = -1.0, load_at_end = -1.0;
  std::string error;
  /// Each cell's id and wall seconds as measured by the scheduler (on a
  /// rank: from sending it to receiving its output), in cell order; NaN for
  /// a cell reused from the store.
  std::vector<std::string> cell_ids;
  std::vector<double> cell_seconds;
};

struct ReportConfig {
  std::string source = "(defaults)";
  lab::ExperimentProfile profile = lab::ExperimentProfile::Quick;
  int seeds = 0, jobs = 2;
  long long seed = 0;
  std::vector<Planned> plan;
  nlohmann::json as_json;  // what was run, for summary.json
};

/// One experiment's entry of a config ([experiment.<name>]): what it
/// changes from the spec's defaults.
struct ExperimentEntry {
  bool enabled = true;
  std::optional<int> threads;  ///< else the spec's default_threads
  std::optional<int> seeds;    ///< else the report's
  std::map<std::string, std::vector<double>> params;
};

/// What a report is asked to run, before it is checked against the specs.
struct ReportRequest {
  std::string source = "(defaults)";  ///< the config file, named in errors and summary.json
  ExperimentProfile profile = ExperimentProfile::Quick;
  int seeds = 0, jobs = 2;
  long long seed = 0;
  /// Experiment or family names to run; nullopt: all. Given, it must name
  /// something (an empty list is an error, not "everything").
  std::optional<std::vector<std::string>> only;
  std::string only_flag = "--only";  ///< names `only` in errors
  /// By experiment name; an experiment not listed keeps its spec's defaults.
  std::map<std::string, ExperimentEntry> experiments;
};

/// The plan from a request: every experiment of the build that `only`
/// selects and its entry enables, in experiments() order. Error naming the
/// field and value for an unknown name in `only` or `experiments` (listing
/// the valid ones), a setting the spec refuses (validate_params), seeds,
/// jobs, seed or threads out of range, or an empty selection.
ReportConfig plan_report(const ReportRequest& request);

/// The order in which experiments start: by `weight` (expected seconds),
/// the longest first, so that the last one to finish is a short one.
std::vector<std::size_t> start_order(const std::vector<double>& weight);

/// Runs the plan on `jobs` workers, longest expected first; an experiment
/// whose spec measures time runs with no other beside it. The results do not
/// depend on the order or the workers (timing columns aside).
/// One cell of one planned experiment, with its store key.
struct PlanCell {
  std::size_t experiment = 0;
  lab::Cell cell;
  std::string key;
};
/// Every planned experiment's cells, in plan order; errors[i] is the message
/// of experiment i when its settings are refused (its cells are left out).
/// The same plan gives the same list on every rank.
std::vector<PlanCell> plan_cells(const std::vector<Planned>& plan,
                                 std::vector<std::string>& errors);
/// Workers in other processes that run cells of the plan (the MPI ranks of
/// `mpirun lookahead report`: cli/ implements it over dist/). Each worker
/// runs one cell at a time; run() may be called from several threads at
/// once, each with its own worker.
class RemoteCells {
 public:
  virtual ~RemoteCells() = default;
  /// How many workers there are (>= 1).
  virtual int workers() const = 0;
  /// Has worker `worker` (0-based) run cell `index` of plan_cells() of the
  /// same plan and returns its output as encode_result() text; Error when it
  /// failed there.
  virtual std::string run(int worker, std::size_t index) = 0;
  /// The worker as messages name it ("rank 3").
  virtual std::string name(int worker) const = 0;
};

/// Every experiment runs as its cells (lab/cells.hpp). With a store, a cell
/// it holds for the same key is reused and every cell run is put there as
/// soon as it finishes, so a killed report rerun with the same command only
/// runs what is left.
/// With `remote` the cells run on its workers, one at a time each, in place
/// of `jobs` local threads.
std::vector<Outcome> run_plan(std::vector<Planned>& plan, int jobs, bool quiet,
                              const lab::CellStore* store = nullptr, RemoteCells* remote = nullptr);

struct ReportInputs {
  const ReportConfig* config = nullptr;
  const std::vector<Outcome>* outcomes = nullptr;
  std::map<std::string, std::vector<WrittenTable>> files;  // by experiment, paths relative
  std::string command_line;
  double wall_seconds = 0.0;
  std::string started;
  nlohmann::json machine;
};

/// What this run's measured cell times say about running it on more
/// processes: list scheduling of every cell run here (cells reused from the
/// store are left out), longest first, onto 1, 2, 8, 32 and 128 workers.
struct Makespan {
  std::size_t cells = 0;  // cells with a measured time
  double total_seconds = 0.0;
  std::string longest;  // "experiment/cell"
  double longest_seconds = 0.0;
  struct Row {
    int workers = 1;
    double seconds = 0.0;      // simulated
    double lower_bound = 0.0;  // max(longest cell, total / workers)
  };
  std::vector<Row> rows;
};
Makespan simulated_makespan(const std::vector<Planned>& plan, const std::vector<Outcome>& outcomes);

/// The report: claims at a glance, then every question with the
/// experiments that answer it, their figures, tables and findings.
ReportDocument build_document(const ReportInputs& in);

/// Host name, CPU, hardware threads, OS.
nlohmann::json machine_json();
/// Everything the report states, machine-readable.
nlohmann::json summary_json(const ReportInputs& in);

/// The directory `out` (--out) names, checked before any experiment runs:
/// not empty, not a file, device or loop of links, its parent writable (the
/// report is written next to it and swapped in). A symbolic link is followed:
/// the report replaces the directory it points to and the link stays.
std::filesystem::path report_directory(const std::string& out);
/// Error naming `given` (the --out text) unless `dir` may be replaced:
/// absent, empty, or an earlier report holding nothing but the files its
/// manifest lists (the first other file is named).
void check_replaceable(const std::filesystem::path& dir, const std::string& given);
/// Writes the manifest of the finished report at `tmp`: every file in it.
void write_manifest(const std::filesystem::path& tmp);
/// Where the finished cells of the report at `dir` are kept until it is
/// installed: the sibling directory ".<name>.cells".
std::filesystem::path cells_directory_for(const std::filesystem::path& dir);
/// The temporary directory of this process for the report at `dir`.
std::filesystem::path temporary_for(const std::filesystem::path& dir);
/// Removes what a killed earlier run for `dir` left behind; returns how many.
int remove_stale_temporaries(const std::filesystem::path& dir);
/// Moves the finished report at `tmp` to `dir`, atomically replacing an
/// earlier one, and removes the files the earlier one's manifest lists.
/// Returns where anything else found in it was kept (a file added during the
/// run), nullopt when there was nothing.
std::optional<std::filesystem::path> install_report(const std::filesystem::path& tmp,
                                                    const std::filesystem::path& dir);

/// How write_report runs and what it records.
struct ReportOutput {
  std::string out = "results/report";  ///< the report directory, as given (--out)
  bool quiet = false;                  ///< no progress lines on stderr
  bool latex = false;                  ///< also report.tex (and report.pdf with pdflatex)
  std::string command_line;            ///< recorded in summary.json and the document
  /// Identifies the code that computes the numbers (version and a hash of
  /// the program or module): cells stored by another build are not reused.
  std::string identity;
};

/// Where write_report put the report.
struct ReportWritten {
  std::filesystem::path directory;  ///< the report directory (links followed)
  std::string latex_note;           ///< on report.tex / report.pdf; "" without latex
};

/// Runs the plan and writes the report (index.md, index.html, summary.json,
/// figures/, data/, with latex report.tex) into a temporary directory beside
/// `output.out`, then swaps it into place. Every check of the output (the
/// directory, gnuplot) comes before the first experiment, so a bad --out
/// costs no work and writes nothing. Finished cells are kept beside the
/// report (cells_directory_for) until it is installed, so a killed run,
/// rerun alike, runs only what is left. Error when the output is refused,
/// or naming every experiment that failed (then no report is written).
ReportWritten write_report(ReportConfig& config, const ReportOutput& output,
                           RemoteCells* remote = nullptr);

}  // namespace lookahead::lab::report
