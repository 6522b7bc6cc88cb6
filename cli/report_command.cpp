// `lookahead report`: runs the experiments of every task through the same
// code paths as `lookahead experiment`, then writes a report organised by the
// homework's questions (index.md, index.html, summary.json, figures/, data/)
// into a temporary directory and swaps it into place, so an interrupted run
// never leaves a half-written report and never destroys the previous one.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <stdio.h>
#include <sys/utsname.h>
#include <unistd.h>
#include <cerrno>
#include <csignal>

#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/experiment.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "config.hpp"
#include "experiment_output.hpp"
#include "report_document.hpp"
#include "report_questions.hpp"

namespace lookahead::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kSchema = "lookahead-report/1";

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
  // Which flags were given (they override the config file).
  bool profile_set = false, seeds_set = false, jobs_set = false, seed_set = false;
};

struct Planned {
  const ExperimentFamily* family = nullptr;
  std::string name;
  ExperimentSettings settings;
};

struct Outcome {
  ExperimentResult result;
  double wall_seconds = 0.0;
  std::string error;
};

// ------------------------------------------------------------ configuration

struct ReportConfig {
  std::string source = "(defaults)";
  ExperimentProfile profile = ExperimentProfile::Quick;
  int seeds = 0, jobs = 2;
  long long seed = 0;
  std::vector<Planned> plan;
  nlohmann::json as_json;  // what was run, for summary.json
};

// Default threads per experiment: one (jobs run experiments side by side),
// except where parallel hardware is the question, a fit needs many solves, or
// many independent training runs would otherwise leave a core idle at the end.
int default_threads(const std::string& name) {
  return name == "mpc-batch" || name == "mpc-terminal-value" || name == "muzero-agents" ||
                 name == "muzero-ablation"
             ? 2
             : 1;
}

// Wall seconds of each experiment in a report on this project's 2-core
// machine with --jobs 2 (quick: the session-3 report, idle; full: the
// session-4 report, 1 h 05 min), at least 1. They weigh the start order and
// the ETA only; tiny uses the quick numbers, an unknown name 10 s.
double expected_seconds(const std::string& name, ExperimentProfile profile) {
  struct Cost {
    const char* name;
    double quick, full;
  };
  static const Cost costs[] = {
      {"mpc-lqr-iter", 1, 1},      {"mpc-horizon", 1, 1},           {"mpc-batch", 1, 1},
      {"mpc-init", 1, 1},          {"mpc-episode", 1, 1},           {"mpc-no-model", 3, 5},
      {"mpc-learned", 1, 1},       {"mpc-terminal-value", 48, 142}, {"dyna-planning", 1, 2},
      {"dyna-maze", 1, 1},         {"dyna-ps-maze", 1, 20},         {"dyna-slippery", 18, 62},
      {"dyna-improvements", 4, 8}, {"dyna-changing-maze", 1, 1},    {"search-trace", 1, 1},
      {"search-ucb-c", 4, 31},     {"search-simulations", 2, 11},   {"search-rollouts", 1, 1},
      {"search-priors", 2, 28},    {"search-temperature", 1, 4},    {"search-vs-exhaustive", 4, 45},
      {"search-pendulum", 3, 6},   {"muzero-agents", 131, 2345},    {"muzero-ablation", 205, 3930}};
  for (const Cost& c : costs)
    if (name == c.name) return profile == ExperimentProfile::Full ? c.full : c.quick;
  return 10.0;
}

// The order in which experiments start: by `weight` (expected seconds),
// the longest first, so that the last one to finish is a short one. The
// results do not depend on it.
std::vector<std::size_t> start_order(const std::vector<double>& weight) {
  std::vector<std::size_t> order(weight.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return weight[a] > weight[b]; });
  return order;
}

