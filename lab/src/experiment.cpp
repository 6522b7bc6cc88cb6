#include <lookahead/lab/experiment.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <set>
#include <thread>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/lab/cells.hpp>
#include <lookahead/lab/questions.hpp>

namespace lookahead::lab {

std::string to_string(ExperimentProfile profile) {
  switch (profile) {
    case ExperimentProfile::Tiny:
      return "tiny";
    case ExperimentProfile::Quick:
      return "quick";
    case ExperimentProfile::Full:
      return "full";
  }
  return "full";
}

ExperimentProfile parse_experiment_profile(const std::string& text, const std::string& field) {
  if (text == "tiny") return ExperimentProfile::Tiny;
  if (text == "quick") return ExperimentProfile::Quick;
  if (text == "full") return ExperimentProfile::Full;
  throw make_error(field, ": '", text, "' is not a profile (valid: tiny, quick, full)");
}

void ExperimentSettings::validate() const {
  if (threads < 1) throw make_error("threads: ", threads, " must be at least 1");
  if (seeds < 0) throw make_error("seeds: ", seeds, " must be 0 (the profile's default) or more");
}

std::vector<double> ExperimentSettings::list(const std::string& key,
                                             std::vector<double> fallback) const {
  const auto it = params.find(key);
  return it == params.end() ? fallback : it->second;
}

std::vector<int> ExperimentSettings::int_list(const std::string& key,
                                              std::vector<int> fallback) const {
  const auto it = params.find(key);
  if (it == params.end()) return fallback;
  std::vector<int> out;
  for (double v : it->second) out.push_back(static_cast<int>(std::lround(v)));
  return out;
}

double ExperimentSettings::number(const std::string& key, double fallback) const {
  const auto it = params.find(key);
  return it == params.end() || it->second.empty() ? fallback : it->second.front();
}

std::vector<double> ExperimentSettings::sweep(const std::string& experiment, const std::string& key,
                                              std::vector<double> fallback,
                                              std::size_t min_size) const {
  std::vector<double> v = list(key, std::move(fallback));
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  if (v.size() < min_size)
    throw make_error(experiment, ".", key, ": needs at least ", min_size, " different values (got ",
                     v.size(), ")");
  return v;
}

std::vector<int> ExperimentSettings::int_sweep(const std::string& experiment,
                                               const std::string& key,
                                               const std::vector<int>& fallback,
                                               std::size_t min_size) const {
  std::vector<int> out;
  for (const double v : sweep(experiment, key, {fallback.begin(), fallback.end()}, min_size))
    out.push_back(static_cast<int>(std::lround(v)));
  return out;
}

void validate_params(const std::string& experiment,
                     const std::map<std::string, std::vector<double>>& params,
                     const std::vector<ExperimentParam>& spec) {
  for (const auto& [key, values] : params) {
    const auto it = std::find_if(spec.begin(), spec.end(),
                                 [&](const ExperimentParam& p) { return p.key == key; });
    const std::string name = experiment + "." + key;
    if (it == spec.end()) {
      std::vector<std::string> valid;
      for (const auto& p : spec) valid.push_back(p.key);
      throw make_error(name, ": unknown setting (valid: ", valid.empty() ? "none" : join(valid),
                       ")");
    }
    if (values.empty()) throw make_error(name, ": needs at least one value");
    if (!it->list && values.size() != 1)
      throw make_error(name, ": takes one number, not a list of ", values.size());
    for (double v : values) {
      if (!(v >= it->lo && v <= it->hi))
        throw make_error(name, " = ", v, " is out of range [", it->lo, ", ", it->hi, "]");
      if (it->integer && v != std::round(v))
        throw make_error(name, " = ", v, " must be a whole number");
    }
  }
}

std::string judge(const Evidence& e) {
  if (!std::isfinite(e.effect) || !std::isfinite(e.standard_error) || !std::isfinite(e.tolerance))
    return "inconclusive";
  if (e.ceiling) return "inconclusive";
  if (!e.deterministic && e.n < kMinSeeds) return "inconclusive";
  const double se2 = 2.0 * e.standard_error;
  if (e.predicts == Evidence::Predicts::Same) {
    const double gap = std::fabs(e.effect);
    if (gap + se2 <= e.tolerance) return "confirms";
    if (gap - se2 > e.tolerance) return "refutes";
    return "inconclusive";
  }
  const double margin = se2 + e.tolerance;
  const double x = e.predicts == Evidence::Predicts::Higher ? e.effect : -e.effect;
  if (x > margin) return "confirms";
  if (x < -margin) return "refutes";
  return "inconclusive";
}

std::string judge(const std::vector<Evidence>& parts) {
  if (parts.empty()) throw make_error("judge: a verdict needs at least one piece of evidence");
  int confirms = 0, refutes = 0;
  for (const Evidence& e : parts) {
    const std::string v = judge(e);
    confirms += v == "confirms";
    refutes += v == "refutes";
  }
  if (confirms == static_cast<int>(parts.size())) return "confirms";
  if (refutes > 0) return confirms > 0 ? "partly" : "refutes";
  return "inconclusive";
}

Evidence mean_difference(std::string name, std::string what, double mean_a, double sd_a, int n_a,
                         double mean_b, double sd_b, int n_b) {
  Evidence e;
  e.name = std::move(name);
  e.what = std::move(what);
  e.effect = mean_a - mean_b;
  const double va = n_a > 0 ? sd_a * sd_a / n_a : 0.0, vb = n_b > 0 ? sd_b * sd_b / n_b : 0.0;
  e.standard_error = std::sqrt(va + vb);
  e.n = std::min(n_a, n_b);
  return e;
}

double median_standard_error(double q1, double q3, int n) {
  return n > 0 ? 1.2533 * std::fabs(q3 - q1) / 1.349 / std::sqrt(static_cast<double>(n)) : 0.0;
}

double standard_error(const std::vector<double>& values) {
  const std::size_t n = values.size();
  if (n < 2) return 0.0;
  double m = 0.0;
  for (const double v : values) m += v;
  m /= static_cast<double>(n);
  double ss = 0.0;
  for (const double v : values) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
}

Evidence mean_difference(std::string name, std::string what, const std::vector<double>& a,
                         const std::vector<double>& b) {
  auto mean = [](const std::vector<double>& v) {
    double m = 0.0;
    for (const double x : v) m += x;
    return v.empty() ? std::nan("") : m / static_cast<double>(v.size());
  };
  Evidence e;
  e.name = std::move(name);
  e.what = std::move(what);
  e.effect = mean(a) - mean(b);
  e.standard_error = std::hypot(standard_error(a), standard_error(b));
  e.n = static_cast<int>(std::min(a.size(), b.size()));
  return e;
}

std::string format_quoted(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const double a = std::fabs(v);
  if (v == std::round(v) && a < 1e7) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else if (a >= 1e-3 && a < 1e7) {
    // 4 significant digits in fixed notation.
    const int decimals = std::max(0, 3 - static_cast<int>(std::floor(std::log10(a))));
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  } else {
    std::snprintf(buf, sizeof buf, "%.3e", v);
  }
  return buf;
}

FindingBuilder& FindingBuilder::operator<<(const std::string& text) {
  finding_.text += text;
  return *this;
}

std::string FindingBuilder::num(const std::string& name, double value) {
  finding_.numbers.emplace_back(name, value);
  return format_quoted(value);
}

void FindingBuilder::add(Evidence e) {
  if (e.name.empty()) throw make_error("finding evidence: a name is needed");
  finding_.evidence.push_back(std::move(e));
}

Finding FindingBuilder::judged(std::string claim) {
  if (finding_.evidence.empty())
    throw make_error("finding on '", claim, "': judged() needs evidence (add())");
  // Every finding shows what its verdict rests on: effect, uncertainty, n,
  // in a parenthesis closing its last sentence.
  std::string s = " (evidence: ";
  bool first = true;
  for (const Evidence& e : finding_.evidence) {
    s += first ? "" : "; ";
    first = false;
    if (!std::isfinite(e.effect)) {  // a side was not measured: nothing to quote
      s += e.what + " not measured";
      continue;
    }
    s += e.what + " " + num(e.name + "_effect", e.effect);
    if (e.deterministic) {
      s += " (deterministic, tolerance " + num(e.name + "_tolerance", e.tolerance) + ")";
    } else {
      s += " ± " + num(e.name + "_2se", 2.0 * e.standard_error) + " (2 s.e.";
      if (e.tolerance > 0) s += ", tolerance " + num(e.name + "_tolerance", e.tolerance);
      s += ")";
    }
    s += ", n = " + num(e.name + "_n", e.n);
    if (e.ceiling) s += ", both at the ceiling";
  }
  std::string& text = finding_.text;
  if (!text.empty() && text.back() == '.') text.pop_back();
  text += s + ").";
  return done(judge(finding_.evidence), std::move(claim));
}

Finding FindingBuilder::done(std::string verdict, std::string claim) {
  if (!verdict.empty() && verdict != "confirms" && verdict != "refutes" && verdict != "partly" &&
      verdict != "inconclusive")
    throw make_error("finding verdict: '", verdict,
                     "' (valid: confirms, refutes, partly, inconclusive, or empty)");
  if (verdict.empty() != claim.empty())
    throw make_error("finding: a verdict ('", verdict, "') needs a claim id and a claim ('", claim,
                     "') a verdict");
  if (!claim.empty()) find_claim(claim);  // Error for an unknown id
  if (!finding_.evidence.empty() && verdict != judge(finding_.evidence))
    throw make_error("finding on '", claim, "': verdict '", verdict, "' but its evidence gives '",
                     judge(finding_.evidence), "'");
  finding_.verdict = std::move(verdict);
  finding_.claim = std::move(claim);
  Finding out = std::move(finding_);
  finding_ = {};
  return out;
}

Finding FindingBuilder::note(std::string question_id) {
  find_question(question_id);  // Error for an unknown id
  finding_.question = std::move(question_id);
  Finding out = std::move(finding_);
  finding_ = {};
  return out;
}

MachineLoad machine_load() {
  MachineLoad m;
  m.hardware_threads = static_cast<int>(std::thread::hardware_concurrency());
  std::ifstream f("/proc/loadavg");
  double v = -1.0;
  if (f >> v) m.load_average = v;
  return m;
}

void add_load_note(Finding& f, const MachineLoad& load) {
  if (load.load_average < 0) return;
  f.text += " Timed at a load average of " + format_quoted(load.load_average) +
            " over the last minute on " + format_quoted(load.hardware_threads) +
            " hardware threads.";
  f.numbers.emplace_back("load_average", load.load_average);
  f.numbers.emplace_back("hardware_threads", load.hardware_threads);
}

const ExperimentTable& ExperimentResult::table(const std::string& suffix) const {
  for (const auto& t : tables)
    if (t.suffix == suffix) return t;
  throw make_error(name, ": no table '", suffix, "'");
}

// ------------------------------------------------------------------ figures

std::vector<std::string> series_columns(const Series& s, const CsvTable& table,
                                        const std::string& where) {
  auto has = [&](const std::string& c) {
    return c == "label" ? !table.labels.empty() : table.has_column(c);
  };
  auto need = [&](const std::string& c, const char* role) {
    if (!has(c))
      throw make_error(where, ": series '", s.title, "' reads ", role, " column '", c,
                       "', which the table lacks (columns: ", join(table.header), ")");
  };
  std::vector<std::string> out;
  if (!s.x.empty()) need(s.x, "x");
  if (s.y.empty()) throw make_error(where, ": series '", s.title, "' has no y column");
  if (s.y.back() == '*') {
    const std::string prefix = s.y.substr(0, s.y.size() - 1);
    for (const auto& h : table.header)  // a '~' marks a figure's derived column
      if (h.rfind(prefix, 0) == 0 && h.find('~') == std::string::npos) out.push_back(h);
    if (out.empty())
      throw make_error(where, ": series '", s.title, "' pattern '", s.y,
                       "' matches no column (columns: ", join(table.header), ")");
  } else {
    need(s.y, "y");
    out.push_back(s.y);
  }
  if (s.style == Series::Style::ErrorBars) {
    need(s.y_low, "bar");
    need(s.y_high, "bar");
  }
  if (s.style == Series::Style::Image) need(s.z, "cell-value");
  if (s.style == Series::Style::Vectors) {
    need(s.dx, "arrow");
    need(s.dy, "arrow");
  }
  if (!s.where.empty()) need(s.where, "filter");
  for (const auto& c : s.xtics) need(c, "tick-label");
  return out;
}

// -------------------------------------------------------------------- specs

const std::vector<std::string>& families() {
  static const std::vector<std::string> f = {"mpc", "dyna", "search", "muzero"};
  return f;
}

namespace {

// Owns the specs; experiments() is rebuilt (sorted) on the first call after
// a registration. Registrations happen at static initialisation only.
struct Registry {
  std::vector<std::unique_ptr<ExperimentSpec>> specs;
  std::vector<const ExperimentSpec*> sorted;
  bool dirty = false;
};

Registry& registry() {
  static Registry r;
  return r;
}

std::size_t family_rank(const std::string& family) {
  const auto& f = families();
  return static_cast<std::size_t>(std::find(f.begin(), f.end(), family) - f.begin());
}

}  // namespace

Registration::Registration(ExperimentSpec spec) {
  Registry& r = registry();
  const std::string& n = spec.name;
  if (n.empty()) throw Error("experiment spec without a name");
  for (const auto& s : r.specs)
    if (s->name == n) throw make_error("experiment '", n, "' is registered twice");
  if (family_rank(spec.family) == families().size())
    throw make_error("experiment '", n, "': unknown family '", spec.family,
                     "' (valid: ", join(families()), ")");
  if (spec.questions.empty()) throw make_error("experiment '", n, "' answers no question");
  for (const auto& q : spec.questions) find_question(q);
  const int split_parts =
      int(bool(spec.cells)) + int(bool(spec.run_cell)) + int(bool(spec.combine));
  if (split_parts != 0 && split_parts != 3)
    throw make_error("experiment '", n, "' sets only some of cells, run_cell and combine");
  if (!spec.run && split_parts == 0) throw make_error("experiment '", n, "' has no run function");
  if (spec.run && split_parts == 3)
    throw make_error("experiment '", n, "' has both a run function and cells");
  if (spec.default_threads < 1)
    throw make_error("experiment '", n, "': default_threads ", spec.default_threads);
  r.specs.push_back(std::make_unique<ExperimentSpec>(std::move(spec)));
  r.dirty = true;
}

const std::vector<const ExperimentSpec*>& experiments() {
  Registry& r = registry();
  if (r.dirty) {
    r.sorted.clear();
    for (const auto& s : r.specs) r.sorted.push_back(s.get());
    std::sort(r.sorted.begin(), r.sorted.end(),
              [](const ExperimentSpec* a, const ExperimentSpec* b) {
                const auto fa = family_rank(a->family), fb = family_rank(b->family);
                return fa != fb ? fa < fb : a->name < b->name;
              });
    r.dirty = false;
  }
  return r.sorted;
}

std::vector<std::string> experiment_names() {
  std::vector<std::string> out;
  for (const auto* s : experiments()) out.push_back(s->name);
  return out;
}

const ExperimentSpec& find_experiment(const std::string& name) {
  for (const auto* s : experiments())
    if (s->name == name) return *s;
  throw make_error("unknown experiment '", name, "' (valid: ", join(experiment_names()), ")");
}

const std::string& finding_question(const ExperimentSpec& spec, const Finding& finding) {
  return finding.question.empty() ? spec.questions.front() : finding.question;
}

void check_result(const ExperimentSpec& spec, const ExperimentResult& e) {
  const std::string& n = spec.name;
  std::set<std::string> suffixes;
  for (const auto& t : e.tables)
    if (!suffixes.insert(t.suffix).second)
      throw make_error(n, ": two tables named '", t.suffix, "'");
  std::set<std::string> plotted;
  for (const Figure& f : spec.figures) {
    const std::string where = n + " figure '" + f.title + "'";
    if (!plotted.insert(f.table).second)
      throw make_error(where, ": a second figure of table '", f.table, "'");
    const auto it = std::find_if(e.tables.begin(), e.tables.end(),
                                 [&](const ExperimentTable& t) { return t.suffix == f.table; });
    if (it == e.tables.end()) throw make_error(where, ": no table '", f.table, "'");
    if (f.panels.empty()) throw make_error(where, ": no panel");
    for (const Panel& p : f.panels)
      for (const Series& s : p.series) series_columns(s, it->table, where);
  }
  for (const Finding& f : e.findings) {
    const std::string where = n + " finding '" + f.text.substr(0, 60) + "'";
    if (!f.claim.empty()) {
      find_claim(f.claim);
      const auto qs = questions_of_claim(f.claim);
      const bool ours = std::any_of(qs.begin(), qs.end(), [&](const Question* q) {
        return std::find(spec.questions.begin(), spec.questions.end(), q->id) !=
               spec.questions.end();
      });
      if (!ours)
        throw make_error(where, ": claim '", f.claim, "' belongs to no question of the spec (",
                         join(spec.questions), ")");
      if (f.verdict.empty()) throw make_error(where, ": claim '", f.claim, "' without a verdict");
    } else {
      if (!f.verdict.empty()) throw make_error(where, ": a verdict without a claim");
      const std::string& q = finding_question(spec, f);
      if (std::find(spec.questions.begin(), spec.questions.end(), q) == spec.questions.end())
        throw make_error(where, ": question '", q, "' is not one of the spec's (",
                         join(spec.questions), ")");
    }
  }
}

ExperimentResult run_experiment(const ExperimentSpec& spec, const ExperimentSettings& settings) {
  settings.validate();
  validate_params(spec.name, settings.params, spec.params);
  if (spec.splits()) return run_cells(spec, settings);
  ExperimentResult e = spec.run(settings);
  e.name = spec.name;
  check_result(spec, e);
  return e;
}

}  // namespace lookahead::lab
