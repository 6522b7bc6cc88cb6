#pragma once
/// \file
/// The lab's experiment framework: settings in, named tables of measured
/// numbers and findings out, and one ExperimentSpec per experiment that says
/// everything the report and `lookahead experiment` need to know about it —
/// the questions and claims it answers, its settings, its figures, how many
/// threads it uses by default, how long it takes, whether it measures time.
///
/// Findings are generated from the measured numbers; every number a
/// finding's text quotes is listed in `Finding::numbers` (formatted with
/// format_quoted), so the report can show that each quoted number is one it
/// measured. A finding names the claim it tests by id (questions.hpp).
///
/// Each experiment registers its spec where it is defined:
///
///   namespace { const Registration registered{make_spec()}; }
///
/// so adding an experiment touches its own file and its test only.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/csv.hpp>

namespace lookahead::lab {

/// How much to run. Tiny: seconds (tests, smoke runs); Quick: the quick
/// report (all experiments of all tasks together within 10 minutes on two
/// cores); Full: the settings the task issues' targets name.
enum class ExperimentProfile { Tiny, Quick, Full };

/// "tiny", "quick", "full".
std::string to_string(ExperimentProfile profile);
/// Parses "tiny" | "quick" | "full"; Error naming `field` and the value.
ExperimentProfile parse_experiment_profile(const std::string& text,
                                           const std::string& field = "profile");

/// A setting an experiment lets its user override (from the report's TOML
/// config, `[experiment.<name>]`, or `lookahead experiment --set`): a number
/// or a list of numbers.
struct ExperimentParam {
  std::string key;            ///< e.g. "lqr_iter"
  std::string description;    ///< one line, with the unit
  double lo = 0.0, hi = 0.0;  ///< every value must lie in [lo, hi]
  bool integer = false;       ///< values must be whole numbers
  bool list = true;           ///< a list of values (a sweep) rather than one number
};

struct ExperimentSettings {
  ExperimentProfile profile = ExperimentProfile::Full;
  int threads = 1;  ///< worker threads an experiment may use
  int seeds = 0;    ///< independent runs where an experiment averages; 0: the profile's default
  std::uint64_t seed = 0;  ///< base seed; run i uses a seed derived from (seed, i)
  /// Called with (done, total) as runs finish; may be empty. Must be cheap.
  std::function<void(int, int)> progress;
  /// Overrides of the experiment's own settings, by ExperimentParam::key.
  std::map<std::string, std::vector<double>> params;

