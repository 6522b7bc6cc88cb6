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
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include <lookahead/dist/ranks.hpp>
#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "config.hpp"
#include "flags.hpp"
#include "plot.hpp"

extern char** environ;

namespace lookahead::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kMarker = ".lookahead-sweep";
constexpr const char* kMarkerText = "kind = \"lookahead sweep\"\nformat = 1\n";
constexpr const char* kDoneFormat = "lookahead-sweep-cell/1";
/// Grid points x seeds: more is a mistake in the file, not a sweep.
constexpr std::size_t kMaxCells = 10000;
constexpr int kMaxSweepJobs = 256;

// A subcommand a sweep can run: its words on the command line, the summary
// key plotted by default, and the outputs the sweep gives each cell.
struct Command {
  std::string name;
  std::vector<std::string> words;
  std::string metric;
  bool config = false;  // muzero train: dotted keys go into a generated --config
  bool csv = false;     // has --csv: each cell keeps its per-step/episode table
  bool seeds = false;   // dyna: --seeds 1 unless the file sets `seeds`
};

const std::vector<Command>& commands() {
  static const std::vector<Command> c = {
      {"muzero train", {"muzero", "train"}, "env_steps_to_solve", true, false, false},
      {"dyna", {"dyna"}, "first_optimal_episode_median", false, true, true},
      {"mpc", {"mpc"}, "total_reward", false, true, false},
      {"search", {"search"}, "mean_return", false, false, false},
  };
  return c;
}

// The flags a sweep sets itself for every cell.
const std::set<std::string> kReserved = {"seed", "json", "csv", "out", "quiet", "resume"};

struct Setting {
  std::string key;
  toml::array values;  // the alternatives (one for a [base] key)
  long line = 0;
};

struct Cell {
  std::size_t point = 0;
  std::uint64_t seed = 0;
  std::string id;                 // "p<point>-s<seed>": the directory under cells/
  std::string label;              // the grid point, "key=value key=value"
  std::vector<std::string> args;  // after the program name
  std::string config;             // muzero train: the generated configuration
  std::string key;                // what the result depends on
};

struct Sweep {
  std::string file;
  const Command* command = nullptr;
  std::string metric;
  std::vector<std::uint64_t> seeds;
  std::vector<Setting> base, grid;
  std::vector<std::string> points;  // labels, in grid order (last key fastest)
  std::vector<std::vector<const toml::node*>> point_values;
  std::vector<Cell> cells;
};

[[noreturn]] void fail_at(const std::string& file, long line, const std::string& what) {
  throw make_error(file, line > 0 ? " line " + std::to_string(line) : std::string(), ": ", what);
}

long line_of(const toml::node& n) {
  return static_cast<long>(n.source().begin.line);
}

// A value as the text of a flag or of a label: numbers exactly (the
// shortest text that reads back to the same double), arrays comma-joined.
std::string value_text(const toml::node& n) {
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, f->get());
    return std::string(buf, r.ptr);
  }
  if (const auto* s = n.as_string()) return s->get();
  if (const auto* a = n.as_array()) {
    std::string out;
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? "," : "") + value_text(*a->get(i));
    return out;
  }
  return "?";
}

// Every leaf of `t` as a dotted key: [grid.replay] priority_alpha = ... and
// "replay.priority_alpha" = ... are the same key.
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table())
      flatten(*sub, key, out);
    else
      out.emplace_back(key, &v);
  }
}

// Sets the dotted `key` of a configuration table to `value`.
void set_dotted(toml::table& root, const std::string& key, const toml::node& value,
                const std::string& file, long line) {
  toml::table* t = &root;
  const std::vector<std::string> parts = split(key, '.');
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) n = &t->insert_or_assign(parts[i], toml::table{}).first->second;
    t = n->as_table();
    if (!t)
      fail_at(file, line, "'" + key + "': '" + parts[i] + "' is not a table in the configuration");
  }
  value.visit([&](const auto& v) { t->insert_or_assign(parts.back(), v); });
}