ReportConfig load_report_config(const ReportArgs& a, const std::vector<ExperimentFamily>& fams) {
  ReportConfig rc;
  ConfigFile file = a.config.empty() ? ConfigFile() : ConfigFile::load(a.config);
  rc.source = file.source();
  ConfigSection root = file.root();
  std::string profile = "quick";
  root.read("profile", profile, {"tiny", "quick", "full"});
  root.read("seeds", rc.seeds, 0, 1000);
  root.read("jobs", rc.jobs, 1, 64);
  root.read("seed", rc.seed, 0, (1LL << 62));
  std::vector<std::string> names_all;
  for (const auto& f : fams)
    for (const auto& n : f.experiments) names_all.push_back(n);
  if (a.profile_set) profile = a.profile;
  if (a.seeds_set) rc.seeds = a.seeds;
  if (a.jobs_set) rc.jobs = a.jobs;
  if (a.seed_set) rc.seed = a.seed;
  rc.profile = parse_experiment_profile(profile, "--profile");
  if (rc.jobs < 1) throw make_error("--jobs: ", rc.jobs, " must be at least 1");
  if (rc.seeds < 0) throw make_error("--seeds: ", rc.seeds, " must be 0 (the default) or more");

  // --only: experiment or family names, comma separated.
  std::set<std::string> only;
  if (!a.only.empty()) {
    for (const auto& item : split(a.only, ',')) {
      bool known = std::find(names_all.begin(), names_all.end(), item) != names_all.end();
      for (const auto& f : fams) known = known || f.name == item;
      if (!known) {
        std::vector<std::string> valid;
        for (const auto& f : fams) valid.push_back(f.name);
        for (const auto& n : names_all) valid.push_back(n);
        throw make_error("--only: '", item,
                         "' is not an experiment or family (valid: ", join(valid), ")");
      }
      only.insert(item);
    }
  }

  ConfigSection exps = root.section("experiment");
  // Every [experiment.<name>] must name an experiment of this build.
  for (const auto& k : exps.keys())
    if (std::find(names_all.begin(), names_all.end(), k) == names_all.end())
      throw make_error(rc.source, ": [experiment.", k,
                       "] is not an experiment (valid: ", join(names_all), ")");
  nlohmann::json run_list = nlohmann::json::array();
  for (const auto& f : fams) {
    for (const auto& name : f.experiments) {
      ConfigSection sec = exps.section(name);
      bool enabled = true;
      sec.read("enabled", enabled);
      Planned p;
      p.family = &f;
      p.name = name;
      p.settings.profile = rc.profile;
      p.settings.seeds = rc.seeds;
      p.settings.seed = static_cast<std::uint64_t>(rc.seed);
      p.settings.threads = default_threads(name);
      sec.read("threads", p.settings.threads, 1, 64);
      sec.read("seeds", p.settings.seeds, 0, 1000);
      // Every other key is one of the experiment's own settings.
      const std::vector<ExperimentParam> spec = f.params(name);
      for (const auto& key : sec.keys()) {
        if (key == "enabled" || key == "threads" || key == "seeds") continue;
        const bool in_spec = std::any_of(spec.begin(), spec.end(),
                                         [&](const ExperimentParam& q) { return q.key == key; });
        if (!in_spec) {
          std::vector<std::string> valid{"enabled", "threads", "seeds"};
          for (const auto& q : spec) valid.push_back(q.key);
          throw make_error(rc.source, ": unknown key '", sec.path(key), "' (valid: ", join(valid),
                           ")");
        }
        std::vector<double> values;
        sec.read_numbers(key, values);
        p.settings.params[key] = values;
      }
      try {
        validate_params(name, p.settings.params, spec);
      } catch (const Error& e) {
        throw make_error(rc.source, ": experiment.", e.what());
      }
      const bool chosen = only.empty() || only.count(name) || only.count(f.name);
      if (enabled && chosen) {
        run_list.push_back({{"name", name},
                            {"family", f.name},
                            {"threads", p.settings.threads},
                            {"seeds", p.settings.seeds},
                            {"params", p.settings.params}});
        rc.plan.push_back(std::move(p));
      }
    }
  }
  file.finish();
  if (rc.plan.empty()) throw Error("report: no experiment selected (check --only and 'enabled')");
  rc.as_json = {{"source", rc.source}, {"profile", to_string(rc.profile)},
                {"seeds", rc.seeds},   {"seed", rc.seed},
                {"jobs", rc.jobs},     {"experiments", run_list}};
  return rc;
}

// ------------------------------------------------------------------ running

std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

