// `lookahead report`: the plan. Flags override the config file, which
// overrides each experiment's spec (threads, settings).
#include <algorithm>
#include <set>

#include <lookahead/dynamics/error.hpp>

#include "cli_util.hpp"
#include "config.hpp"
#include "report.hpp"

namespace lookahead::cli::report {

ReportConfig load_report_config(const ReportArgs& a) {
  ReportConfig rc;
  ConfigFile file = a.config_set ? ConfigFile::load(a.config, "--config") : ConfigFile();
  rc.source = file.source();
  ConfigSection root = file.root();
  std::string profile = "quick";
  root.read("profile", profile, {"tiny", "quick", "full"});
  // The same ranges as --seeds, --jobs and --seed (report_command.cpp).
  root.read("seeds", rc.seeds, 0, kMaxSeeds);
  root.read("jobs", rc.jobs, 1, kMaxJobs);
  root.read("seed", rc.seed, 0, kMaxReportSeed);
  const std::vector<std::string> names_all = lab::experiment_names();
  if (a.profile_set) profile = a.profile;
  if (a.seeds_set) rc.seeds = a.seeds;
  if (a.jobs_set) rc.jobs = a.jobs;
  if (a.seed_set) rc.seed = a.seed;
  rc.profile = lab::parse_experiment_profile(profile, "--profile");

  // --only: experiment or family names, comma separated. Given, it must name
  // something: an empty list is a mistake, not "everything".
  const auto& fams = lab::families();
  std::set<std::string> only;
  if (a.only_set) {
    if (a.only.empty())
      throw Error("--only: the list is empty (name experiments or families, or leave --only out)");
    const std::vector<std::string> items = split(a.only, ',');
    if (a.only.back() == ',' || std::find(items.begin(), items.end(), "") != items.end())
      throw make_error("--only: '", a.only, "' has an empty name");
    for (const auto& item : items) {
      const bool known = std::find(names_all.begin(), names_all.end(), item) != names_all.end() ||
                         std::find(fams.begin(), fams.end(), item) != fams.end();
      if (!known) {
        std::vector<std::string> valid = fams;
        valid.insert(valid.end(), names_all.begin(), names_all.end());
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
  for (const lab::ExperimentSpec* spec : lab::experiments()) {
    const std::string& name = spec->name;
    ConfigSection sec = exps.section(name);
    bool enabled = true;
    sec.read("enabled", enabled);
    Planned p;
    p.spec = spec;
    p.settings.profile = rc.profile;
    p.settings.seeds = rc.seeds;
    p.settings.seed = static_cast<std::uint64_t>(rc.seed);
    p.settings.threads = spec->default_threads;
    sec.read("threads", p.settings.threads, 1, kMaxThreads);
    sec.read("seeds", p.settings.seeds, 0, kMaxSeeds);
    // Every other key is one of the experiment's own settings.
    for (const auto& key : sec.keys()) {
      if (key == "enabled" || key == "threads" || key == "seeds") continue;
      const bool in_spec = std::any_of(spec->params.begin(), spec->params.end(),
                                       [&](const lab::ExperimentParam& q) { return q.key == key; });
      if (!in_spec) {
        std::vector<std::string> valid{"enabled", "threads", "seeds"};
        for (const auto& q : spec->params) valid.push_back(q.key);
        throw make_error(rc.source, ": unknown key '", sec.path(key), "' (valid: ", join(valid),
                         ")");
      }
      std::vector<double> values;
      sec.read_numbers(key, values);
      if (values.size() > kMaxSettingValues)
        throw make_error(rc.source, ": ", sec.path(key), " has ", values.size(),
                         " values, more than ", kMaxSettingValues, " (each is a run of the sweep)");
      p.settings.params[key] = values;
    }
    try {
      lab::validate_params(name, p.settings.params, spec->params);
    } catch (const Error& e) {
      throw make_error(rc.source, ": experiment.", e.what());
    }
    const bool chosen = only.empty() || only.count(name) || only.count(spec->family);
    if (enabled && chosen) {
      run_list.push_back({{"name", name},
                          {"family", spec->family},
                          {"threads", p.settings.threads},
                          {"seeds", p.settings.seeds},
                          {"params", p.settings.params}});
      rc.plan.push_back(std::move(p));
    }
  }
  file.finish();
  if (rc.plan.empty()) throw Error("report: no experiment selected (check --only and 'enabled')");
  rc.as_json = {{"source", rc.source}, {"profile", lab::to_string(rc.profile)},
                {"seeds", rc.seeds},   {"seed", rc.seed},
                {"jobs", rc.jobs},     {"experiments", run_list}};
  return rc;
}

}  // namespace lookahead::cli::report
