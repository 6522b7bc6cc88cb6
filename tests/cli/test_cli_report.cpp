// `lookahead report` end to end on the tiny profile: every file, every
// figure the Markdown references, the summary's schema, findings that quote
// the numbers they record, results independent of --jobs, bad input, and an
// interrupted run that leaves the earlier report intact.
#include <cmath>
#include <csignal>
#include <filesystem>
#include <set>
#include <sstream>

#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/lab/experiment.hpp>
#include <lookahead/lab/questions.hpp>

#include "../test_support.hpp"
#include "cli_test_support.hpp"

using namespace lookahead;
using lookahead::test::cli_tmp_dir;
using lookahead::test::contains;
using lookahead::test::run_cli;
namespace fs = std::filesystem;

namespace {

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out.insert(fs::relative(e.path(), dir).string());
  return out;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(cli_report)

BOOST_AUTO_TEST_CASE(tiny_report_has_every_file_and_consistent_numbers) {
  const fs::path dir = cli_tmp_dir("report") / "tiny";
  fs::remove_all(dir);
  const auto r = run_cli("report --profile tiny --jobs 2 --latex --out '" + dir.string() + "'",
                         "tiny", "report");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  BOOST_TEST(contains(r.err, "experiments"));  // progress lines
  for (const char* f : {"index.md", "index.html", "summary.json", "report.tex"})
    BOOST_TEST(fs::exists(dir / f), f);
  // The manifest lists every file of the report, and only those: what a
  // later report may replace.
  std::set<std::string> listed, present;
  {
    std::istringstream manifest(read_text_file((dir / ".lookahead-report").string()));
    std::string line;
    std::getline(manifest, line);
    BOOST_TEST(line == "lookahead-report-manifest/1");
    while (std::getline(manifest, line)) listed.insert(line);
  }
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != ".lookahead-report")
      present.insert(fs::relative(e.path(), dir).generic_string());
  BOOST_TEST(listed == present, boost::test_tools::per_element());
  // Without pdflatex the command says how to get the PDF instead of failing.
  BOOST_TEST((fs::exists(dir / "report.pdf") || contains(r.out, "install pdflatex")), r.out);
  BOOST_TEST(contains(read_text_file((dir / "report.tex").string()), "\\begin{document}"));
  const std::string md = read_text_file((dir / "index.md").string());
  // Every image and data link of the Markdown exists. (A plain scan: GCC 12
  // warns falsely inside <regex> in the sanitizer build.)
  int links = 0;
  for (const std::string prefix : {"](figures/", "](data/"}) {
    for (std::size_t at = md.find(prefix); at != std::string::npos; at = md.find(prefix, at + 1)) {
      const std::size_t start = at + 2, end = md.find(')', start);
      BOOST_REQUIRE(end != std::string::npos);
      const std::string rel = md.substr(start, end - start);
      BOOST_TEST(fs::exists(dir / rel), rel);
      ++links;
    }
  }
  BOOST_TEST(links > 10);
  const std::string html = read_text_file((dir / "index.html").string());
  BOOST_TEST(contains(html, "data:image/png;base64,iVBOR"));  // figures embedded
  BOOST_TEST(!contains(html, "src=\"figures/"));