// Runs the plan on `jobs` workers. Each experiment is deterministic given
// its settings, so the results do not depend on the order or the workers
// (timing columns aside).
std::vector<Outcome> run_plan(std::vector<Planned>& plan, int jobs, bool quiet) {
  const std::size_t n = plan.size();
  std::vector<Outcome> outcomes(n);
  auto fraction = std::make_unique<std::atomic<double>[]>(n);
  auto state = std::make_unique<std::atomic<int>[]>(n);  // 0 waiting, 1 running, 2 done
  for (std::size_t i = 0; i < n; ++i) {
    fraction[i] = 0.0;
    state[i] = 0;
    plan[i].settings.progress = [&fraction, i](int done, int total) {
      if (total > 0) fraction[i] = std::clamp(double(done) / total, 0.0, 1.0);
    };
  }
  // Expected times order the start and weigh each experiment's progress in the ETA.
  std::vector<double> weight(n);
  double total_weight = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    total_weight += weight[i] = expected_seconds(plan[i].name, plan[i].settings.profile);
  const std::vector<std::size_t> order = start_order(weight);
  std::atomic<std::size_t> next{0};
  std::mutex m;
  std::condition_variable cv;
  std::atomic<int> finished{0};
  const auto start = Clock::now();
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next++;
      if (k >= n) return;
      const std::size_t i = order[k];
      state[i] = 1;
      const auto t0 = Clock::now();
      try {
        outcomes[i].result = plan[i].family->run(plan[i].name, plan[i].settings);
      } catch (const std::exception& e) {
        outcomes[i].error = e.what();
      }
      outcomes[i].wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      fraction[i] = 1.0;
      state[i] = 2;
      ++finished;
      cv.notify_all();
    }
  };
  // Progress: a live line on a terminal, plain lines every 15 s and at each
  // finished experiment in a log.
  const bool tty = ::isatty(2) == 1;
  auto line = [&](bool final_line) {
    double done = 0;
    std::string running;
    for (std::size_t i = 0; i < n; ++i) {
      done += weight[i] * fraction[i];
      if (state[i] == 1)
        running += (running.empty() ? "" : ", ") + plan[i].name + " " +
                   std::to_string(static_cast<int>(100 * fraction[i])) + "%";
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    const double frac = done / total_weight;
    const double eta = frac > 0.01 ? elapsed * (1 - frac) / frac : NAN;
    std::ostringstream os;
    os << "report: " << finished.load() << "/" << n << " experiments"
       << (running.empty() ? "" : " | " + running) << " | elapsed " << clock_text(elapsed)
       << " | ETA " << (final_line ? "0:00" : clock_text(eta));
    return os.str();
  };
  std::thread monitor;
  if (!quiet) {
    monitor = std::thread([&] {
      std::unique_lock<std::mutex> lock(m);
      int reported = 0;
      auto last_plain = Clock::now();
      while (finished < static_cast<int>(n)) {
        cv.wait_for(lock, std::chrono::milliseconds(tty ? 500 : 1000));
        const int f = finished;
        if (tty) {
          std::cerr << "\r\033[K" << line(false) << std::flush;
        } else if (f != reported || Clock::now() - last_plain > std::chrono::seconds(15)) {
          std::cerr << line(f == static_cast<int>(n)) << "\n" << std::flush;
          last_plain = Clock::now();
        }
        reported = f;
      }
      // On a terminal the live line becomes the final one; a log already
      // has the line of the last finished experiment.
      if (tty || reported != static_cast<int>(n))
        std::cerr << (tty ? "\r\033[K" : "") << line(true) << "\n" << std::flush;
    });
  }
  std::vector<std::thread> workers;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(n)); ++j) workers.emplace_back(worker);
  for (auto& w : workers) w.join();
  cv.notify_all();
  if (monitor.joinable()) monitor.join();
  return outcomes;
}

// ------------------------------------------------------------------ writing

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

nlohmann::json machine_json() {
  nlohmann::json j;
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  j["hostname"] = host;
  j["hardware_threads"] = std::thread::hardware_concurrency();
  std::ifstream cpu("/proc/cpuinfo");
  std::string l;
  while (std::getline(cpu, l))
    if (l.rfind("model name", 0) == 0) {
      j["cpu"] = l.substr(l.find(':') + 2);
      break;
    }
  struct utsname u {};
  if (::uname(&u) == 0) j["os"] = std::string(u.sysname) + " " + u.release;
  return j;
}

