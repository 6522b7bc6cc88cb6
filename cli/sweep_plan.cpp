// `lookahead sweep`, the file: a sweep TOML read and checked into cells, every
// key, value and cell command line before anything runs (see sweep.hpp).
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <set>
#include <sstream>

#include <toml++/toml.h>
#include <CLI/CLI.hpp>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "config.hpp"
#include "sweep.hpp"

namespace lookahead::cli::sweep {

namespace {

namespace fs = std::filesystem;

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

}  // namespace

// Parses and checks the whole sweep: every key, every value and every cell's
// command line, before anything runs.
Sweep load_sweep(const std::string& path, const fs::path& out) {
  Sweep s;
  s.file = path;
  const Command* command_ptr = nullptr;
  std::vector<Setting> base, grid;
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
    if (c.name == command->as_string()->get()) command_ptr = &c;
  if (!command_ptr)
    fail_at(path, line_of(*command),
            "command: unknown command '" + command->as_string()->get() +
                "' (valid: muzero train, dyna, mpc, search)");
  const Command& cmd = *command_ptr;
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
  base = read_section("base", false);
  grid = read_section("grid", true);
  if (const toml::node* g = root.get("grid"); g && grid.empty())
    fail_at(path, line_of(*g),
            "[grid] is empty: give it a key with a list of values, or remove it");

  // A value the command refuses: the message names the key; the error
  // points at the line that sets it (the longest key the message names).
  const auto blame = [&](const std::string& label, std::string msg) {
    long line = 0;
    std::size_t best = 0;
    for (const auto* list : {&grid, &base})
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
  for (const auto& g : grid) {
    points *= g.values.size();
    if (points * s.seeds.size() > kMaxCells)
      fail_at(path, g.line, "more than 10000 cells (grid points x seeds)");
  }
  const std::string base_config = [&] {
    for (const auto& b : base)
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
  for (const auto& b : base)
    if (b.key == "env") env = value_text(*b.values.get(0));

  for (std::size_t p = 0; p < points; ++p) {
    std::vector<const toml::node*> chosen;
    std::size_t rest = p;
    std::vector<std::size_t> pick(grid.size());
    for (std::size_t g = grid.size(); g-- > 0;) {
      pick[g] = rest % grid[g].values.size();
      rest /= grid[g].values.size();
    }
    std::string label;
    for (std::size_t g = 0; g < grid.size(); ++g) {
      chosen.push_back(grid[g].values.get(pick[g]));
      label += (g ? " " : "") + grid[g].key + "=" + value_text(*chosen.back());
    }
    if (label.empty()) label = "all";
    s.points.push_back(label);
    std::vector<std::string> texts;
    for (const toml::node* v : chosen) texts.push_back(value_text(*v));
    s.point_values.push_back(texts);

    // The point's settings: the base's, then the grid's.
    std::vector<std::pair<const Setting*, const toml::node*>> settings;
    for (const auto& b : base) settings.emplace_back(&b, b.values.get(0));
    for (std::size_t g = 0; g < grid.size(); ++g) settings.emplace_back(&grid[g], chosen[g]);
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
  s.command = cmd.name;
  for (const auto& st : base) s.base.emplace_back(st.key, value_text(*st.values.get(0)));
  for (const auto& st : grid) {
    GridKey g{st.key, {}};
    for (const auto& v : st.values) g.values.push_back(value_text(v));
    s.grid.push_back(std::move(g));
  }
  return s;
}

}  // namespace lookahead::cli::sweep