  const auto j = nlohmann::json::parse(read_text_file((dir / "summary.json").string()));
  BOOST_TEST(j.at("schema").get<std::string>() == "lookahead-report/1");
  for (const char* k : {"version", "command_line", "profile", "config", "machine", "wall_seconds",
                        "seeds", "seed", "jobs", "started_utc", "experiments", "questions"})
    BOOST_TEST(j.contains(k), k);
  BOOST_TEST(j.at("profile").get<std::string>() == "tiny");
  BOOST_REQUIRE(j.at("experiments").size() >= 8u);
  // Every cell's measured time, and the makespan they imply on more workers:
  // one worker takes their sum, none beats its lower bound.
  double cell_total = 0.0;
  for (const auto& e : j.at("experiments"))
    for (const auto& c : e.at("cells")) cell_total += c.at("seconds").get<double>();
  const auto& makespan = j.at("makespan");
  BOOST_TEST(makespan.at("cell_seconds_total").get<double>() == cell_total,
             boost::test_tools::tolerance(1e-9));
  for (const auto& r : makespan.at("simulated")) {
    BOOST_TEST(r.at("seconds").get<double>() >= r.at("lower_bound").get<double>() - 1e-9);
    if (r.at("workers") == 1)
      BOOST_TEST(r.at("seconds").get<double>() == cell_total, boost::test_tools::tolerance(1e-9));
  }
  BOOST_TEST(contains(md, "simulated seconds"));
  // Every question's short answer, once, in the report and in summary.json.
  std::size_t answers = 0;
  for (std::size_t at = 0; (at = md.find("**In short.**", at)) != std::string::npos; ++at)
    ++answers;
  BOOST_TEST(answers == lab::questions().size());
  for (const auto& q : j.at("questions")) BOOST_TEST(!q.at("answer").get<std::string>().empty());
  int findings = 0;
  for (const auto& e : j.at("experiments")) {
    for (const auto& t : e.at("tables")) {
      BOOST_TEST(fs::exists(dir / t.at("csv").get<std::string>()));
      const CsvTable csv = read_csv((dir / t.at("csv").get<std::string>()).string());
      BOOST_TEST(csv.rows.size() == t.at("rows").size());
      BOOST_TEST(csv.header == t.at("header").get<std::vector<std::string>>());
    }
    for (const auto& f : e.at("findings")) {
      ++findings;
      const std::string text = f.at("text");
      BOOST_TEST(contains(md, text), "the report states: " << text);
      for (const auto& n : f.at("numbers")) {
        const std::string quoted = n.at("quoted");
        BOOST_TEST(contains(text, quoted), quoted << " in " << text);
        if (n.at("value").is_number())
          BOOST_TEST(lab::format_quoted(n.at("value").get<double>()) == quoted);
      }
    }
  }
  BOOST_TEST(findings >= 8);
  // Every question is answered by an experiment that ran, and each finding
  // sits under a question by id: the claim it tests, or the question it names.
  std::set<std::string> question_ids;
  for (const auto& q : j.at("questions")) {
    question_ids.insert(q.at("id").get<std::string>());
    BOOST_TEST(!q.at("experiments").empty(), q.at("id").get<std::string>());
  }
  for (const auto& e : j.at("experiments"))
    for (const auto& f : e.at("findings")) {
      const std::string claim = f.at("claim"), question = f.at("question");
      BOOST_TEST(claim.empty() != question.empty(), f.at("text").get<std::string>());
      if (!question.empty()) BOOST_TEST(question_ids.count(question) == 1u, question);
      if (!claim.empty()) BOOST_TEST(!f.at("claim_text").get<std::string>().empty());
    }
}

BOOST_AUTO_TEST_CASE(results_do_not_depend_on_jobs) {
  const fs::path a = cli_tmp_dir("report") / "serial", b = cli_tmp_dir("report") / "parallel";
  fs::remove_all(a);  // a fresh start, whatever an earlier build left
  fs::remove_all(b);
  const std::string only = " --profile tiny --quiet --only mpc-lqr-iter,mpc-init,mpc-episode";
  BOOST_REQUIRE(run_cli("report --jobs 1 --out '" + a.string() + "'" + only, "j1", "report").code ==
                0);
  BOOST_REQUIRE(run_cli("report --jobs 3 --out '" + b.string() + "'" + only, "j3", "report").code ==
                0);
  for (const char* name : {"mpc-lqr-iter", "mpc-init", "mpc-episode"}) {
    const CsvTable x = read_csv((a / "data" / (std::string(name) + ".csv")).string());
    const CsvTable y = read_csv((b / "data" / (std::string(name) + ".csv")).string());
    const std::string col = x.has_column("total_reward") ? "total_reward" : "reward";
    BOOST_TEST(x.column_values(col) == y.column_values(col), name);
  }
}