  /// Error naming the field when threads < 1 or seeds < 0.
  void validate() const;
  /// params[key] if set, else `fallback` (the profile's default).
  std::vector<double> list(const std::string& key, std::vector<double> fallback) const;
  std::vector<int> int_list(const std::string& key, std::vector<int> fallback) const;
  double number(const std::string& key, double fallback) const;
  /// The sweep `key` of `experiment`: list(key, fallback) sorted, without
  /// repeats. Error naming "<experiment>.<key>" when fewer than `min_size`
  /// different values remain (a finding that compares the ends needs 2).
  std::vector<double> sweep(const std::string& experiment, const std::string& key,
                            std::vector<double> fallback, std::size_t min_size = 1) const;
  /// sweep() of whole numbers.
  std::vector<int> int_sweep(const std::string& experiment, const std::string& key,
                             const std::vector<int>& fallback, std::size_t min_size = 1) const;
  /// The seed count: `seeds` if set, else the profile's `fallback`.
  int seeds_or(int fallback) const { return seeds > 0 ? seeds : fallback; }
  /// Reports (done, total) to `progress` when it is set.
  void report_progress(int done, int total) const {
    if (progress) progress(done, total);
  }
};

/// The value for the settings' profile.
template <typename T>
T by_profile(const ExperimentSettings& s, T tiny, T quick, T full) {
  switch (s.profile) {
    case ExperimentProfile::Tiny:
      return tiny;
    case ExperimentProfile::Quick:
      return quick;
    case ExperimentProfile::Full:
      return full;
  }
  return full;
}

/// Error naming "<experiment>.<key>" for a key not in `spec` (listing the
/// valid ones), an empty list, a list where one number is expected, or a
/// value outside its range or not whole when it must be.
void validate_params(const std::string& experiment,
                     const std::map<std::string, std::vector<double>>& params,
                     const std::vector<ExperimentParam>& spec);

// ----------------------------------------------------------------- verdicts
//
// The verdict rule (docs/report.md, "How a verdict is reached"): a claim is
// confirmed or refuted only when the measured effect clears its uncertainty
// — twice the standard error over at least kMinSeeds seeds, or a stated
// tolerance for a deterministic run — and is inconclusive otherwise: a gap
// within noise, a tie at a ceiling, too few seeds. judge() is the one place
// that applies it; findings record their Evidence and call it.

/// Seeds a seeded comparison needs before it can confirm or refute.
inline constexpr int kMinSeeds = 3;

/// What one comparison of a finding measured, with its uncertainty.
struct Evidence {
  /// What the claim predicts of `effect`: above zero, below zero, or zero
  /// within `tolerance` (a claim of no difference).
  enum class Predicts { Higher, Lower, Same };
  std::string name;     ///< short, the prefix of its quoted numbers ("sqrt2_vs_best")
  std::string what;     ///< what `effect` is, in words ("success at c = √2 minus the best other")
  double effect = 0.0;  ///< the measured effect
  double standard_error = 0.0;  ///< of `effect` over the seeds; 0 for a deterministic run
  /// A gap within it is a tie: the stated tolerance of a deterministic run,
  /// or the band of a claim of no difference.
  double tolerance = 0.0;
  int n = 1;  ///< independent runs (seeds, or timed repeats) behind `effect`
  /// The runs are deterministic (the same settings give the same numbers),
  /// so the uncertainty is `tolerance` and no minimum of seeds applies.
  bool deterministic = false;
  /// Both sides sit at the metric's bound (success 1, the step limit): a tie
  /// that cannot show a difference.
  bool ceiling = false;
  Predicts predicts = Predicts::Higher;
};

/// "confirms", "refutes" or "inconclusive" by the rule: inconclusive at a
/// ceiling or with fewer than kMinSeeds seeds (a seeded comparison);
/// otherwise with m = 2 standard_error + tolerance, Higher confirms when
/// effect > m and refutes when effect < -m (Lower mirrored), Same confirms
/// when |effect| + 2 standard_error <= tolerance and refutes when
/// |effect| - 2 standard_error > tolerance; anything else is inconclusive.
std::string judge(const Evidence& e);
/// A claim of several parts: "confirms" when every part confirms,
/// "refutes" when at least one refutes and none confirms, "partly" when
/// some confirm and some refute, else "inconclusive". Error when empty.
std::string judge(const std::vector<Evidence>& parts);

/// The standard error of the mean of `values`: the sample standard
/// deviation over √n; 0 for fewer than 2 values.
double standard_error(const std::vector<double>& values);
/// The standard error of a median over n seeds from its quartiles: the
/// spread σ ≈ (q3 - q1) / 1.349 of a normal, times 1.2533 / √n.
double median_standard_error(double q1, double q3, int n);
/// Evidence (Predicts::Higher) for mean(a) - mean(b) over independent
/// seeds: standard error sqrt(se(a)² + se(b)²), n the smaller size.
Evidence mean_difference(std::string name, std::string what, const std::vector<double>& a,
                         const std::vector<double>& b);
/// The same from summaries: means, sample standard deviations, seeds.
Evidence mean_difference(std::string name, std::string what, double mean_a, double sd_a, int n_a,
                         double mean_b, double sd_b, int n_b);

/// One measured statement about an experiment, with the numbers it quotes.
struct Finding {
  std::string text;  ///< one to three sentences built from the numbers
  /// Every number `text` quotes, by a short name ("reward_k1"), exactly as
  /// printed in the text by format_quoted.
  std::vector<std::pair<std::string, double>> numbers;
  /// What the measurement says about the claim it tests: "confirms",
  /// "refutes", "partly", "inconclusive", or "" when it tests no claim.
  std::string verdict;
  /// The id of the claim tested (questions.hpp), or "" when none.
  std::string claim;
  /// The id of the question an untested finding answers; "" stands for the
  /// first question of its experiment's spec. Empty when `claim` is set (the
  /// claim's questions show it).
  std::string question;
  /// What the verdict rests on; verdict == judge(evidence) when not empty.
  std::vector<Evidence> evidence;
};

struct ExperimentTable {
  std::string suffix;   ///< "" for the main table; written as <name>[-<suffix>].csv
  std::string caption;  ///< one line saying what the table holds
  CsvTable table;
};

struct ExperimentResult {
  std::string name;  ///< e.g. "mpc-lqr-iter"; run_experiment sets it from the spec
  std::vector<ExperimentTable> tables;
  std::vector<Finding> findings;