// The subcommand's options, for checking keys and each cell's flags.
struct Probe {
  CLI::App app;
  CLI::App* sub = nullptr;
  explicit Probe(const Command& c) {
    if (c.name == "muzero train") {
#ifdef LOOKAHEAD_HAVE_RL_MUZERO
      add_muzero_command(app, "");
#endif
    } else if (c.name == "dyna") {
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
      add_dyna_command(app, "");
#endif
    } else if (c.name == "mpc") {
      add_mpc_command(app, "");
    } else if (c.name == "search") {
#ifdef LOOKAHEAD_HAVE_RL_SEARCH
      add_search_command(app, "");
#endif
    }
    CLI::App* s = &app;
    for (const auto& w : c.words) {
      try {
        s = s->get_subcommand(w);
      } catch (const CLI::Error&) {
        throw make_error("sweep: this build has no '", c.name, "' command");
      }
    }
    sub = s;
  }
  const CLI::Option* option(const std::string& key) const {
    return sub->get_option_no_throw("--" + key);
  }
};

bool is_flag(const CLI::Option* o) {
  return o->get_expected_max() == 0;
}

std::vector<std::uint64_t> read_seeds(const toml::node& n, const std::string& file) {
  std::vector<std::uint64_t> seeds;
  const auto one = [&](const toml::node& v) {
    const auto* i = v.as_integer();
    if (!i || i->get() < 0 || static_cast<std::uint64_t>(i->get()) > kMaxFlagSeed)
      fail_at(file, line_of(v),
              "seeds: '" + value_text(v) + "' is not a seed (a whole number 0-4294967295)");
    return static_cast<std::uint64_t>(i->get());
  };
  if (const auto* a = n.as_array()) {
    for (const auto& v : *a) seeds.push_back(one(v));
  } else if (const auto* t = n.as_table()) {
    for (const auto& [k, v] : *t)
      if (k.str() != "from" && k.str() != "to")
        fail_at(
            file, line_of(v),
            "seeds: unknown key '" + std::string(k.str()) + "' (a range is { from = A, to = B })");
    const toml::node* from = t->get("from");
    const toml::node* to = t->get("to");
    if (!from || !to) fail_at(file, line_of(n), "seeds: a range needs both 'from' and 'to'");
    const std::uint64_t a = one(*from), b = one(*to);
    if (b < a) fail_at(file, line_of(n), "seeds: 'to' is below 'from'");
    if (b - a >= kMaxCells) fail_at(file, line_of(n), "seeds: more than 10000 seeds");
    for (std::uint64_t s = a; s <= b; ++s) seeds.push_back(s);
  } else {
    fail_at(file, line_of(n), "seeds: an array of seeds or { from = A, to = B }");
  }
  if (seeds.empty()) fail_at(file, line_of(n), "seeds: the list is empty");
  std::set<std::uint64_t> seen;
  for (const auto s : seeds)
    if (!seen.insert(s).second)
      fail_at(file, line_of(n), "seeds: " + std::to_string(s) + " is listed twice");
  return seeds;
}