BOOST_AUTO_TEST_CASE(bad_input_is_named_and_destroys_nothing) {
  const fs::path base = cli_tmp_dir("report");
  const fs::path cfg = base / "bad.toml";
  write_file_atomic(cfg.string(), "profile = \"tiny\"\n[experiment.mpc-lqr-iter]\nlqr_itr = [1]\n");
  auto r = run_cli("report --config '" + cfg.string() + "' --out '" + (base / "x").string() + "'",
                   "badkey", "report");
  BOOST_TEST(r.code == 2);
  BOOST_TEST(contains(r.err, "unknown key 'experiment.mpc-lqr-iter.lqr_itr'"), r.err);
  write_file_atomic(cfg.string(), "[experiment.mpc-horizon]\nhorizon = [0, 10]\n");
  r = run_cli("report --config '" + cfg.string() + "' --out '" + (base / "x").string() + "'",
              "badvalue", "report");
  BOOST_TEST(r.code == 2);
  BOOST_TEST(contains(r.err, "mpc-horizon.horizon = 0 is out of range"), r.err);
  write_file_atomic(cfg.string(), "[experiment.mpc-magic]\n");
  r = run_cli("report --config '" + cfg.string() + "'", "badexp", "report");
  BOOST_TEST(contains(r.err, "[experiment.mpc-magic] is not an experiment"), r.err);
  r = run_cli("report --only mpc-magic", "badonly", "report");
  BOOST_TEST(r.code == 2);
  BOOST_TEST(contains(r.err, "--only: 'mpc-magic'"), r.err);
  // A directory that is not a report is never replaced.
  const fs::path mine = base / "not_a_report";
  fs::create_directories(mine);
  write_file_atomic((mine / "thesis.txt").string(), "precious");
  r = run_cli("report --profile tiny --only mpc-init --out '" + mine.string() + "'", "mine",
              "report");
  BOOST_TEST(r.code == 2);
  BOOST_TEST(contains(r.err, "is not a lookahead report"), r.err);
  BOOST_TEST(read_text_file((mine / "thesis.txt").string()) == "precious");
}

BOOST_AUTO_TEST_CASE(the_shipped_config_is_valid) {
  const char* src = std::getenv("LOOKAHEAD_SOURCE_DIR");
  BOOST_REQUIRE(src);
  const fs::path dir = cli_tmp_dir("report") / "shipped";
  fs::remove_all(dir);
  const auto r = run_cli("report --config '" + std::string(src) +
                             "/examples/configs/report.toml' --profile tiny --quiet --only "
                             "mpc-init --out '" +
                             dir.string() + "'",
                         "shipped", "report");
  BOOST_TEST(r.code == 0, r.err);
  const auto j = nlohmann::json::parse(read_text_file((dir / "summary.json").string()));
  BOOST_TEST(contains(j.at("config").at("source").get<std::string>(), "report.toml"));
}

BOOST_AUTO_TEST_CASE(an_interrupted_run_leaves_the_earlier_report_intact) {
  const fs::path dir = cli_tmp_dir("report") / "kill";
  fs::remove_all(dir);
  BOOST_REQUIRE(run_cli("report --profile tiny --quiet --only mpc-init,mpc-episode --out '" +
                            dir.string() + "'",
                        "before", "report")
                    .code == 0);
  const auto files = listing(dir);
  const std::string summary = read_text_file((dir / "summary.json").string());
  // The full profile runs for minutes; SIGKILL it after two seconds.
  const char* cli = std::getenv("LOOKAHEAD_CLI");
  const std::string cmd = "timeout -s KILL 2 '" + std::string(cli) +
                          "' report --profile full --quiet --only mpc --out '" + dir.string() +
                          "' >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  BOOST_TEST(status != 0);  // it was killed, not finished
  BOOST_TEST(listing(dir) == files, "no file added to or removed from the earlier report");
  BOOST_TEST(read_text_file((dir / "summary.json").string()) == summary);
}

