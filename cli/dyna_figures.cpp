// Figures of the Dyna-Q task's experiments (gnuplot panels over their CSV tables).
#include <algorithm>

#include <lookahead/rl/tabular/dyna_runner.hpp>

#include "figures.hpp"

namespace lookahead::cli {

namespace {

// Points per labelled row (the first CSV column), one panel per column.
Panel labelled_panel(const std::string& column, const std::string& ylabel, bool logy = false) {
  return Panel{
      "",
      ylabel,
      {"DATA using 0:\"" + column + "\":xtic(1) with points pt 7 ps 1.5 title '" + column + "'"},
      false,
      logy};
}

// Figures of the Dyna-Q experiments, one per table.
}  // namespace

std::optional<Figure> dyna_figure(const std::string& name, const std::string& suffix) {
  const auto names = rl::dyna_experiment_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
  if (name == "dyna-maze" && suffix.empty()) {
    std::vector<std::string> steps, optimal;
    for (const char* n : {"0", "5", "50"}) {
      steps.push_back(std::string("DATA using \"episode\":\"steps_n") + n +
                      "\" with linespoints lw 2 pt 7 ps 0.6 title 'n = " + n + "'");
      optimal.push_back(std::string("DATA using \"episode\":\"optimal_fraction_n") + n +
                        "\" with lines lw 2 title 'n = " + n + "'");
    }
    return Figure{"Dyna maze (Sutton & Barto Figure 8.2): Dyna-Q, mean over runs",
                  {{"episode", "steps per episode", steps, false, true},
                   {"episode", "runs with a 14-step greedy policy", optimal}}};
  }
  if (name == "dyna-maze")
    return Figure{"Dyna maze: first near-optimal episode against n (ours and the book's)",
                  {{"planning steps n",
                    "episode",
                    {"DATA using \"n\":\"near_optimal_episode\" with linespoints lw 2 pt 7 title "
                     "'mean steps within 25% of 14 (ours)'",
                     "DATA using \"n\":\"book_near_optimal_episode\" with linespoints lw 2 pt 7 "
                     "title 'near-optimal (book)'",
                     "DATA using \"n\":\"first_optimal_median\" with linespoints lw 2 pt 7 title "
                     "'first 14-step greedy policy (median)'"}}}};
  if (name == "dyna-ps-maze") {
    // One curve per alpha: rows of other alphas are undefined (1/0) for it.
    std::vector<std::string> updates, ratio;
    for (const char* alpha : {"0.1", "0.5", "1"}) {
      const std::string pick = std::string("(column(\"alpha\") == ") + alpha + " ? column(\"";
      updates.push_back("DATA using \"states\":" + pick +
                        "dyna_updates_median\") : 1/0) with linespoints lw 2 pt 7 title "
                        "'Dyna-Q, alpha " +
                        alpha + "'");
      updates.push_back("DATA using \"states\":" + pick +
                        "ps_updates_median\") : 1/0) with linespoints lw 2 pt 5 dt 2 title "
                        "'prioritized sweeping, alpha " +
                        alpha + "'");
      ratio.push_back("DATA using \"states\":" + pick +
                      "ratio\") : 1/0) with linespoints lw 2 pt 7 title 'alpha " + alpha + "'");
    }
    return Figure{
        "Example 8.4: value updates until the greedy policy is within 20% of the shortest path "
        "(median over seeds, n = 5)",
        {{"states", "value updates", updates, true, true},
         {"states", "Dyna-Q / prioritized sweeping (ratio of medians)", ratio, true, true}}};
  }
  if (name == "dyna-slippery" && suffix.empty()) {
    std::vector<std::string> curves;
    for (const char* a :
         {"dyna", "dyna-stoch", "dyna-stoch-expected", "ps-stoch", "dyna-confidence", "tuned"})
      curves.push_back(std::string("DATA using \"episode\":\"greedy_success_") + a +
                       "\" with lines lw 2 title '" + a + "'");
    return Figure{"Slippery 8x8: exact greedy success within 200 steps (median over seeds)",
                  {{"episode", "greedy success probability", curves}}};
  }
  if (name == "dyna-slippery" && suffix == "gamma")
    return Figure{"Slippery 8x8: the exact optimal policy per discount (a perfect model's ceiling)",
                  {{"gamma",
                    "success probability",
                    {"DATA using \"gamma\":\"exact_greedy_success_200\" with linespoints lw 2 "
                     "pt 7 title 'within 200 steps'",
                     "DATA using \"gamma\":\"exact_greedy_success_no_limit\" with linespoints "
                     "lw 2 pt 7 title 'without a limit'"}}}};
  if (name == "dyna-slippery")
    return Figure{"Slippery 8x8: final greedy success and cost per agent",
                  {labelled_panel("final_success_median", "final greedy success"),
                   labelled_panel("total_updates", "value updates (all seeds)", true)}};
  if (name == "dyna-changing-maze" && suffix == "summary")
    return Figure{"Changing mazes: rewards after the change and runs on the new shortest path",
                  {labelled_panel("reward_after_change", "rewards after the change"),
                   labelled_panel("greedy_on_new_path", "runs whose greedy path is shortest")}};
  if (name == "dyna-changing-maze") {
    const bool blocking = suffix.empty();
    return Figure{std::string(blocking ? "Blocking maze (Sutton & Barto Figure 8.4)"
                                       : "Shortcut maze (Sutton & Barto Figure 8.5)") +
                      ": cumulative reward, mean over runs",
                  {{"time step",
                    "cumulative reward",
                    {"DATA using \"step\":\"dyna_q\" with lines lw 2 title 'Dyna-Q'",
                     "DATA using \"step\":\"dyna_q_plus\" with lines lw 2 title 'Dyna-Q+'"}}}};
  }
  if (name == "dyna-improvements")
    return Figure{"Improvements against plain Dyna-Q on the non-slippery 8x8 (medians)",
                  {labelled_panel("n1_median", "N1 (episodes to the first goal)", true),
                   labelled_panel("first_optimal_median", "first optimal episode", true),
                   labelled_panel("updates_to_optimal_median", "updates to optimal", true)}};
  if (suffix == "n")
    return Figure{
        "Dyna-Q on the non-slippery 8x8: episodes against planning steps n (median, "
        "quartiles as bars)",
        {{"planning steps n",
          "episodes",
          {"DATA using \"n\":\"n1_median\":\"n1_q1\":\"n1_q3\" with yerrorlines lw 2 pt 7 "
           "title 'N1 (first goal)'",
           "DATA using \"n\":\"n2_median\":\"n2_q1\":\"n2_q3\" with yerrorlines lw 2 pt 7 "
           "title 'N2 (first to second goal)'",
           "DATA using \"n\":\"first_optimal_median\":\"first_optimal_q1\":"
           "\"first_optimal_q3\" with yerrorlines lw 2 pt 7 title 'first optimal episode'"}},
         {"planning steps n",
          "value updates",
          {"DATA using \"n\":\"updates_to_optimal_median\" with linespoints lw 2 pt 7 title "
           "'updates to the optimal policy (median)'"},
          false,
          true}}};
  std::vector<std::string> rate, greedy;
  for (const char* n : {"0", "5", "10", "50"}) {
    rate.push_back(std::string("DATA using \"episode\":\"success_rate_n") + n +
                   "\" with lines lw 2 title 'n = " + n + "'");
    greedy.push_back(std::string("DATA using \"episode\":\"greedy_success_n") + n +
                     "\" with lines lw 2 title 'n = " + n + "'");
  }
  return Figure{"Dyna-Q learning curves on the non-slippery 8x8 (epsilon 0.1, Q0 = 0)",
                {{"episode", "goal reached (20-episode avg)", rate},
                 {"episode", "greedy success (median)", greedy}}};
}

}  // namespace lookahead::cli