// Parses and checks the whole sweep: every key, every value and every cell's
// command line, before anything runs.
Sweep load_sweep(const std::string& path, const fs::path& out) {
  Sweep s;
  s.file = path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw make_error("--config: '", path, "' is not a regular file");
  const std::string text = read_text_file(path, static_cast<std::size_t>(ConfigFile::kMaxBytes));
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    fail_at(path, static_cast<long>(e.source().begin.line), std::string(e.description()));
  }
  for (const auto& [k, v] : root)
    if (k.str() != "command" && k.str() != "seeds" && k.str() != "metric" && k.str() != "base" &&
        k.str() != "grid")
      fail_at(path, line_of(v),
              "unknown key '" + std::string(k.str()) +
                  "' (valid: command, seeds, metric, [base], [grid])");
  const toml::node* command = root.get("command");
  if (!command || !command->as_string())
    fail_at(path, command ? line_of(*command) : 0,
            "'command' must name the command to sweep: muzero train, dyna, mpc or search");
  for (const auto& c : commands())
    if (c.name == command->as_string()->get()) s.command = &c;
  if (!s.command)
    fail_at(path, line_of(*command),
            "command: unknown command '" + command->as_string()->get() +
                "' (valid: muzero train, dyna, mpc, search)");
  const Command& cmd = *s.command;
  const toml::node* seeds = root.get("seeds");
  if (!seeds)
    fail_at(path, 0, "'seeds' is missing: the seed list (e.g. seeds = { from = 1, to = 20 })");
  s.seeds = read_seeds(*seeds, path);
  s.metric = cmd.metric;
  if (const toml::node* m = root.get("metric")) {
    if (!m->as_string() || m->as_string()->get().empty())
      fail_at(path, line_of(*m), "metric: the name of a key of the command's --json summary");
    s.metric = m->as_string()->get();
  }

  const Probe probe(cmd);
  std::set<std::string> seen;
  const auto read_section = [&](const char* name, bool alternatives) {
    std::vector<Setting> out_settings;
    const toml::node* sec = root.get(name);
    if (!sec) return out_settings;
    if (!sec->as_table()) fail_at(path, line_of(*sec), std::string(name) + " must be a table");
    std::vector<std::pair<std::string, const toml::node*>> leaves;
    flatten(*sec->as_table(), "", leaves);
    for (const auto& [key, node] : leaves) {
      const long line = line_of(*node);
      const std::string where = std::string(name) + "." + key;
      if (!seen.insert(key).second)
        fail_at(path, line, "'" + key + "' is set in both [base] and [grid]");
      const bool dotted = key.find('.') != std::string::npos;
      if (dotted && !cmd.config)
        fail_at(path, line,
                where + ": '" + cmd.name +
                    "' has no configuration file; keys are its flags without '--'");
      if (!dotted) {
        if (kReserved.count(key) || (cmd.config && key == "config" && alternatives))
          fail_at(path, line,
                  where + ": the sweep sets --" + key + " itself" +
                      (key == "seed" ? " (from 'seeds')" : ""));
        if (!probe.option(key))
          fail_at(path, line,
                  where + ": '" + cmd.name + "' has no flag --" + key + " (see lookahead " +
                      cmd.name + " --help)");
      }
      Setting st{key, {}, line};
      if (alternatives) {
        const auto* a = node->as_array();
        if (!a) fail_at(path, line, where + ": a grid key takes an array of values");
        if (a->empty()) fail_at(path, line, where + ": the list of values is empty");
        st.values = *a;
      } else {
        node->visit([&](const auto& v) { st.values.push_back(v); });
      }
      for (const auto& v : st.values)
        if (v.is_table() || (!dotted && v.is_array() && !v.as_array()->is_homogeneous()))
          fail_at(path, line, where + ": '" + value_text(v) + "' is not a value for a flag");
      out_settings.push_back(std::move(st));
    }
    return out_settings;
  };
  s.base = read_section("base", false);
  s.grid = read_section("grid", true);
  if (const toml::node* g = root.get("grid"); g && s.grid.empty())
    fail_at(path, line_of(*g),
            "[grid] is empty: give it a key with a list of values, or remove it");

  // A value the command refuses: the message names the key; the error
  // points at the line that sets it (the longest key the message names).
  const auto blame = [&](const std::string& label, std::string msg) {
    long line = 0;
    std::size_t best = 0;
    for (const auto* list : {&s.grid, &s.base})
      for (const auto& st : *list)
        if (st.key.size() > best && msg.find(st.key) != std::string::npos) {
          best = st.key.size();
          line = st.line;
        }
    // Lines of the generated configuration mean nothing to the reader.
    for (std::size_t at; (at = msg.find(" (line ")) != std::string::npos;) {
      const std::size_t end = msg.find(')', at);
      if (end == std::string::npos) break;
      msg.erase(at, end + 1 - at);
    }
    fail_at(path, line, "grid point '" + label + "': " + msg);
  };
  // Grid points: every combination, the last key changing fastest.
  std::size_t points = 1;
  for (const auto& g : s.grid) {
    points *= g.values.size();
    if (points * s.seeds.size() > kMaxCells)
      fail_at(path, g.line, "more than 10000 cells (grid points x seeds)");
  }
  const std::string base_config = [&] {
    for (const auto& b : s.base)
      if (b.key == "config") return value_text(*b.values.get(0));
    return std::string();
  }();
  toml::table config_root;
  if (cmd.config && !base_config.empty()) {
    try {
      config_root =
          toml::parse(read_text_file(base_config, static_cast<std::size_t>(ConfigFile::kMaxBytes)),
                      base_config);
    } catch (const toml::parse_error& e) {
      fail_at(base_config, static_cast<long>(e.source().begin.line), std::string(e.description()));
    }
  }
  std::string env;
  for (const auto& b : s.base)
    if (b.key == "env") env = value_text(*b.values.get(0));

  for (std::size_t p = 0; p < points; ++p) {
    std::vector<const toml::node*> chosen;
    std::size_t rest = p;
    std::vector<std::size_t> pick(s.grid.size());
    for (std::size_t g = s.grid.size(); g-- > 0;) {
      pick[g] = rest % s.grid[g].values.size();
      rest /= s.grid[g].values.size();
    }
    std::string label;
    for (std::size_t g = 0; g < s.grid.size(); ++g) {
      chosen.push_back(s.grid[g].values.get(pick[g]));
      label += (g ? " " : "") + s.grid[g].key + "=" + value_text(*chosen.back());
    }
    if (label.empty()) label = "all";
    s.points.push_back(label);
    s.point_values.push_back(chosen);

    // The point's settings: the base's, then the grid's.
    std::vector<std::pair<const Setting*, const toml::node*>> settings;
    for (const auto& b : s.base) settings.emplace_back(&b, b.values.get(0));
    for (std::size_t g = 0; g < s.grid.size(); ++g) settings.emplace_back(&s.grid[g], chosen[g]);
    std::vector<std::string> flags;
    toml::table config = config_root;
    bool has_seeds = false;
    std::string point_env = env;
    for (const auto& [st, v] : settings) {
      if (st->key.find('.') != std::string::npos) {
        set_dotted(config, st->key, *v, path, st->line);
        continue;
      }
      if (st->key == "config") continue;  // merged into the generated one
      if (st->key == "seeds") has_seeds = true;
      if (st->key == "env") point_env = value_text(*v);
      const CLI::Option* o = probe.option(st->key);
      if (is_flag(o)) {
        if (!v->is_boolean())
          fail_at(path, st->line,
                  st->key + ": --" + st->key + " is a switch: true or false, not '" +
                      value_text(*v) + "'");
        if (v->as_boolean()->get()) flags.push_back("--" + st->key);
      } else {
        if (v->is_boolean())
          fail_at(path, st->line,
                  st->key + ": --" + st->key + " takes a value, not " + value_text(*v));
        flags.push_back("--" + st->key);
        flags.push_back(value_text(*v));
      }
    }
    if (cmd.seeds && !has_seeds) {
      flags.push_back("--seeds");
      flags.push_back("1");
    }
    std::string config_text;
    if (cmd.config) {
      std::ostringstream os;
      os << config << "\n";
      config_text = os.str();
#ifdef LOOKAHEAD_HAVE_RL_MUZERO
      try {
        check_muzero_config(config_text, "its configuration",
                            point_env.empty() ? "cartpole" : point_env);
      } catch (const Error& e) {
        blame(label, e.what());
      }
#endif
    }
    for (const auto seed : s.seeds) {
      Cell c;
      c.point = p;
      c.seed = seed;
      c.id = "p" + std::to_string(p) + "-s" + std::to_string(seed);
      c.label = label;
      const fs::path dir = out / "cells" / c.id;
      c.args = cmd.words;
      c.args.insert(c.args.end(), flags.begin(), flags.end());
      for (const std::string& a : {std::string("--seed"), std::to_string(seed),
                                   std::string("--json"), (dir / "result.json").string()})
        c.args.push_back(a);
      if (cmd.csv) {
        c.args.push_back("--csv");
        c.args.push_back((dir / "cell.csv").string());
      }
      if (cmd.config) {
        for (const std::string& a : {std::string("--config"), (dir / "config.toml").string(),
                                     std::string("--out"), (dir / "run").string()})
          c.args.push_back(a);
      }
      if (probe.option("quiet")) c.args.push_back("--quiet");
      c.config = config_text;
      // The flags as a command line would give them, checked as the command
      // checks them (ranges, names, choices) without running it.
      Probe check(cmd);
      std::vector<std::string> reversed(c.args.rbegin(), c.args.rend());
      try {
        check.app.parse(reversed);
      } catch (const CLI::ParseError& e) {
        blame(label, e.what());
      }
      c.key = program_identity() + "\n" + join(c.args, " ") + "\n" + c.config;
      s.cells.push_back(std::move(c));
    }
  }
  return s;
}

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