// A table as report rows: numbers by format_quoted, "—" for a NaN (no value:
// never reached, or not defined for the row), the label column first.
void table_cells(const CsvTable& t, std::size_t max_rows, std::vector<std::string>& header,
                 std::vector<std::vector<std::string>>& rows) {
  if (!t.labels.empty()) header.push_back("label");
  for (const auto& h : t.header) header.push_back(h);
  for (std::size_t r = 0; r < std::min(max_rows, t.rows.size()); ++r) {
    std::vector<std::string> row;
    if (!t.labels.empty()) row.push_back(t.labels[r]);
    for (double v : t.rows[r]) row.push_back(std::isnan(v) ? "—" : format_quoted(v));
    rows.push_back(std::move(row));
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool finding_matches(const Finding& f, const std::vector<std::string>& words) {
  if (words.empty()) return true;
  const std::string c = lower(f.claim + " " + f.text);
  return std::any_of(words.begin(), words.end(),
                     [&](const std::string& w) { return c.find(lower(w)) != std::string::npos; });
}

std::string verdict_mark(const std::string& v) {
  if (v == "confirms") return "**confirmed**";
  if (v == "refutes") return "**refuted**";
  if (v == "partly") return "**partly confirmed**";
  return "";
}

std::string finding_item(const Finding& f) {
  std::string s = f.text;
  if (!f.verdict.empty()) s += " (" + verdict_mark(f.verdict) + ": " + f.claim + ")";
  return s;
}

struct ReportInputs {
  const ReportConfig* config = nullptr;
  const std::vector<Planned>* plan = nullptr;
  const std::vector<Outcome>* outcomes = nullptr;
  std::map<std::string, std::vector<WrittenTable>> files;  // by experiment, paths relative
  std::string command_line;
  double wall_seconds = 0.0;
  std::string started;
  nlohmann::json machine;
};

ReportDocument build_document(const ReportInputs& in) {
  ReportDocument doc;
  doc.title = "lookahead report";
  const auto& plan = *in.plan;
  const auto& outcomes = *in.outcomes;
  std::map<std::string, std::size_t> index;  // experiment -> plan index
  for (std::size_t i = 0; i < plan.size(); ++i) index[plan[i].name] = i;

  doc.heading(1, "lookahead report: planning with models, answered by measurement");
  std::ostringstream intro;
  intro << "Profile **" << to_string(in.config->profile) << "**, " << plan.size()
        << " experiments, " << in.config->jobs << " in parallel, wall time "
        << format_quoted(in.wall_seconds) << " s on "
        << in.machine.value("cpu", std::string("an unknown CPU")) << " ("
        << in.machine.value("hardware_threads", 0u) << " hardware threads), lookahead "
        << LOOKAHEAD_VERSION << ", started " << in.started << ". Command: `" << in.command_line
        << "`. Every sentence below is generated from this run's numbers (summary.json lists "
           "each quoted number); timings were measured while other experiments ran beside them.";
  doc.paragraph(intro.str());

  // Verdicts at a glance: every finding that tests a claim.
  std::vector<std::vector<std::string>> glance;
  int confirms = 0, refutes = 0, partly = 0;
  std::set<const Finding*> counted;
  for (const auto& q : report_questions()) {
    for (const auto& src : q.sources) {
      const auto it = index.find(src.experiment);
      if (it == index.end()) continue;
      for (const auto& f : outcomes[it->second].result.findings) {
        if (f.verdict.empty() || !finding_matches(f, src.claim_words)) continue;
        if (!counted.insert(&f).second) continue;  // listed under an earlier question
        confirms += f.verdict == "confirms";
        refutes += f.verdict == "refutes";
        partly += f.verdict == "partly";
        glance.push_back({std::to_string(q.task) + "." + q.number, f.claim, verdict_mark(f.verdict),
                          src.experiment});
      }
    }
  }
  doc.heading(2, "Claims at a glance", "glance");
  std::ostringstream g;
  g << "Of the " << confirms + refutes + partly << " textbook claims tested, " << confirms
    << " were confirmed, " << refutes << " refuted and " << partly
    << " partly confirmed by this run.";
  doc.paragraph(g.str());
  if (!glance.empty()) doc.table({"question", "claim", "verdict", "experiment"}, glance);

  std::set<std::string> shown;  // experiments whose figures are already in the report
  int task = 0;
  for (const auto& q : report_questions()) {
    if (q.task != task) {
      task = q.task;
      doc.heading(2, task_title(task), "task" + std::to_string(task));
    }
    const std::string qid = "q" + std::to_string(q.task) + "-" + q.number;
    doc.heading(3,
                (q.number == "extra" ? std::string("Beyond the questions") : "Q" + q.number) +
                    ". " + q.text,
                qid);
    if (!q.claims.empty()) {
      std::vector<std::string> items;
      for (const auto& c : q.claims) items.push_back("Claim: " + c);
      doc.bullets(items);
    }
    for (const auto& src : q.sources) {
      const auto it = index.find(src.experiment);
      if (it == index.end()) {
        doc.paragraph("`" + src.experiment +
                      "` was not run (not in this build, disabled in the config, or left out "
                      "by --only).");
        continue;
      }
      const Outcome& o = outcomes[it->second];
      const ExperimentResult& e = o.result;
      const bool first = shown.insert(e.name).second;
      if (first) {
        doc.heading(4, "`" + e.name + "`: " + e.question, "exp-" + e.name);
        const auto& files = in.files.at(e.name);
        for (std::size_t t = 0; t < e.tables.size(); ++t) {
          const auto& tab = e.tables[t];
          if (!files[t].png.empty()) doc.figure(files[t].png, tab.caption);
          if (tab.table.rows.size() <= 12) {
            std::vector<std::string> header;
            std::vector<std::vector<std::string>> rows;
            table_cells(tab.table, 12, header, rows);
            if (files[t].png.empty()) doc.paragraph(tab.caption);
            doc.table(header, rows);
          } else if (files[t].png.empty()) {
            doc.paragraph(tab.caption);
          }
          doc.paragraph("Data: [" + files[t].csv + "](" + files[t].csv + ") (" +
                        std::to_string(tab.table.rows.size()) + " rows).");
        }
      } else {
        doc.paragraph("Measured by [`" + e.name + "`](#exp-" + e.name + ") above.");
      }
      std::vector<std::string> items;
      for (const auto& f : e.findings)
        if (finding_matches(f, src.claim_words)) items.push_back(finding_item(f));
      if (first) {
        // Findings no question of this experiment claims are shown here.
        for (const auto& f : e.findings) {
          bool claimed = false;
          for (const auto& q2 : report_questions())
            for (const auto& s2 : q2.sources)
              if (s2.experiment == e.name && finding_matches(f, s2.claim_words)) claimed = true;
          if (!claimed) items.push_back(finding_item(f));
        }
      }
      if (items.empty()) items.push_back("No finding of `" + e.name + "` bears on this question.");
      doc.bullets(items);
    }
  }

  doc.heading(2, "Rerunning a figure", "rerun");
  doc.paragraph("Each experiment is also a command of its own; it writes the same CSV and figure:");
  std::ostringstream cmds;
  for (const auto& p : plan)
    cmds << "lookahead experiment " << p.name << " --profile " << to_string(p.settings.profile)
         << "\n";
  doc.code(cmds.str());
  std::vector<std::vector<std::string>> runs;
  for (std::size_t i = 0; i < plan.size(); ++i)
    runs.push_back({plan[i].name, plan[i].family->name, format_quoted(outcomes[i].wall_seconds),
                    std::to_string(plan[i].settings.threads)});
  doc.heading(2, "Run details", "details");
  doc.table({"experiment", "family", "wall seconds", "threads"}, runs);
  return doc;
}

nlohmann::json summary_json(const ReportInputs& in) {
  const auto& plan = *in.plan;
  const auto& outcomes = *in.outcomes;
  nlohmann::json j;
  j["schema"] = kSchema;
  j["version"] = LOOKAHEAD_VERSION;
  j["command_line"] = in.command_line;
  j["started_utc"] = in.started;
  j["wall_seconds"] = in.wall_seconds;
  j["profile"] = to_string(in.config->profile);
  j["seeds"] = in.config->seeds;
  j["seed"] = in.config->seed;
  j["jobs"] = in.config->jobs;
  j["config"] = in.config->as_json;
  j["machine"] = in.machine;
  nlohmann::json exps = nlohmann::json::array();
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const ExperimentResult& e = outcomes[i].result;
    nlohmann::json x;
    x["name"] = e.name;
    x["family"] = plan[i].family->name;
    x["question"] = e.question;
    x["wall_seconds"] = outcomes[i].wall_seconds;
    x["threads"] = plan[i].settings.threads;
    x["params"] = plan[i].settings.params;
    nlohmann::json tables = nlohmann::json::array();
    const auto& files = in.files.at(e.name);
    for (std::size_t t = 0; t < e.tables.size(); ++t) {
      const auto& tab = e.tables[t];
      tables.push_back({{"suffix", tab.suffix},
                        {"caption", tab.caption},
                        {"csv", files[t].csv},
                        {"figure", files[t].png.empty() ? nlohmann::json(nullptr)
                                                        : nlohmann::json(files[t].png)},
                        {"header", tab.table.header},
                        {"labels", tab.table.labels},
                        {"rows", tab.table.rows}});
    }
    x["tables"] = tables;
    nlohmann::json findings = nlohmann::json::array();
    for (const auto& f : e.findings) {
      nlohmann::json nums = nlohmann::json::array();
      for (const auto& [name, value] : f.numbers)
        nums.push_back({{"name", name}, {"value", value}, {"quoted", format_quoted(value)}});
      findings.push_back(
          {{"text", f.text}, {"verdict", f.verdict}, {"claim", f.claim}, {"numbers", nums}});
    }
    x["findings"] = findings;
    exps.push_back(x);
  }
  j["experiments"] = exps;
  nlohmann::json qs = nlohmann::json::array();
  for (const auto& q : report_questions()) {
    nlohmann::json sources = nlohmann::json::array();
    for (const auto& s : q.sources) sources.push_back(s.experiment);
    qs.push_back({{"task", q.task},
                  {"number", q.number},
                  {"text", q.text},
                  {"claims", q.claims},
                  {"experiments", sources}});
  }
  j["questions"] = qs;
  return j;
}

// True when `dir` may be replaced: absent, empty, or an earlier report.
void check_replaceable(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) throw make_error("--out: '", dir.string(), "' is not a directory");
  if (fs::is_empty(dir)) return;
  const fs::path summary = dir / "summary.json";
  bool ours = false;
  if (fs::exists(summary)) {
    try {
      ours = nlohmann::json::parse(read_text_file(summary.string())).value("schema", "") ==
             std::string(kSchema);
    } catch (const std::exception&) {
      ours = false;
    }
  }
  if (!ours)
    throw make_error("--out: '", dir.string(),
                     "' exists and is not a lookahead report (no summary.json with schema ",
                     kSchema, "); choose another directory so nothing of yours is replaced");
}

