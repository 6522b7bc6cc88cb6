#pragma once
/// \file
/// The shape every experiment family shares (MPC, Dyna-Q, search, MuZero):
/// settings in, named tables of measured numbers and findings out. The CLI
/// writes the tables as CSV, plots them, and `lookahead report` turns the
/// findings into the report's conclusions. Findings are generated from the
/// measured numbers; every number a finding's text quotes is listed in
/// `Finding::numbers` (formatted with format_quoted), so the report can show
/// that each quoted number is one it measured.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/csv.hpp>

namespace lookahead {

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
/// config, `[experiment.<name>]`): a number or a list of numbers.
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
};

/// Error naming "<experiment>.<key>" for a key not in `spec` (listing the
/// valid ones), an empty list, a list where one number is expected, or a
/// value outside its range or not whole when it must be.
void validate_params(const std::string& experiment,
                     const std::map<std::string, std::vector<double>>& params,
                     const std::vector<ExperimentParam>& spec);

/// One measured statement about an experiment, with the numbers it quotes.
struct Finding {
  std::string text;  ///< one to three sentences built from the numbers
  /// Every number `text` quotes, by a short name ("reward_k1"), exactly as
  /// printed in the text by format_quoted.
  std::vector<std::pair<std::string, double>> numbers;
  /// What the measurement says about the textbook claim it tests:
  /// "confirms", "refutes", "partly", or "" when it tests no claim.
  std::string verdict;
  std::string claim;  ///< the claim tested (short), or ""
};

struct ExperimentTable {
  std::string suffix;   ///< "" for the main table; written as <name>[-<suffix>].csv
  std::string caption;  ///< one line saying what the table holds
  CsvTable table;
};

struct ExperimentResult {
  std::string name;      ///< e.g. "mpc-lqr-iter"
  std::string question;  ///< the homework question it answers
  std::vector<ExperimentTable> tables;
  std::vector<Finding> findings;
};

/// Numbers as findings print them: 4 significant digits, no exponent for
/// magnitudes in [1e-3, 1e7), integers without a decimal point.
std::string format_quoted(double v);

/// Builds a Finding's text and numbers together:
///   FindingBuilder f;
///   f << "1 iteration gives " << f.num("reward_k1", r1) << " ...";
///   Finding x = f.done("confirms", "claim text");
class FindingBuilder {
 public:
  FindingBuilder& operator<<(const std::string& text);
  /// The number as it will appear in the text (format_quoted), recorded.
  std::string num(const std::string& name, double value);
  Finding done(std::string verdict = "", std::string claim = "");

 private:
  Finding finding_;
};

}  // namespace lookahead
