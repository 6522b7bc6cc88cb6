// `lookahead report`: the plan. Flags override the config file, which
// overrides each experiment's spec (threads, settings); the lab checks the
// request against the specs (lab::report::plan_report).
#include <algorithm>

#include <lookahead/dynamics/error.hpp>

#include "cli_util.hpp"
#include "config.hpp"
#include "report_cli.hpp"

namespace lookahead::cli::report {

ReportConfig load_report_config(const ReportArgs& a) {
  ReportRequest r;
  ConfigFile file = a.config_set ? ConfigFile::load(a.config, "--config") : ConfigFile();
  r.source = file.source();
  ConfigSection root = file.root();
  std::string profile = "quick";
  root.read("profile", profile, {"tiny", "quick", "full"});
  // The same ranges as --seeds, --jobs and --seed (report_command.cpp).
  root.read("seeds", r.seeds, 0, lab::kMaxSeeds);
  root.read("jobs", r.jobs, 1, kMaxJobs);
  root.read("seed", r.seed, 0, kMaxReportSeed);
  if (a.profile_set) profile = a.profile;
  if (a.seeds_set) r.seeds = a.seeds;
  if (a.jobs_set) r.jobs = a.jobs;
  if (a.seed_set) r.seed = a.seed;
  r.profile = lab::parse_experiment_profile(profile, "--profile");

  // --only: experiment or family names, comma separated; the lab checks them.
  if (a.only_set) {
    const std::vector<std::string> items =
        a.only.empty() ? std::vector<std::string>{} : split(a.only, ',');
    if (!a.only.empty() &&
        (a.only.back() == ',' || std::find(items.begin(), items.end(), "") != items.end()))
      throw make_error("--only: '", a.only, "' has an empty name");
    r.only = items;
  }

  ConfigSection exps = root.section("experiment");
  const std::vector<std::string> names_all = lab::experiment_names();
  // Every [experiment.<name>] must name an experiment of this build.
  for (const auto& k : exps.keys())
    if (std::find(names_all.begin(), names_all.end(), k) == names_all.end())
      throw make_error(r.source, ": [experiment.", k,
                       "] is not an experiment (valid: ", join(names_all), ")");
  for (const lab::ExperimentSpec* spec : lab::experiments()) {
    const std::string& name = spec->name;
    ConfigSection sec = exps.section(name);
    ExperimentEntry entry;
    sec.read("enabled", entry.enabled);
    int threads = spec->default_threads, seeds = r.seeds;
    sec.read("threads", threads, 1, lab::kMaxThreads);
    sec.read("seeds", seeds, 0, lab::kMaxSeeds);
    if (sec.has("threads")) entry.threads = threads;
    if (sec.has("seeds")) entry.seeds = seeds;
    // Every other key is one of the experiment's own settings.
    for (const auto& key : sec.keys()) {
      if (key == "enabled" || key == "threads" || key == "seeds") continue;
      const bool in_spec = std::any_of(spec->params.begin(), spec->params.end(),
                                       [&](const lab::ExperimentParam& q) { return q.key == key; });
      if (!in_spec) {
        std::vector<std::string> valid{"enabled", "threads", "seeds"};
        for (const auto& q : spec->params) valid.push_back(q.key);
        throw make_error(r.source, ": unknown key '", sec.path(key), "' (valid: ", join(valid),
                         ")");
      }
      std::vector<double> values;
      sec.read_numbers(key, values);
      if (values.size() > lab::kMaxSettingValues)
        throw make_error(r.source, ": ", sec.path(key), " has ", values.size(),
                         " values, more than ", lab::kMaxSettingValues,
                         " (each is a run of the sweep)");
      entry.params[key] = values;
    }
    if (!entry.enabled || entry.threads || entry.seeds || !entry.params.empty())
      r.experiments[name] = entry;
  }
  file.finish();
  return plan_report(r);
}

}  // namespace lookahead::cli::report