// Moves the finished report at `tmp` to `dir`, atomically replacing an
// earlier one (Linux renameat2 RENAME_EXCHANGE), then removes the old one.
void install_report(const fs::path& tmp, const fs::path& dir) {
  if (!fs::exists(dir)) {
    fs::rename(tmp, dir);
    return;
  }
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp);  // now holds the previous report
    return;
  }
  // A file system without exchange: move the old report aside first.
  const fs::path old = tmp.string() + ".old";
  fs::rename(dir, old);
  fs::rename(tmp, dir);
  fs::remove_all(old);
}

// The temporary directory of this process for the report at `dir`.
fs::path temporary_for(const fs::path& dir) {
  return dir.parent_path() / ("." + dir.filename().string() + ".tmp-" + std::to_string(::getpid()));
}

// Removes what a killed earlier run for `dir` left behind: sibling
// directories ".<name>.tmp-<pid>" (and their ".old") whose process is gone.
// Returns how many it removed. Directories of a live process are left alone.
int remove_stale_temporaries(const fs::path& dir) {
  const fs::path parent = dir.parent_path();
  if (!fs::is_directory(parent)) return 0;
  const std::string prefix = "." + dir.filename().string() + ".tmp-";
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(parent)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.rfind(prefix, 0) != 0) continue;
    std::string pid_text = name.substr(prefix.size());
    if (pid_text.size() > 4 && pid_text.compare(pid_text.size() - 4, 4, ".old") == 0)
      pid_text.resize(pid_text.size() - 4);
    if (pid_text.empty() || pid_text.size() > 9 ||
        !std::all_of(pid_text.begin(), pid_text.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const auto pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == ::getpid()) continue;  // removed by the caller before it writes
    if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) {
      std::error_code ec;
      fs::remove_all(entry.path(), ec);
      if (!ec) ++removed;
    }
  }
  return removed;
}

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