BOOST_AUTO_TEST_CASE(a_run_removes_what_a_killed_run_left_and_nothing_else) {
  const fs::path dir = cli_tmp_dir("report") / "stale";
  fs::remove_all(dir);
  // A process id above Linux's largest (pid_max <= 2^22) is never alive; this
  // test process is.
  const fs::path dead = dir.parent_path() / ".stale.tmp-99999999";
  const fs::path dead_old = dir.parent_path() / ".stale.tmp-99999998.old";
  const fs::path alive = dir.parent_path() / (".stale.tmp-" + std::to_string(::getpid()));
  const fs::path other = dir.parent_path() / ".other.tmp-99999999";
  for (const auto& p : {dead, dead_old, alive, other}) fs::create_directories(p / "figures");
  const auto r = run_cli("report --profile tiny --only mpc-init --out '" + dir.string() + "'",
                         "stale", "report");
  BOOST_TEST(r.code == 0, r.err);
  BOOST_TEST(contains(r.err, "removed 2 temporary directories"), r.err);
  BOOST_TEST(!fs::exists(dead));
  BOOST_TEST(!fs::exists(dead_old));
  BOOST_TEST(fs::exists(alive), "a live process's directory is kept");
  BOOST_TEST(fs::exists(other), "another report's directory is kept");
  for (const auto& p : {alive, other}) fs::remove_all(p);
}

BOOST_AUTO_TEST_CASE(a_killed_run_rerun_skips_its_finished_cells_and_gives_the_same_report) {
  const fs::path base = cli_tmp_dir("report");
  const fs::path fresh = base / "resume-fresh", dir = base / "resume";
  const fs::path cells = base / ".resume.cells";
  for (const auto& p : {fresh, dir, cells}) fs::remove_all(p);
  const std::string args = "report --profile tiny --jobs 1 --only muzero-ablation --out ";
  const auto whole = run_cli(args + "'" + fresh.string() + "'", "resume-fresh", "report");
  BOOST_REQUIRE_MESSAGE(whole.code == 0, whole.err);
  BOOST_TEST(!fs::exists(base / ".resume-fresh.cells"), "an installed report keeps no cells");

  // Start the same report in the background and SIGKILL it once it has
  // stored three cells (of more than ten).
  const char* cli = std::getenv("LOOKAHEAD_CLI");
  const fs::path pid_file = base / "resume.pid";
  fs::remove(pid_file);
  const std::string cmd = "'" + std::string(cli) + "' " + args + "'" + dir.string() +
                          "' >/dev/null 2>&1 & echo $! >'" + pid_file.string() + "'";
  BOOST_REQUIRE(std::system(cmd.c_str()) == 0);
  const pid_t pid = static_cast<pid_t>(std::stol(read_text_file(pid_file.string())));
  const auto stored = [&] {
    std::size_t n = 0;
    std::error_code ec;
    for (fs::directory_iterator it(cells, ec), end; !ec && it != end; it.increment(ec))
      n += it->path().extension() == ".cell";
    return n;
  };
  for (int i = 0; i < 600 && stored() < 3; ++i) ::usleep(50000);
  BOOST_REQUIRE(::kill(pid, SIGKILL) == 0);
  for (int i = 0; i < 100 && fs::exists("/proc/" + std::to_string(pid) + "/exe"); ++i)
    ::usleep(50000);
  const std::size_t kept = stored();
  BOOST_TEST(kept >= 3u);
  BOOST_TEST(!fs::exists(dir / "summary.json"), "the killed run wrote no report");

  const auto rerun = run_cli(args + "'" + dir.string() + "'", "resume", "report");
  BOOST_REQUIRE_MESSAGE(rerun.code == 0, rerun.err);
  BOOST_TEST(contains(rerun.err, std::to_string(kept) + " of "), rerun.err);
  BOOST_TEST(contains(rerun.err, "cells were finished by an earlier run"), rerun.err);
  BOOST_TEST(!fs::exists(cells));
  const CsvTable a = read_csv((fresh / "data" / "muzero-ablation.csv").string());
  const CsvTable b = read_csv((dir / "data" / "muzero-ablation.csv").string());
  BOOST_TEST(a.header == b.header, boost::test_tools::per_element());
  BOOST_TEST(a.labels == b.labels, boost::test_tools::per_element());
  BOOST_REQUIRE_EQUAL(a.rows.size(), b.rows.size());
  for (std::size_t r = 0; r < a.rows.size(); ++r)
    for (std::size_t c = 0; c < a.header.size(); ++c)
      if (a.header[c].find("wall") == std::string::npos) {
        const double x = a.rows[r][c], y = b.rows[r][c];
        BOOST_TEST(((std::isnan(x) && std::isnan(y)) || x == y), a.header[c] << " row " << r);
      }
}

BOOST_AUTO_TEST_SUITE_END()
