// The lookahead program: parses the command line and runs one subcommand.
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>

#include <lookahead/dynamics/cpu.hpp>
#include <lookahead/dynamics/error.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"lookahead: planning with models (MPC, MCTS/MuZero, Dyna-Q)"};
  app.set_version_flag("--version", std::string("lookahead ") + LOOKAHEAD_VERSION + " (" +
                                        lookahead::simd_build() + " build)");
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, lookahead::cli::Runner>> commands;
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  commands.emplace_back(nullptr, lookahead::cli::add_rollout_command(app));
  commands.back().first = app.get_subcommand("rollout");
  commands.emplace_back(nullptr, lookahead::cli::add_mpc_command(app, command_line));
  commands.back().first = app.get_subcommand("mpc");
  commands.emplace_back(nullptr, lookahead::cli::add_experiment_command(app));
  commands.back().first = app.get_subcommand("experiment");
  commands.emplace_back(nullptr, lookahead::cli::add_report_command(app, command_line));
  commands.back().first = app.get_subcommand("report");
  commands.emplace_back(nullptr, lookahead::cli::add_value_fit_command(app));
  commands.back().first = app.get_subcommand("value-fit");
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
  commands.emplace_back(nullptr, lookahead::cli::add_dyna_command(app, command_line));
  commands.back().first = app.get_subcommand("dyna");
#endif
#ifdef LOOKAHEAD_HAVE_RL_SEARCH
  commands.emplace_back(nullptr, lookahead::cli::add_search_command(app, command_line));
  commands.back().first = app.get_subcommand("search");
#endif
#ifdef LOOKAHEAD_HAVE_RL_MUZERO
  commands.emplace_back(nullptr, lookahead::cli::add_muzero_command(app, command_line));
  commands.back().first = app.get_subcommand("muzero");
#endif
  commands.emplace_back(nullptr, lookahead::cli::add_sweep_command(app, command_line));
  commands.back().first = app.get_subcommand("sweep");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "lookahead: error: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const lookahead::Error& e) {
    std::cerr << "lookahead: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lookahead: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