int run_report(const ReportArgs& a, const std::string& command_line) {
  const auto families = experiment_families();
  ReportConfig rc = load_report_config(a, families);
  const fs::path out = fs::absolute(a.out);
  check_replaceable(out);
  if (const int stale = remove_stale_temporaries(out); stale > 0 && !a.quiet)
    std::cerr << "report: removed " << stale << " temporary director" << (stale == 1 ? "y" : "ies")
              << " left by an interrupted run\n";
  if (!gnuplot_available())
    throw Error("report: gnuplot is not installed (run scripts/setup; Debian package gnuplot-nox)");
  const std::string started = utc_now();
  const auto t0 = Clock::now();
  if (!a.quiet)
    std::cerr << "report: " << rc.plan.size() << " experiments, profile " << to_string(rc.profile)
              << ", " << rc.jobs << " in parallel -> " << a.out << "\n";
  const std::vector<Outcome> outcomes = run_plan(rc.plan, rc.jobs, a.quiet);
  std::vector<std::string> failed;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (!outcomes[i].error.empty()) failed.push_back(rc.plan[i].name + ": " + outcomes[i].error);
  if (!failed.empty())
    throw make_error("report: ", failed.size(), " experiment(s) failed, no report written (",
                     join(failed, "; "), ")");

  fs::create_directories(out.parent_path());
  const fs::path tmp = temporary_for(out);
  fs::remove_all(tmp);
  fs::create_directories(tmp / "figures");
  fs::create_directories(tmp / "data");
  try {
    ReportInputs in;
    in.config = &rc;
    in.plan = &rc.plan;
    in.outcomes = &outcomes;
    in.command_line = command_line;
    in.started = started;
    in.machine = machine_json();
    for (const auto& o : outcomes) {
      auto files =
          write_experiment_files(o.result, (tmp / "data").string(), (tmp / "figures").string());
      // Paths in the report are relative to it.
      for (auto& f : files) {
        f.csv = fs::relative(f.csv, tmp).string();
        if (!f.png.empty()) f.png = fs::relative(f.png, tmp).string();
      }
      in.files[o.result.name] = files;
    }
    in.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const ReportDocument doc = build_document(in);
    write_file_atomic((tmp / "index.md").string(), render_markdown(doc));
    write_file_atomic((tmp / "index.html").string(), render_html(doc, tmp.string()));
    write_file_atomic((tmp / "summary.json").string(), summary_json(in).dump(1) + "\n");
    std::string latex_note;
    if (a.latex) {
      write_file_atomic((tmp / "report.tex").string(), render_latex(doc));
      if (have_program("pdflatex")) {
        const std::string cmd = "cd '" + tmp.string() +
                                "' && pdflatex -interaction=nonstopmode -halt-on-error report.tex "
                                ">pdflatex.log 2>&1 && pdflatex -interaction=nonstopmode "
                                "-halt-on-error report.tex >>pdflatex.log 2>&1";
        latex_note = std::system(cmd.c_str()) == 0
                         ? "report.pdf written"
                         : "pdflatex failed (see pdflatex.log); report.tex is complete";
      } else {
        latex_note =
            "report.tex written; install pdflatex (Debian: texlive-latex-recommended) for "
            "report.pdf";
      }
    }
    install_report(tmp, out);
    if (!a.quiet) {
      std::cout << "report: " << (out / "index.md").string() << "\n"
                << "        " << (out / "index.html").string() << " (self-contained)\n"
                << "        " << (out / "summary.json").string() << "\n";
      if (!latex_note.empty()) std::cout << "        " << latex_note << "\n";
    }
  } catch (...) {
    std::error_code ec;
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
  cmd->add_option("--out", a->out, "Report directory (default results/report)");
  auto* seeds = cmd->add_option("--seeds", a->seeds,
                                "Seeds per experiment where it averages (default: the profile's)");
  auto* jobs = cmd->add_option("--jobs", a->jobs, "Experiments run in parallel (default 2)");
  auto* seed = cmd->add_option("--seed", a->seed, "Base seed (default 0)");
  cmd->add_option("--config", a->config,
                  "TOML file of settings (see examples/configs/report.toml); unknown keys are "
                  "errors");
  cmd->add_option("--only", a->only,
                  "Comma-separated experiments or families (mpc, dyna, search, muzero) to run");
  cmd->add_flag("--latex", a->latex, "Also write report.tex (and report.pdf with pdflatex)");
  cmd->add_flag("--quiet", a->quiet, "No progress and no summary");
  return [a, profile, seeds, jobs, seed, command_line] {
    a->profile_set = profile->count() > 0;
    a->seeds_set = seeds->count() > 0;
    a->jobs_set = jobs->count() > 0;
    a->seed_set = seed->count() > 0;
    return run_report(*a, command_line);
  };
}

}  // namespace lookahead::cli
