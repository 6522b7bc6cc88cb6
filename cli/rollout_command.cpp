// `lookahead rollout`: replays an action sequence in one world and writes the
// trajectory in the reference files' CSV format.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>
#include <lookahead/dynamics/rollout.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "flags.hpp"

namespace lookahead::cli {

namespace {

// The most actions a rollout replays (a million steps: an hour of Pendulum
// at 50 Hz five times over); the trajectory it writes is then ~200 MB.
constexpr std::size_t kMaxRolloutSteps = 1'000'000;
// The most bytes read from --actions or --uniforms: a reference file of
// kMaxRolloutSteps rows is about 200 MB.
constexpr std::size_t kMaxActionFileBytes = std::size_t{512} << 20;

struct RolloutArgs {
  std::string env;
  std::string map;
  bool slippery = false;
  std::string init;
  std::uint64_t seed = 0;
  std::string actions;
  std::string uniforms;
  std::string out = "-";
  std::vector<std::string> params;
  std::optional<double> dt;
  std::string time_limit;
  std::string method = "adams";
  double rtol = 1e-12;
  double atol = 1e-12;
  bool quiet = false;
};

std::map<std::string, double> parse_params(const std::vector<std::string>& items) {
  std::map<std::string, double> out;
  std::map<std::string, std::string> given;  // the text of each, for a repeated name
  for (const auto& item : items)
    for (const auto& kv : split(item, ',')) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw make_error("--param: '", kv, "' is not NAME=VALUE");
      const std::string name = kv.substr(0, eq);
      if (given.count(name))
        throw make_error("--param: '", name, "' is given twice (", given[name], " and ", kv,
                         "); give each parameter once");
      given[name] = kv;
      out[name] = parse_number(kv.substr(eq + 1), "--param " + name);
    }
  return out;
}

bool is_start_marker(double a) {
  return std::isnan(a) || a == -1.0;
}

// The `column` of the CSV file given to `flag`, streamed (only that column
// and "action" are kept, at most kMaxRolloutSteps rows); a leading
// start-state row (action nan or -1, as in the reference files) is dropped
// and its value returned through `start_value`.
std::vector<double> read_column(const std::string& flag, const std::string& path,
                                const std::string& column, std::optional<double>* start_value) {
  CsvReadOptions options;
  options.required = {column};
  options.optional = {"action"};
  options.max_rows = kMaxRolloutSteps + 1;  // + the start row
  options.max_bytes = kMaxActionFileBytes;
  CsvTable t;
  try {
    t = read_csv(path, options);
  } catch (const Error& e) {
    throw make_error(flag, ": ", e.what());
  }
  std::vector<double> values = t.column_values(column);
  if (t.has_column("action") && !t.rows.empty() && is_start_marker(t.rows[0][t.column("action")])) {
    if (start_value) *start_value = values.front();
    values.erase(values.begin());
  }
  if (values.size() > kMaxRolloutSteps)
    throw make_error(flag, ": ", path, " holds ", values.size(), " steps, more than the limit of ",
                     kMaxRolloutSteps);
  return values;
}

std::string summarize(const RolloutSpec& spec, const RolloutResult& r, const std::string& out) {
  std::ostringstream os;
  os.precision(6);
  os << "rollout " << spec.env.name << ": " << r.steps << " steps";
  if (r.terminated) os << ", terminated";
  if (r.truncated) os << ", truncated (time limit)";
  os << "\n";
  const bool ode = spec.env.name.rfind("pendulum-ode", 0) == 0;
  if (!ode) os << "  total reward   " << r.total_reward << "\n";
  if (ode) {
    const auto& first = r.table.rows.front();
    const auto& last = r.table.rows.back();
    os << "  energy         " << first[3] << " -> " << last[3] << " J over " << last[0] << " s\n";
  }
  os << "  final state    (";
  for (Eigen::Index i = 0; i < r.final_state.size(); ++i) os << (i ? ", " : "") << r.final_state(i);
  os << ")\n";
  if (spec.env.name == "pendulum") {
    double max_speed = 0;
    std::size_t upright_from = r.table.rows.size();
    for (std::size_t i = r.table.rows.size(); i-- > 0;) {
      max_speed = std::max(max_speed, std::abs(r.table.rows[i][2]));
      if (std::cos(r.table.rows[i][1]) > std::cos(0.5) && upright_from == i + 1) upright_from = i;
    }
    os << "  max |thetadot| " << max_speed << " rad/s\n";
    if (upright_from < r.table.rows.size())
      os << "  within 0.5 rad of upright from step " << upright_from << " to the end\n";
    else
      os << "  not upright (|theta| > 0.5 rad) at the end\n";
  }
  if (r.unused_actions > 0)
    os << "  " << r.unused_actions << " actions left unused (the episode ended first)\n";
  os << "  trajectory     " << (out == "-" ? std::string("stdout") : out) << "\n";
  return os.str();
}

int run_rollout(const RolloutArgs& a) {
  // The output is checked before anything is read or simulated.
  OutputSet outputs;
  const auto out = outputs.add("--out", a.out);
  RolloutSpec spec;
  spec.env.name = a.env;
  spec.env.map = a.map;
  spec.env.slippery = a.slippery;
  spec.env.params = parse_params(a.params);
  spec.seed = a.seed;
  const bool ode = a.env == "pendulum-ode" || a.env == "pendulum-ode-gym";
  if (!a.time_limit.empty()) {
    if (a.time_limit == "none") {
      spec.env.time_limit = 0;
    } else {
      try {
        spec.env.time_limit =
            static_cast<int>(parse_integer(a.time_limit, "--time-limit", 1, 1'000'000'000));
      } catch (const Error& e) {
        throw make_error(e.what(), " (a positive integer or 'none')");
      }
    }
  }
  if (a.dt) {
    if (!ode) throw make_error("--dt applies to pendulum-ode and pendulum-ode-gym only");
    spec.dt = *a.dt;
  }
  if (!a.init.empty()) spec.init = parse_vector(a.init, "--init");
  spec.cvode.method = a.method == "bdf" ? CvodeOptions::Method::Bdf : CvodeOptions::Method::Adams;
  spec.cvode.rtol = a.rtol;
  spec.cvode.atol = a.atol;
  spec.actions = read_column("--actions", a.actions, "action", nullptr);
  if (!a.uniforms.empty())
    spec.uniforms = read_column("--uniforms", a.uniforms, "uniform", &spec.reset_uniform);

  const RolloutResult r = rollout(spec);
  outputs.set(out, to_csv(r.table));
  outputs.commit();
  if (!a.quiet) (a.out == "-" ? std::cerr : std::cout) << summarize(spec, r, a.out);
  return 0;
}

}  // namespace

Runner add_rollout_command(CLI::App& app) {
  auto args = std::make_shared<RolloutArgs>();
  auto* cmd = app.add_subcommand(
      "rollout",
      "Replay an action sequence in one world and write the trajectory as CSV, in exactly the "
      "format of the reference files (row 0 = start state, %.17g numbers).");
  cmd->add_option("--env", args->env, "World to simulate")
      ->required()
      ->check(CLI::IsMember(rollout_world_names()));
  cmd->add_option("--map", args->map,
                  "FrozenLake map: 4x4, 8x8 or a text file of S/F/H/G rows (default: the "
                  "registered map)")
      ->check(refuse_empty);
  cmd->add_flag("--slippery", args->slippery, "FrozenLake: slippery ice (default: not slippery)");
  cmd->add_option("--init", args->init,
                  "Start state as comma-separated values set after reset, e.g. "
                  "\"3.141592653589793,0\" for Pendulum (theta, thetadot), four values for "
                  "CartPole, the state index for FrozenLake")
      ->check(refuse_empty);
  add_number(cmd, "--seed", args->seed, "Reset seed (default 0)", std::uint64_t{0}, kMaxFlagSeed);
  cmd->add_option("--actions", args->actions,
                  "CSV with a header and a column named 'action', one row per step; a leading "
                  "start-state row with action nan or -1 is skipped, so a reference file can be "
                  "passed as it is; at most 1000000 steps and 512 MiB")
      ->required()
      ->check(refuse_empty);
  cmd->add_option(
         "--uniforms", args->uniforms,
         "FrozenLake: CSV with a column 'uniform', the random draw of each step (as in the "
         "reference files) used instead of the generator's")
      ->check(refuse_empty);
  cmd->add_option("--out", args->out, "Output CSV file, or - for stdout (default -)")
      ->check(refuse_empty);
  cmd->add_option("--param", args->params,
                  "Physical parameters NAME=VALUE[,NAME=VALUE...], e.g. g=9.81,b=0.1. pendulum: "
                  "g m l dt max_speed max_torque; pendulum-ode: g m l b; pendulum-ode-gym: g m l; "
                  "cartpole: gravity masscart masspole length force_mag tau theta_threshold "
                  "x_threshold; frozenlake: success_rate reward_goal reward_hole reward_frozen")
      ->check(refuse_empty);
  add_number(cmd, "--dt", args->dt, "ODE worlds: sampling and control interval in s (default 0.01)",
             1e-6, 10.0);
  cmd->add_option("--time-limit", args->time_limit,
                  "Steps before truncation, or 'none' (default: Gymnasium's registered limit: "
                  "pendulum 200, cartpole 500, cartpole-v0 200, frozenlake 100, frozenlake8x8 200)")
      ->check(refuse_empty);
  cmd->add_option("--method", args->method, "ODE worlds: CVODE method (default adams)")
      ->check(CLI::IsMember({"adams", "bdf"}));
  add_number(cmd, "--rtol", args->rtol, "ODE worlds: CVODE relative tolerance (default 1e-12)", 0.0,
             1.0);
  add_number(cmd, "--atol", args->atol, "ODE worlds: CVODE absolute tolerance (default 1e-12)", 0.0,
             1.0);
  cmd->add_flag("--quiet", args->quiet, "Do not print the summary");
  return [args] { return run_rollout(*args); };
}

}  // namespace lookahead::cli