// Quantile p of values where nullopt counts as +inf (linear between order
// statistics); nullopt when it falls on or next to an infinite one.
std::optional<double> quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const auto hi = static_cast<std::size_t>(std::ceil(h));
  const double x = v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
  if (!std::isfinite(v[hi])) return std::nullopt;
  return x;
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
  if (plot && !gnuplot_available())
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
    std::cerr << "sweep: " << sw.command->name << ", " << sw.points.size() << " grid point(s) x "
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
    std::vector<double> values, reached, walls;
    nlohmann::json per_seed = nlohmann::json::array();
    for (std::size_t k = 0; k < n; ++k) {
      const Cell& c = sw.cells[k];
      if (c.point != p) continue;
      const nlohmann::json j = nlohmann::json::parse(results[k]->json);
      const auto v = metric_of(j, sw.metric, c);
      const double wall = results[k]->seconds;
      values.push_back(v ? *v : std::numeric_limits<double>::infinity());
      if (v) reached.push_back(*v);
      if (std::isfinite(wall)) walls.push_back(wall);
      cells.rows.push_back({double(p), double(c.seed), v ? *v : std::nan(""), wall});
      cells.labels.push_back(c.label);
      per_seed.push_back({{"seed", c.seed},
                          {"value", optional_number(v)},
                          {"cell_seconds", wall},
                          {"cell", c.id}});
    }
    const auto med = quantile(values, 0.5), q1 = quantile(values, 0.25),
               q3 = quantile(values, 0.75);
    double mean = std::nan(""), lo = std::nan(""), hi = std::nan("");
    if (!reached.empty()) {
      mean = 0.0;
      for (double v : reached) mean += v / static_cast<double>(reached.size());
      lo = *std::min_element(reached.begin(), reached.end());
      hi = *std::max_element(reached.begin(), reached.end());
    }
    const auto wall_med = walls.empty() ? std::optional<double>() : quantile(walls, 0.5);
    const auto nan_if = [](const std::optional<double>& v) { return v ? *v : std::nan(""); };
    points.rows.push_back({double(p), double(values.size()), double(reached.size()), nan_if(med),
                           nan_if(q1), nan_if(q3), mean, lo, hi, nan_if(wall_med)});
    points.labels.push_back(sw.points[p]);
    nlohmann::json settings = nlohmann::json::object();
    for (std::size_t g = 0; g < sw.grid.size(); ++g)
      settings[sw.grid[g].key] = value_text(*sw.point_values[p][g]);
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
  for (const auto& b : sw.base) base[b.key] = value_text(*b.values.get(0));
  nlohmann::json grid = nlohmann::json::object();
  for (const auto& g : sw.grid) {
    nlohmann::json vals = nlohmann::json::array();
    for (const auto& v : g.values) vals.push_back(value_text(v));
    grid[g.key] = vals;
  }
  const nlohmann::json summary = {
      {"schema", "lookahead-sweep/1"},
      {"file", sw.file},
      {"command", sw.command->name},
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
    fig.title = "lookahead sweep: " + sw.command->name + ", " + sw.metric + " (median, quartiles)";
    lab::Panel panel;
    panel.xlabel = sw.grid.empty() ? "all" : [&] {
      std::vector<std::string> keys;
      for (const auto& g : sw.grid) keys.push_back(g.key);
      return join(keys, ", ");
    }();
    panel.ylabel = sw.metric;
    lab::Series bars;
    bars.y = "median";
    bars.title = "median over " + std::to_string(sw.seeds.size()) + " seeds (quartiles)";
    bars.style = lab::Series::Style::ErrorBars;
    bars.y_low = "q1";
    bars.y_high = "q3";
    bars.xtics = {"label"};
    lab::Series mean;
    mean.y = "mean";
    mean.title = "mean of the seeds that reached it";
    mean.style = lab::Series::Style::Points;
    mean.xtics = {"label"};
    panel.series = {bars, mean};
    fig.panels = {panel};
    outputs.set(png, render_png(fig, points, (out / "summary.png").string()));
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
