// `lookahead report`: the document. Claims at a glance, then every question
// (lab/questions.hpp) with the experiments whose specs answer it: their
// figures, small tables and the findings that bear on it (by claim id, or
// by the question an untested finding names).
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <lookahead/lab/questions.hpp>

#include <lookahead/lab/report.hpp>

namespace lookahead::lab::report {

namespace {

// A table as report rows: numbers by format_quoted, "—" for a NaN (no value:
// never reached, or not defined for the row), the label column first.
void table_cells(const CsvTable& t, std::size_t max_rows, std::vector<std::string>& header,
                 std::vector<std::vector<std::string>>& rows) {
  if (!t.labels.empty()) header.push_back("label");
  for (const auto& h : t.header) header.push_back(h);
  for (std::size_t r = 0; r < std::min(max_rows, t.rows.size()); ++r) {
    std::vector<std::string> row;
    if (!t.labels.empty()) row.push_back(t.labels[r]);
    for (double v : t.rows[r]) row.push_back(std::isnan(v) ? "—" : lab::format_quoted(v));
    rows.push_back(std::move(row));
  }
}

std::string verdict_mark(const std::string& v) {
  if (v == "confirms") return "**confirmed**";
  if (v == "refutes") return "**refuted**";
  if (v == "partly") return "**partly confirmed**";
  if (v == "inconclusive") return "**inconclusive**";
  return "";
}

// The smallest n the verdict rests on ("det." for deterministic runs only).
std::string evidence_n(const lab::Finding& f) {
  int n = -1;
  for (const auto& e : f.evidence)
    if (!e.deterministic) n = n < 0 ? e.n : std::min(n, e.n);
  if (n >= 0) return std::to_string(n);
  return f.evidence.empty() ? "—" : "det.";
}

std::string finding_item(const lab::Finding& f) {
  std::string s = f.text;
  if (!f.verdict.empty())
    s += " (" + verdict_mark(f.verdict) + ": " + lab::find_claim(f.claim).text + ")";
  return s;
}

bool answers(const lab::ExperimentSpec& spec, const std::string& question_id) {
  return std::find(spec.questions.begin(), spec.questions.end(), question_id) !=
         spec.questions.end();
}

// Does finding `f` of `spec` bear on question `q`?
bool bears_on(const lab::ExperimentSpec& spec, const lab::Finding& f, const lab::Question& q) {
  if (!answers(spec, q.id)) return false;
  if (f.claim.empty()) return lab::finding_question(spec, f) == q.id;
  return std::find(q.claims.begin(), q.claims.end(), f.claim) != q.claims.end();
}

std::string load_text(double v) {
  return v < 0 ? "unknown" : lab::format_quoted(v);
}

}  // namespace

ReportDocument build_document(const ReportInputs& in) {
  ReportDocument doc;
  doc.title = "lookahead report";
  const auto& plan = in.config->plan;
  const auto& outcomes = *in.outcomes;

  doc.heading(1, "lookahead report: planning with models, answered by measurement");
  std::ostringstream intro;
  intro << "Profile **" << lab::to_string(in.config->profile) << "**, " << plan.size()
        << " experiments, " << in.config->jobs << " in parallel, wall time "
        << lab::format_quoted(in.wall_seconds) << " s on "
        << in.machine.value("cpu", std::string("an unknown CPU")) << " ("
        << in.machine.value("hardware_threads", 0u) << " hardware threads), lookahead "
        << LOOKAHEAD_VERSION << ", started " << in.started << ". Command: `" << in.command_line
        << "`. Every sentence below is generated from this run's numbers (summary.json lists "
           "each quoted number). An experiment whose findings rest on wall time ran with no "
           "other experiment beside it (it says so, with the machine's load); the timing "
           "columns of the others were measured while other experiments ran.";
  doc.paragraph(intro.str());
  doc.contents();

  // Verdicts at a glance: every finding that tests a claim, under the first
  // question of its spec that asks the claim.
  std::vector<std::vector<std::string>> glance;
  int confirms = 0, refutes = 0, partly = 0, inconclusive = 0;
  std::set<const lab::Finding*> counted;
  for (const auto& q : lab::questions()) {
    for (const auto& claim : q.claims) {
      for (std::size_t i = 0; i < plan.size(); ++i) {
        if (!answers(*plan[i].spec, q.id)) continue;
        for (const auto& f : outcomes[i].result.findings) {
          if (f.claim != claim || !counted.insert(&f).second) continue;
          confirms += f.verdict == "confirms";
          refutes += f.verdict == "refutes";
          partly += f.verdict == "partly";
          inconclusive += f.verdict == "inconclusive";
          glance.push_back({q.id, lab::find_claim(claim).text, verdict_mark(f.verdict),
                            evidence_n(f), plan[i].spec->name});
        }
      }
    }
  }
  doc.heading(2, "Claims at a glance", "glance");
  std::ostringstream g;
  g << "Of the " << confirms + refutes + partly + inconclusive << " textbook claims tested, "
    << confirms << " were confirmed, " << refutes << " refuted, " << partly
    << " partly confirmed and " << inconclusive
    << " inconclusive by this run. A claim is confirmed or refuted only when its effect clears "
       "its uncertainty (2 standard errors over at least "
    << lab::kMinSeeds
    << " seeds, or a stated tolerance for a deterministic run); n is the fewest independent "
       "runs (seeds, rollouts or timed steps) behind the verdict, \"det.\" a deterministic "
       "run.";
  doc.paragraph(g.str());
  if (!glance.empty()) doc.table({"question", "claim", "verdict", "n", "experiment"}, glance);

  std::set<std::string> shown;  // experiments whose figures are already in the report
  int task = 0;
  for (const auto& q : lab::questions()) {
    if (q.task != task) {
      task = q.task;
      doc.heading(2, lab::task_title(task), "task" + std::to_string(task));
    }
    doc.heading(3,
                (q.number == "extra" ? std::string("Beyond the questions") : "Q" + q.number) +
                    ". " + q.text,
                "q" + std::to_string(q.task) + "-" + q.number);
    if (!q.answer.empty()) doc.paragraph("**In short.** " + q.answer);
    if (!q.claims.empty()) {
      std::vector<std::string> items;
      for (const auto& c : q.claims) items.push_back("Claim: " + lab::find_claim(c).text);
      doc.bullets(items);
    }
    bool any = false;
    for (std::size_t i = 0; i < plan.size(); ++i) {
      const lab::ExperimentSpec& spec = *plan[i].spec;
      if (!answers(spec, q.id)) continue;
      any = true;
      const Outcome& o = outcomes[i];
      const lab::ExperimentResult& e = o.result;
      const bool first = shown.insert(spec.name).second;
      if (first) {
        doc.heading(4, "`" + spec.name + "`: " + spec.title, "exp-" + spec.name);
        if (spec.measures_time)
          doc.paragraph(
              "Timed with the machine to itself: no other experiment ran beside it "
              "(load average over 1 minute " +
              load_text(o.load_at_start) + " at its start, " + load_text(o.load_at_end) +
              " at its end).");
        const auto& files = in.files.at(spec.name);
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
        doc.paragraph("Measured by [`" + spec.name + "`](#exp-" + spec.name + ") above.");
      }
      std::vector<std::string> items;
      for (const auto& f : e.findings)
        if (bears_on(spec, f, q)) items.push_back(finding_item(f));
      if (items.empty())
        items.push_back("No finding of `" + spec.name + "` bears on this question.");
      doc.bullets(items);
    }
    // Experiments of the build that would answer it but were not run.
    bool in_build = false;
    for (const lab::ExperimentSpec* spec : lab::experiments()) {
      if (!answers(*spec, q.id)) continue;
      in_build = true;
      const bool planned =
          std::any_of(plan.begin(), plan.end(), [&](const Planned& p) { return p.spec == spec; });
      if (!planned)
        doc.paragraph("`" + spec->name +
                      "` was not run (disabled in the config, or left out by --only).");
    }
    if (!any && !in_build) doc.paragraph("No experiment of this build answers it.");
  }

  doc.heading(2, "Rerunning a figure", "rerun");
  doc.paragraph("Each experiment is also a command of its own; it writes the same CSV and figure:");
  std::ostringstream cmds;
  for (const auto& p : plan)
    cmds << "lookahead experiment " << p.spec->name << " --profile "
         << lab::to_string(p.settings.profile) << "\n";
  doc.code(cmds.str());
  std::vector<std::vector<std::string>> runs;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Outcome& o = outcomes[i];
    runs.push_back({plan[i].spec->name, plan[i].spec->family, lab::format_quoted(o.wall_seconds),
                    std::to_string(plan[i].settings.threads),
                    std::to_string(o.others_at_start) + " / " + std::to_string(o.others_at_end),
                    load_text(o.load_at_start) + " / " + load_text(o.load_at_end)});
  }
  doc.heading(2, "Run details", "details");
  doc.paragraph(
      "Beside: how many other experiments were running when it started / ended; "
      "load: the machine's 1-minute load average at those moments.");
  doc.table({"experiment", "family", "wall seconds", "threads", "beside", "load"}, runs);
  const Makespan m = simulated_makespan(plan, outcomes);
  if (m.cells > 0) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& r : m.rows)
      rows.push_back({std::to_string(r.workers), lab::format_quoted(r.seconds),
                      lab::format_quoted(r.lower_bound)});
    doc.paragraph("On more processes (`mpirun`, docs/distributed.md): the " +
                  std::to_string(m.cells) + " cells run here took " +
                  lab::format_quoted(m.total_seconds) + " s in all, the longest `" + m.longest +
                  "` " + lab::format_quoted(m.longest_seconds) +
                  " s. Scheduled longest first onto more workers (each cell as long as it took "
                  "here), the report's cells would take:");
    doc.table({"workers", "simulated seconds", "lower bound"}, rows);
  }
  return doc;
}

}  // namespace lookahead::lab::report
