#pragma once
// Subcommands of the lookahead program. Each adds itself to the app and
// returns the function that runs it after parsing; errors are thrown as
// lookahead::Error and turned into one line and exit code 2 by main.

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace lookahead::cli {

using Runner = std::function<int()>;

Runner add_rollout_command(CLI::App& app);
/// `command_line` is recorded in the JSON summaries.
Runner add_mpc_command(CLI::App& app, const std::string& command_line);
Runner add_experiment_command(CLI::App& app);
/// `lookahead report`: every task's experiments, one report.
Runner add_report_command(CLI::App& app, const std::string& command_line);
Runner add_value_fit_command(CLI::App& app);
Runner add_search_command(CLI::App& app, const std::string& command_line);
/// `lookahead dyna` (rl/tabular); `command_line` is recorded in its JSON.
Runner add_dyna_command(CLI::App& app, const std::string& command_line);
#ifdef LOOKAHEAD_HAVE_RL_MUZERO
/// `lookahead muzero train|eval` (rl/muzero); `command_line` is recorded in its JSON.
Runner add_muzero_command(CLI::App& app, const std::string& command_line);
/// Error naming `source` and the key unless `text` is a valid `muzero train`
/// configuration for `env` (what train would refuse before training).
void check_muzero_config(const std::string& text, const std::string& source,
                         const std::string& env);
#endif
/// `lookahead sweep`: one command over a grid of settings and a seed list.
Runner add_sweep_command(CLI::App& app, const std::string& command_line);

}  // namespace lookahead::cli
