// `lookahead report`: summary.json — what was run, on which machine, every
// table and every finding with the numbers it quotes, and the questions.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <thread>

#include <sys/utsname.h>
#include <unistd.h>

#include <lookahead/lab/questions.hpp>

#include <lookahead/lab/report.hpp>

namespace lookahead::lab::report {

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

Makespan simulated_makespan(const std::vector<Planned>& plan,
                            const std::vector<Outcome>& outcomes) {
  Makespan m;
  std::vector<double> times;
  for (std::size_t i = 0; i < outcomes.size() && i < plan.size(); ++i)
    for (std::size_t c = 0; c < outcomes[i].cell_seconds.size(); ++c) {
      const double t = outcomes[i].cell_seconds[c];
      if (std::isnan(t)) continue;
      times.push_back(t);
      m.total_seconds += t;
      if (t > m.longest_seconds) {
        m.longest_seconds = t;
        m.longest = plan[i].spec->name + "/" + outcomes[i].cell_ids[c];
      }
    }
  m.cells = times.size();
  for (const int w : {1, 2, 8, 32, 128})
    m.rows.push_back({w, lab::list_schedule_makespan(times, w),
                      std::max(m.longest_seconds, m.total_seconds / w)});
  return m;
}

nlohmann::json summary_json(const ReportInputs& in) {
  const auto& plan = in.config->plan;
  const auto& outcomes = *in.outcomes;
  nlohmann::json j;
  j["schema"] = kSchema;
  j["version"] = LOOKAHEAD_VERSION;
  j["command_line"] = in.command_line;
  j["started_utc"] = in.started;
  j["wall_seconds"] = in.wall_seconds;
  j["profile"] = lab::to_string(in.config->profile);
  j["seeds"] = in.config->seeds;
  j["seed"] = in.config->seed;
  j["jobs"] = in.config->jobs;
  j["config"] = in.config->as_json;
  j["machine"] = in.machine;
  nlohmann::json exps = nlohmann::json::array();
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const lab::ExperimentSpec& spec = *plan[i].spec;
    const Outcome& o = outcomes[i];
    const lab::ExperimentResult& e = o.result;
    nlohmann::json x;
    x["name"] = e.name;
    x["family"] = spec.family;
    x["title"] = spec.title;
    x["questions"] = spec.questions;
    x["measures_time"] = spec.measures_time;
    x["wall_seconds"] = o.wall_seconds;
    x["threads"] = plan[i].settings.threads;
    x["beside"] = {{"at_start", o.others_at_start}, {"at_end", o.others_at_end}};
    x["load_average"] = {{"at_start", o.load_at_start}, {"at_end", o.load_at_end}};
    x["params"] = plan[i].settings.params;
    nlohmann::json cells = nlohmann::json::array();
    for (std::size_t c = 0; c < o.cell_ids.size(); ++c)
      cells.push_back(
          {{"id", o.cell_ids[c]},
           {"seconds", std::isnan(o.cell_seconds[c]) ? nlohmann::json(nullptr)
                                                     : nlohmann::json(o.cell_seconds[c])}});
    x["cells"] = cells;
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
        nums.push_back({{"name", name}, {"value", value}, {"quoted", lab::format_quoted(value)}});
      nlohmann::json evidence = nlohmann::json::array();
      for (const auto& ev : f.evidence)
        evidence.push_back({{"name", ev.name},
                            {"what", ev.what},
                            {"effect", ev.effect},
                            {"standard_error", ev.standard_error},
                            {"tolerance", ev.tolerance},
                            {"n", ev.n},
                            {"deterministic", ev.deterministic},
                            {"ceiling", ev.ceiling},
                            {"predicts", ev.predicts == lab::Evidence::Predicts::Higher  ? "higher"
                                         : ev.predicts == lab::Evidence::Predicts::Lower ? "lower"
                                                                                         : "same"},
                            {"verdict", lab::judge(ev)}});
      findings.push_back({{"text", f.text},
                          {"verdict", f.verdict},
                          {"claim", f.claim},
                          {"claim_text", f.claim.empty() ? "" : lab::find_claim(f.claim).text},
                          {"question", f.claim.empty() ? lab::finding_question(spec, f) : ""},
                          {"numbers", nums},
                          {"evidence", evidence}});
    }
    x["findings"] = findings;
    exps.push_back(x);
  }
  j["experiments"] = exps;
  const Makespan m = simulated_makespan(plan, outcomes);
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : m.rows)
    rows.push_back(
        {{"workers", r.workers}, {"seconds", r.seconds}, {"lower_bound", r.lower_bound}});
  j["makespan"] = {{"cells_measured", m.cells},
                   {"cell_seconds_total", m.total_seconds},
                   {"longest_cell", m.longest},
                   {"longest_cell_seconds", m.longest_seconds},
                   {"simulated", rows},
                   {"note",
                    "list scheduling (longest first) of the cell times measured in this run, "
                    "each as it ran here (beside the other jobs); dispatch overhead included "
                    "where cells ran on MPI ranks"}};
  nlohmann::json qs = nlohmann::json::array();
  for (const auto& q : lab::questions()) {
    nlohmann::json claims = nlohmann::json::array();
    for (const auto& c : q.claims) claims.push_back({{"id", c}, {"text", lab::find_claim(c).text}});
    nlohmann::json answered_by = nlohmann::json::array();
    for (const auto& p : plan)
      if (std::find(p.spec->questions.begin(), p.spec->questions.end(), q.id) !=
          p.spec->questions.end())
        answered_by.push_back(p.spec->name);
    qs.push_back({{"id", q.id},
                  {"task", q.task},
                  {"number", q.number},
                  {"text", q.text},
                  {"answer", q.answer},
                  {"claims", claims},
                  {"experiments", answered_by}});
  }
  j["questions"] = qs;
  return j;
}

}  // namespace lookahead::lab::report
