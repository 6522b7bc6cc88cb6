// `lookahead sweep --config FILE --out DIR`: one subcommand of this program
// (muzero train, dyna, mpc, search) over a grid of settings and a list of
// seeds. Every grid point x seed is a cell, run as a child process of this
// program with its own outputs in DIR/cells/; a finished cell's summary is
// kept in DIR/cells/<id>.done, so a killed sweep rerun with the same command
// runs only what is left. Under mpirun the cells run on the worker ranks.
// At the end DIR/summary.csv, cells.csv, summary.json and summary.png are
// committed together.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include <lookahead/dist/ranks.hpp>
#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/dynamics/statistics.hpp>
#include <lookahead/lab/plot.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"
#include "sweep.hpp"

extern char** environ;

namespace lookahead::cli {

namespace {

using namespace sweep;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kMarker = ".lookahead-sweep";
constexpr const char* kMarkerText = "kind = \"lookahead sweep\"\nformat = 1\n";
constexpr const char* kDoneFormat = "lookahead-sweep-cell/1";
constexpr int kMaxSweepJobs = 256;

// ------------------------------------------------------------ one cell

std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  const auto nl = t.rfind('\n');
  std::string line = nl == std::string::npos ? t : t.substr(nl + 1);
  if (line.size() > 400) line = line.substr(0, 400) + "...";
  return line.empty() ? "(no output)" : line;
}

// Runs one cell as a child process of this program (the same executable),
// its output in its own directory, and returns its --json summary. The
// child never sees the MPI launcher's variables (it is not a rank), and it
// dies with the thread that started it.
std::string run_cell_process(const Cell& c, const fs::path& out) {
  const fs::path dir = out / "cells" / c.id;
  std::error_code ec;
  fs::remove_all(dir, ec);  // what an interrupted run of this cell left
  fs::create_directories(dir, ec);
  if (ec) throw make_error("cannot create '", dir.string(), "': ", ec.message());
  if (!c.config.empty()) write_file_atomic((dir / "config.toml").string(), c.config);
  const std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw make_error("cannot find this program's executable: ", ec.message());
  const std::string log = (dir / "log.txt").string();

  std::vector<std::string> args{exe};
  args.insert(args.end(), c.args.begin(), c.args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (char** e = environ; *e; ++e) {
    const std::string_view v(*e);
    if (v.rfind("OMPI_", 0) == 0 || v.rfind("PMI_", 0) == 0 || v.rfind("PMIX_", 0) == 0) continue;
    envp.push_back(*e);
  }
  envp.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw make_error("cannot start a process: ", std::strerror(errno));
  if (pid == 0) {
    // Only async-signal-safe calls from here to exec.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int null = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (fd < 0 || null < 0) ::_exit(127);
    ::dup2(null, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execve(exe.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw make_error("waiting for a cell: ", std::strerror(errno));
  std::string output;
  try {
    output = read_text_file(log, 1 << 20);
  } catch (const std::exception&) {
    output = "";
  }
  if (WIFSIGNALED(status))
    throw make_error("killed by signal ", WTERMSIG(status), " (", dir.string(), "/log.txt)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw make_error("exit code ", WEXITSTATUS(status), ": ", last_line(output));
  return read_text_file((dir / "result.json").string(), 64 << 20);
}

// ------------------------------------------------------------ results

fs::path done_path(const fs::path& out, const Cell& c) {
  return out / "cells" / (c.id + ".done");
}

// A finished cell: its --json summary and the wall seconds its process took.
struct Done {
  std::string json;
  double seconds = 0.0;
};

std::optional<Done> find_done(const fs::path& out, const Cell& c) {
  std::error_code ec;
  const fs::path p = done_path(out, c);
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  const std::string text = read_text_file(p.string(), 64 << 20);
  const std::string head = std::string(kDoneFormat) + "\n" + std::to_string(c.key.size()) + "\n";
  if (text.compare(0, head.size(), head) != 0) return std::nullopt;
  if (text.compare(head.size(), c.key.size(), c.key) != 0) return std::nullopt;
  const std::size_t at = head.size() + c.key.size();
  const std::size_t nl = text.find('\n', at);
  if (nl == std::string::npos) return std::nullopt;
  Done d;
  try {
    d.seconds = parse_number(text.substr(at, nl - at), p.string());
  } catch (const Error&) {
    return std::nullopt;  // damaged: the cell runs again
  }
  d.json = text.substr(nl + 1);
  if (!nlohmann::json::accept(d.json)) return std::nullopt;
  return d;
}

void put_done(const fs::path& out, const Cell& c, const Done& d) {
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.17g", d.seconds);
  write_file_atomic(done_path(out, c).string(), std::string(kDoneFormat) + "\n" +
                                                    std::to_string(c.key.size()) + "\n" + c.key +
                                                    secs + "\n" + d.json);
}

// The metric of a cell's summary: a number, or nullopt for null (never
// reached). Error naming the cell for a missing or non-numeric key.
std::optional<double> metric_of(const nlohmann::json& j, const std::string& metric, const Cell& c) {
  if (!j.is_object() || !j.contains(metric)) {
    std::vector<std::string> numeric;
    if (j.is_object())
      for (const auto& [k, v] : j.items())
        if (v.is_number() || v.is_null()) numeric.push_back(k);
    throw make_error("cell ", c.id, ": its --json summary has no key '", metric,
                     "' (numeric keys: ", join(numeric, ", "), ")");
  }
  const auto& v = j.at(metric);
  if (v.is_null()) return std::nullopt;
  if (!v.is_number())
    throw make_error("cell ", c.id, ": '", metric, "' is not a number in its --json summary");
  return v.get<double>();
}

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

struct Args {
  std::string config, out;
  int jobs = 2;
  bool no_plot = false, quiet = false, dry_run = false;
};

int run_sweep(const Args& a, const std::string& command_line) {
  const dist::World& world = dist::world();
  check_output_directory("--out", a.out);
  const fs::path out = fs::absolute(a.out);
  const Sweep sw = load_sweep(a.config, out);
  if (!world.root()) {
    dist::serve([&](std::uint64_t k) {
      if (k >= sw.cells.size())
        throw make_error("task ", k, " is past the sweep's ", sw.cells.size(), " cells");
      return run_cell_process(sw.cells[k], out);
    });
    return 0;
  }
  std::optional<dist::Scheduler> remote;
  if (world.size > 1) remote.emplace();
  if (a.dry_run) {
    for (const Cell& c : sw.cells)
      std::cout << c.id << "\t" << c.label << "\tlookahead " << join(c.args, " ") << "\n";
    return 0;
  }
  // The directory is the sweep's: absent, empty or marked by an earlier one.
  std::error_code ec;
  if (fs::is_directory(out, ec) && !fs::is_empty(out, ec) && !fs::exists(out / kMarker, ec)) {
    std::string first;
    for (const auto& e : fs::directory_iterator(out, ec)) {
      first = e.path().filename().string();
      break;
    }
    throw make_error("--out: '", a.out, "' holds '", first, "' and is not a sweep directory (no ",
                     kMarker, "): give an empty or new directory");
  }
  OutputSet outputs;
  const auto csv = outputs.add("--out", (out / "summary.csv").string());
  const auto cells_csv = outputs.add("--out", (out / "cells.csv").string());
  const auto json = outputs.add("--out", (out / "summary.json").string());
  const bool plot = !a.no_plot;
  if (plot && !lab::gnuplot_available())
    throw Error("sweep: gnuplot is not installed (run scripts/setup, or pass --no-plot)");
  const auto png = plot ? outputs.add("--out", (out / "summary.png").string()) : kNoOutput;
  fs::create_directories(out / "cells", ec);
  if (ec) throw make_error("--out: cannot create '", (out / "cells").string(), "': ", ec.message());
  write_file_atomic((out / kMarker).string(), kMarkerText);

  // Cells an earlier run finished are reused; the rest run on `jobs` local
  // processes or on the worker ranks.
  const std::size_t n = sw.cells.size();
  std::vector<std::optional<Done>> results(n);
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < n; ++k) {
    results[k] = find_done(out, sw.cells[k]);
    if (!results[k]) todo.push_back(k);
  }
  if (!a.quiet)
    std::cerr << "sweep: " << sw.command << ", " << sw.points.size() << " grid point(s) x "
              << sw.seeds.size() << " seed(s) = " << n << " cells"
              << (n - todo.size()
                      ? ", " + std::to_string(n - todo.size()) + " finished by an earlier run"
                      : std::string())
              << "; "
              << (remote ? std::to_string(remote->workers()) + " MPI worker ranks"
                         : std::to_string(a.jobs) + " at a time")
              << " -> " << a.out << "\n";
  const auto t0 = Clock::now();
  std::mutex m;
  std::size_t next = 0, finished = 0;
  std::vector<std::string> failures;
  const auto worker = [&](int slot) {
    for (;;) {
      std::size_t k;
      {
        std::lock_guard<std::mutex> lock(m);
        if (next >= todo.size() || !failures.empty()) return;
        k = todo[next++];
      }
      const Cell& c = sw.cells[k];
      const auto start = Clock::now();
      const int rank = remote ? slot + 1 : 0;
      try {
        Done d;
        d.json = remote ? remote->run(rank, k) : run_cell_process(c, out);
        const nlohmann::json j = nlohmann::json::parse(d.json);
        const auto v = metric_of(j, sw.metric, c);
        const double secs = std::chrono::duration<double>(Clock::now() - start).count();
        d.seconds = secs;
        put_done(out, c, d);
        std::lock_guard<std::mutex> lock(m);
        results[k] = std::move(d);
        ++finished;
        if (!a.quiet)
          std::cerr << "sweep: [" << finished << "/" << todo.size() << "] " << c.id << " ("
                    << c.label << ", seed " << c.seed << "): " << sw.metric << " = "
                    << (v ? number_text(*v) : std::string("null")) << " ("
                    << number_text(std::round(secs * 10) / 10) << " s)\n";
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(m);
        failures.push_back("cell " + c.id + " (" + c.label + ", seed " + std::to_string(c.seed) +
                           ", rank " + std::to_string(rank) + "): " + e.what());
      }
    }
  };
  {
    const int slots = remote ? remote->workers() : a.jobs;
    std::vector<std::thread> threads;
    for (int i = 0; i < slots; ++i) threads.emplace_back(worker, i);
    for (auto& t : threads) t.join();
  }
  if (remote) remote->stop();
  if (!failures.empty())
    throw make_error(
        "sweep: ", failures.size(), " cell(s) failed, no summary written: ", join(failures, "; "),
        "; the finished cells are kept in '", (out / "cells").string(), "' for a rerun");

  // The summary: one row per grid point, one per cell.
  CsvTable points, cells;
  points.header = {"point", "n",    "reached", "median", "q1",
                   "q3",    "mean", "min",     "max",    "cell_seconds_median"};
  cells.header = {"point", "seed", "value", "cell_seconds"};
  nlohmann::json jpoints = nlohmann::json::array();
  for (std::size_t p = 0; p < sw.points.size(); ++p) {
    std::vector<std::optional<double>> values;
    std::vector<double> reached, walls;
    nlohmann::json per_seed = nlohmann::json::array();
    for (std::size_t k = 0; k < n; ++k) {
      const Cell& c = sw.cells[k];
      if (c.point != p) continue;
      const nlohmann::json j = nlohmann::json::parse(results[k]->json);
      const auto v = metric_of(j, sw.metric, c);
      const double wall = results[k]->seconds;
      values.push_back(v);
      if (v) reached.push_back(*v);
      if (std::isfinite(wall)) walls.push_back(wall);
      cells.rows.push_back({double(p), double(c.seed), v ? *v : std::nan(""), wall});
      cells.labels.push_back(c.label);
      per_seed.push_back({{"seed", c.seed},
                          {"value", optional_number(v)},
                          {"cell_seconds", wall},
                          {"cell", c.id}});
    }
    const auto med = quantile_or_never(values, 0.5), q1 = quantile_or_never(values, 0.25),
               q3 = quantile_or_never(values, 0.75);
    double mean = std::nan(""), lo = std::nan(""), hi = std::nan("");
    if (!reached.empty()) {
      mean = 0.0;
      for (double v : reached) mean += v / static_cast<double>(reached.size());
      lo = *std::min_element(reached.begin(), reached.end());
      hi = *std::max_element(reached.begin(), reached.end());
    }
    const auto wall_med =
        walls.empty() ? std::optional<double>() : std::optional<double>(median(walls));
    const auto nan_if = [](const std::optional<double>& v) { return v ? *v : std::nan(""); };
    points.rows.push_back({double(p), double(values.size()), double(reached.size()), nan_if(med),
                           nan_if(q1), nan_if(q3), mean, lo, hi, nan_if(wall_med)});
    points.labels.push_back(sw.points[p]);
    nlohmann::json settings = nlohmann::json::object();
    for (std::size_t g = 0; g < sw.grid.size(); ++g)
      settings[sw.grid[g].key] = sw.point_values[p][g];
    const auto finite = [](double v) {
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    };
    jpoints.push_back({{"point", p},
                       {"label", sw.points[p]},
                       {"settings", settings},
                       {"n", values.size()},
                       {"reached", reached.size()},
                       {"median", optional_number(med)},
                       {"q1", optional_number(q1)},
                       {"q3", optional_number(q3)},
                       {"mean", finite(mean)},
                       {"min", finite(lo)},
                       {"max", finite(hi)},
                       {"seeds", per_seed}});
  }
  nlohmann::json base = nlohmann::json::object();
  for (const auto& [key, value] : sw.base) base[key] = value;
  nlohmann::json grid = nlohmann::json::object();
  for (const auto& g : sw.grid) {
    nlohmann::json vals = nlohmann::json::array();
    for (const auto& v : g.values) vals.push_back(v);
    grid[g.key] = vals;
  }
  const nlohmann::json summary = {
      {"schema", "lookahead-sweep/1"},
      {"file", sw.file},
      {"command", sw.command},
      {"metric", sw.metric},
      {"metric_null_means", "never reached: +inf in the quantiles, left out of mean/min/max"},
      {"base", base},
      {"grid", grid},
      {"seeds", sw.seeds},
      {"cells", n},
      {"cells_run", todo.size()},
      {"cells_reused", n - todo.size()},
      {"points", jpoints},
      {"ranks", world.size},
      {"jobs", remote ? remote->workers() : a.jobs},
      {"wall_seconds", std::chrono::duration<double>(Clock::now() - t0).count()},
      {"command_line", command_line},
      {"version", LOOKAHEAD_VERSION}};
  outputs.set(csv, to_csv(points));
  outputs.set(cells_csv, to_csv(cells));
  outputs.set(json, json_text(summary));
  if (plot) {
    lab::Figure fig;
    fig.title = "lookahead sweep: " + sw.command + ", " + sw.metric + " over " +
                std::to_string(sw.seeds.size()) + " seeds";
    lab::Panel panel;
    panel.xlabel = sw.grid.empty() ? "all" : [&] {
      std::vector<std::string> keys;
      for (const auto& g : sw.grid) keys.push_back(g.key);
      return join(keys, " / ");
    }();
    panel.ylabel = sw.metric;
    // The ticks name each point by its values alone (the keys are the axis
    // label); every series gets its own point, so a median shows even where
    // a quartile is null (more than a quarter of the seeds never got there).
    CsvTable drawn = points;
    for (std::size_t p = 0; p < drawn.labels.size(); ++p)
      drawn.labels[p] = sw.grid.empty() ? "all" : join(sw.point_values[p], " / ");
    const auto series = [](const char* y, const std::string& title, lab::Series::Style style) {
      lab::Series x;
      x.y = y;
      x.title = title;
      x.style = style;
      x.xtics = {"label"};
      return x;
    };
    lab::Series bars =
        series("median", "quartiles (where both exist)", lab::Series::Style::ErrorBars);
    bars.y_low = "q1";
    bars.y_high = "q3";
    panel.series = {
        bars, series("median", "median", lab::Series::Style::Points),
        series("mean", "mean of the seeds that reached it", lab::Series::Style::Points)};
    fig.panels = {panel};
    outputs.set(png, lab::render_png(fig, drawn, (out / "summary.png").string()));
  }
  outputs.commit();
  if (!a.quiet) {
    for (std::size_t p = 0; p < sw.points.size(); ++p) {
      const auto& r = points.rows[p];
      std::cout << "  " << sw.points[p] << ": " << sw.metric << " median "
                << (std::isnan(r[3]) ? std::string("null") : number_text(r[3])) << " [q1 "
                << (std::isnan(r[4]) ? std::string("null") : number_text(r[4])) << ", q3 "
                << (std::isnan(r[5]) ? std::string("null") : number_text(r[5])) << "], reached "
                << number_text(r[2]) << " of " << number_text(r[1]) << "\n";
    }
    std::cout << "sweep: " << (out / "summary.csv").string() << ", cells.csv, summary.json"
              << (plot ? ", summary.png" : "") << "\n";
  }
  return 0;
}

}  // namespace

Runner add_sweep_command(CLI::App& app, const std::string& command_line) {
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run one command (muzero train, dyna, mpc, search) over a grid of settings and a list of "
      "seeds, every grid point x seed a cell (a child process, or a rank under mpirun); "
      "resumable; writes DIR/summary.csv, cells.csv, summary.json, summary.png");
  cmd->add_option("--config", a->config,
                  "Sweep file (TOML): command, seeds, metric, [base], [grid]; see "
                  "examples/configs/sweep_*.toml")
      ->required()
      ->check(refuse_empty);
  cmd->add_option("--out", a->out,
                  "Sweep directory: absent, empty or an earlier sweep's (its finished cells "
                  "are reused when their settings are the same)")
      ->required()
      ->check(refuse_empty);
  add_number(cmd, "--jobs", a->jobs, "Cells run at once without mpirun (default 2)", 1,
             kMaxSweepJobs);
  cmd->add_flag("--dry-run", a->dry_run,
                "Check the file and print every cell's command; run nothing");
  cmd->add_flag("--no-plot", a->no_plot, "No summary.png (gnuplot not needed)");
  cmd->add_flag("--quiet", a->quiet, "No progress and no summary on the terminal");
  return [a, command_line] { return run_sweep(*a, command_line); };
}

}  // namespace lookahead::cli