  /// The table with `suffix`; Error naming the experiment and the suffix.
  const ExperimentTable& table(const std::string& suffix) const;
};

/// Numbers as findings print them: 4 significant digits, no exponent for
/// magnitudes in [1e-3, 1e7), integers without a decimal point.
std::string format_quoted(double v);

/// Builds a Finding's text and numbers together:
///   FindingBuilder f;
///   f << "1 iteration gives " << f.num("reward_k1", r1) << " ...";
///   f.add(evidence);                                     // what the verdict rests on
///   Finding x = f.judged("lqr-iter-balance");            // verdict = judge(evidence)
///   Finding y = g.note("3.1");                           // answers a question
class FindingBuilder {
 public:
  FindingBuilder& operator<<(const std::string& text);
  /// The number as it will appear in the text (format_quoted), recorded.
  std::string num(const std::string& name, double value);
  /// Records a comparison the verdict rests on; judged() shows it.
  void add(Evidence e);
  /// The finding, testing claim `claim` with the verdict judge() gives the
  /// added evidence; closes the text's last sentence with a parenthesis
  /// giving, per comparison, its effect, its uncertainty and n ("(evidence:
  /// <what> 0.25 ± 0.1 (2 s.e.), n = 5)."), recorded as <name>_effect,
  /// _2se or _tolerance, and _n. Error when no evidence was added.
  Finding judged(std::string claim);
  /// The finding, testing claim `claim` (an id of claims()) with `verdict`;
  /// without arguments it tests nothing and answers the experiment's first
  /// question. Error for a verdict other than confirms/refutes/partly/
  /// inconclusive/"", a verdict without a claim, or a verdict other than
  /// judge() of the added evidence.
  Finding done(std::string verdict = "", std::string claim = "");
  /// The finding, testing no claim, answering the question `question_id`.
  Finding note(std::string question_id);

