// Figures of the MuZero experiments (gnuplot panels over their CSV tables).
#include <algorithm>

#include <lookahead/rl/muzero/experiments.hpp>

#include "figures.hpp"

namespace lookahead::cli {

namespace {

const char* const kAgents[] = {"mcts", "naive", "policy"};

// Median line with a quartile band for one agent against `x`.
std::vector<std::string> band(const std::string& x, const std::string& agent) {
  return {"DATA using \"" + x + "\":\"" + agent + "_q1\":\"" + agent +
              "_q3\" with filledcurves fs transparent solid 0.2 notitle",
          "DATA using \"" + x + "\":\"" + agent + "_median\" with linespoints lw 2 pt 7 title '" +
              agent + " (median, quartiles)'"};
}

Panel labelled_panel(const std::string& column, const std::string& ylabel) {
  return Panel{
      "",
      ylabel,
      {"DATA using 0:\"" + column + "\":xtic(1) with points pt 7 ps 1.5 title '" + column + "'"},
      false,
      false};
}

}  // namespace

std::optional<Figure> muzero_figure(const std::string& name, const std::string& suffix) {
  const auto names = muzero::muzero_experiment_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
  if (name == "muzero-agents" && suffix.empty()) {
    Panel p{"environment steps", "greedy evaluation return", {}, false, false};
    for (const char* a : kAgents)
      for (const std::string& clause : band("env_steps", a)) p.plots.push_back(clause);
    return Figure{"MuZero on CartPole-v1: the homework's three agents", {p}};
  }
  if (name == "muzero-agents" && suffix == "wall") {
    Panel p{"wall time [s] (shared machine)", "greedy evaluation return", {}, false, false};
    for (const std::string a : kAgents)
      p.plots.push_back("DATA using \"" + a + "_wall\":\"" + a +
                        "_median\" with linespoints lw 2 pt 7 title '" + a + "'");
    return Figure{"MuZero on CartPole-v1: return against wall time (median over seeds)", {p}};
  }
  if (name == "muzero-agents")
    return Figure{"MuZero agents: final and mean evaluation return",
                  {labelled_panel("final_median", "final return (median)"),
                   labelled_panel("auc_median", "mean return over the run")}};
  return Figure{"MuZero ablation on CartPole-v1 (one knob changed at a time)",
                {labelled_panel("final_median", "final return (median)"),
                 labelled_panel("auc_median", "mean return over the run (median)")}};
}

}  // namespace lookahead::cli