 private:
  Finding finding_;
};

/// The machine's state when a timing starts.
struct MachineLoad {
  double load_average = -1.0;  ///< over the last minute (/proc/loadavg); -1 when unknown
  int hardware_threads = 0;    ///< std::thread::hardware_concurrency()
};
MachineLoad machine_load();

/// Appends to a finding whose verdict rests on wall time the load the
/// machine had when the timing started (" Timed at a load average of L over
/// the last minute on N hardware threads."), recording both numbers as
/// "load_average" and "hardware_threads"; nothing when the load is unknown.
void add_load_note(Finding& f, const MachineLoad& load);

// ------------------------------------------------------------------ figures

/// One set of points of a panel: column `y` of a table against column `x`.
struct Series {
  /// Image: heat-map cells at (x, y) coloured by column `z` (a HeatMap
  /// panel); Vectors: an arrow centred on (x, y) along (dx, dy) columns.
  enum class Style { LinesPoints, Lines, DashedLines, Points, Steps, ErrorBars, Image, Vectors };
  /// Column of the x values; "" plots against the row number, with tick
  /// labels from `xtics`.
  std::string x;
  /// Column of the y values. A name ending in '*' is a pattern: one series
  /// per column that starts with the rest, in table order, each titled
  /// `title` with "{}" replaced by what follows the prefix (a column with a
  /// '~' in its name, a figure's derived one, is never matched).
  std::string y;
  std::string title;  ///< legend entry
  Style style = Style::LinesPoints;
  std::string y_low, y_high;  ///< ErrorBars: the columns of each bar's ends
  /// When set, only the rows whose column `where` compares to `value`.
  std::string where;
  enum class Compare { Equal, Greater } compare = Compare::Equal;
  double value = 0.0;
  /// With x "": the columns whose values label the ticks ("label" for the
  /// table's label column), joined by ", ".
  std::vector<std::string> xtics;
  /// > 1: y drawn as its trailing moving average over this many rows of the
  /// table (moving_average in lab/plot.hpp; fewer rows at the start).
  int smooth = 0;
  std::string z;       ///< Image: the column of each cell's value
  std::string dx, dy;  ///< Vectors: the columns of each arrow's direction
};

struct Panel {
  std::string xlabel;
  std::string ylabel;
  std::vector<Series> series;
  bool logx = false;
  bool logy = false;
  /// Plot: lines and points on autoscaled axes (a non-negative quantity's
  /// axis starts at 0 or above, one within [0, 1] stays within it);
  /// HeatMap: square cells (Image series) in row/column coordinates, row 0
  /// at the top, one colour scale for every HeatMap panel of the figure.
  enum class Kind { Plot, HeatMap } kind = Kind::Plot;
  /// Series with x "" (categories): the categories down the y axis, first
  /// at the top, their values along x (long labels stay readable).
  bool horizontal = false;
  /// The value axis reaches 0 (a rate whose differences a cut axis would
  /// exaggerate).
  bool include_zero = false;
};

/// The figure of one table of an experiment.
struct Figure {
  std::string table;  ///< the table's suffix ("" for the main table)
  std::string title;
  std::vector<Panel> panels;
  int columns = 1;  ///< panels per row, left to right
};

/// The y columns of a series in `table` (a pattern in `y` expanded, in table
/// order), after checking that every column it reads (x, y, bar ends,
/// filter, tick labels) exists; Error naming `where` (experiment and
/// figure) and the column when one is missing or a pattern matches nothing.
std::vector<std::string> series_columns(const Series& s, const CsvTable& table,
                                        const std::string& where);

// -------------------------------------------------------------------- specs

/// Measured wall seconds of a run on this project's 2-core machine (with
/// another experiment beside it, as in `report --jobs 2`), rounded up to
/// whole seconds; they order the report's start and weigh its ETA, nothing
/// else. The default, 1 s per profile, is what most experiments measure.
struct ExpectedSeconds {
  double tiny = 1.0, quick = 1.0, full = 1.0;
  double at(ExperimentProfile p) const {
    return p == ExperimentProfile::Tiny ? tiny : p == ExperimentProfile::Quick ? quick : full;
  }
};

/// One piece of an experiment's work that runs on its own — one training run
/// at one setting and seed, say — on any thread, process or MPI rank. Its
/// output is an ExperimentResult holding tables only; the experiment's
/// `combine` turns every cell's output into the experiment's result.
struct Cell {
  std::string id;  ///< unique within the experiment ("mcts/seed-2"): [A-Za-z0-9=._/-]
  double expected_seconds = 1.0;  ///< wall seconds on the project's machine, for scheduling
  std::size_t index = 0;          ///< its place in the experiment's cells (set by experiment_cells)
};

/// Everything about one experiment but its results.
struct ExperimentSpec {
  std::string name;    ///< "mpc-lqr-iter": lower case, words joined by '-'
  std::string family;  ///< one of families(): "mpc", "dyna", "search", "muzero"
  std::string title;   ///< what it measures, one line
  /// Ids of the questions it answers (questions.hpp), the main one first.
  std::vector<std::string> questions;
  std::vector<ExperimentParam> params;  ///< what a config may override
  std::vector<Figure> figures;          ///< at most one per table
  int default_threads = 1;
  ExpectedSeconds expected_seconds;
  /// True when a finding depends on wall time (thread scaling, time per
  /// step): the report runs it with the machine to itself.
  bool measures_time = false;
  /// Runs it. Called by run_experiment after the settings are validated.
  /// A spec that splits into cells leaves it empty: run_experiment then runs
  /// the cells on settings.threads threads and combines them.
  std::function<ExperimentResult(const ExperimentSettings&)> run;
  /// How it splits into cells (cells.hpp). All three set, or none: then the
  /// experiment is one cell, run by `run`. The cells' outputs must not
  /// depend on which thread or process ran them, so `combine` gives the same
  /// result for any schedule.
  std::function<std::vector<Cell>(const ExperimentSettings&)> cells;
  /// Runs cell `cell` (one of cells(settings)), with settings.threads = 1.
  std::function<ExperimentResult(const ExperimentSettings&, const Cell& cell)> run_cell;
  /// The result from every cell's output, in cells() order.
  std::function<ExperimentResult(const ExperimentSettings&, const std::vector<ExperimentResult>&)>
      combine;
  bool splits() const { return static_cast<bool>(cells); }
};

/// The families in the report's order.
const std::vector<std::string>& families();

/// Adds a spec to the registry (at static initialisation). Error (at start
/// up) for a repeated name, an unknown family or question id, or a spec
/// without a run function or with only some of cells, run_cell, combine.
struct Registration {
  explicit Registration(ExperimentSpec spec);
};

/// Every registered experiment, by family (families() order), then name.
const std::vector<const ExperimentSpec*>& experiments();
/// The names of experiments(), in that order.
std::vector<std::string> experiment_names();
/// The spec named `name`; Error naming it and listing the valid ones.
const ExperimentSpec& find_experiment(const std::string& name);

/// Validates `settings` (and its params against spec.params), runs the
/// experiment and checks the result against its spec: every figure's table
/// and columns exist, every finding's claim or question is known and one of
/// the spec's, every verdict has a claim. Error naming what is wrong.
ExperimentResult run_experiment(const ExperimentSpec& spec, const ExperimentSettings& settings);

/// The check run_experiment applies to a result (exposed for tests).
void check_result(const ExperimentSpec& spec, const ExperimentResult& result);

/// The question a finding of `spec` is shown under when it tests no claim.
const std::string& finding_question(const ExperimentSpec& spec, const Finding& finding);

}  // namespace lookahead::lab
