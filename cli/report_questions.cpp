#include "report_questions.hpp"

namespace lookahead::cli {

std::string task_title(int task) {
  switch (task) {
    case 1:
      return "Task 1 - MCTS and MuZero-style search (CartPole)";
    case 2:
      return "Task 2 - Dyna-Q (FrozenLake 8x8)";
    default:
      return "Task 3 - MPC (Pendulum-v1 swing-up from hanging down)";
  }
}

const std::vector<ReportQuestion>& report_questions() {
  static const std::vector<ReportQuestion> q = {
      // Task 1
      {1,
       "1",
       "The four phases of MCTS (selection, expansion, simulation, backpropagation): each at work.",
       {},
       {{"search-trace", {}}}},
      {1,
       "2",
       "How does UCB balance exploration and exploitation?",
       {"c = sqrt(2) is the theoretical optimum; smaller exploits, larger explores"},
       {{"search-ucb-c", {"sqrt", "√2", "explor", "exploit"}}}},
      {1,
       "3",
       "Why many simulations from a node rather than one?",
       {"estimates become more reliable (variance falls) as simulations grow"},
       {{"search-simulations", {}}, {"muzero-ablation", {"simulations"}}}},
      {1,
       "4",
       "What do random rollouts contribute to a position's value?",
       {"rollouts give an unbiased, heuristic-free estimate"},
       {{"search-rollouts", {"rollout", "unbiased", "bias"}}}},
      {1,
       "5",
       "How do policy priors and value networks enter the search, and how do priors steer which "
       "moves get explored?",
       {},
       {{"search-priors", {}}, {"search-rollouts", {"value"}}, {"search-pendulum", {}}}},
      {1,
       "6",
       "How does backpropagation update visit counts and values; why does careful aggregation "
       "matter?",
       {},
       {{"search-trace", {"backprop", "backup", "aggregat", "mean", "discount"}}}},
      {1,
       "7",
       "How does the exploration constant (c, c_puct) change search, and how to tune it?",
       {},
       {{"search-ucb-c", {"c1", "c_puct", "puct", "tun"}}, {"muzero-ablation", {"c1", "c_puct"}}}},
      {1,
       "8",
       "How does temperature shape final move selection, and why lower it over training?",
       {},
       {{"search-temperature", {}}, {"muzero-ablation", {"temperature"}}}},
      {1,
       "9",
       "How does MCTS differ from minimax / alpha-beta on deep or wide trees, and what does it "
       "offer when no evaluation function exists?",
       {"MCTS grows an asymmetric tree, is anytime, needs no evaluation function; full-width "
        "search costs O(b^d)"},
       {{"search-vs-exhaustive", {}}}},
      {1,
       "extra",
       "The MuZero agent: learning curves of MCTS, naive depth search and policy-only acting, and "
       "the effect of its settings.",
       {},
       {{"muzero-agents", {}}, {"muzero-ablation", {}}}},
      // Task 2
      {2,
       "1",
       "How does increasing the number of planning steps n affect learning?",
       {"sample efficiency improves roughly by (n+1)", "time per episode grows linearly in n",
        "all n converge to similar final performance",
        "n=0: 800 episodes to 80% success, n=5: 300, n=10: 150, n=50: 80"},
       {{"dyna-planning", {"n+1", "(n + 1)", "linear", "converge", "final", "800", "80%"}},
        {"dyna-maze", {}}}},
      {2,
       "2",
       "What happens when training on the slippery lake with the deterministic algorithm "
       "unchanged?",
       {"the model is wrong, planning propagates wrong values, success falls"},
       {{"dyna-slippery", {}}}},
      {2,
       "3",
       "Does planning even help here, and how (the reward is sparse: 1 at the goal)?",
       {},
       {{"dyna-planning", {"N1", "n+1"}}}},
      {2,
       "4",
       "With N1 episodes to the first goal and N2 more to the second, how does n affect N1 and "
       "N2?",
       {"planning barely changes N1 (exploration-bound) and cuts N2 sharply"},
       {{"dyna-planning", {"N1", "N2"}}}},
      {2,
       "5",
       "How would each help: a Q baseline; changing epsilon over time or another policy; changing "
       "n over time; modifying the reward; prioritized sweeping?",
       {},
       {{"dyna-improvements", {}}, {"dyna-ps-maze", {}}, {"dyna-changing-maze", {}}}},
      // Task 3
      {3,
       "1",
       "How does the number of LQR iterations affect the MPC?",
       {"1-3 fast but suboptimal; 5-10 a good balance",
        "LQR typically converges within 5-10 "
        "iterations",
        "diminishing returns past 10-15", "time per action grows linearly with iterations"},
       {{"mpc-lqr-iter", {}}}},
      {3,
       "2",
       "Without access to the model dynamics, can MPC still be used?",
       {"yes: learned models, sampling-based (random shooting, CEM), approximate/local models"},
       {{"mpc-no-model", {}}, {"mpc-learned", {}}}},
      {3,
       "3",
       "Do TIMESTEPS or N_BATCH matter?",
       {"longer horizons plan better but cost more and accumulate model error",
        "larger batches use parallel hardware better"},
       {{"mpc-horizon", {}}, {"mpc-batch", {}}}},
      {3,
       "4",
       "Why start the pendulum in the downward position?",
       {"it tests both swing-up (energy pumping) and balance"},
       {{"mpc-init", {}}}},
      {3,
       "5",
       "As time goes on, what happens to the actions and the rewards? Why?",
       {"large alternating torques early (swing-up), small corrections later; rewards rise "
        "toward 0"},
       {{"mpc-episode", {}}}},
      {3,
       "extra",
       "Can a short horizon reach the optimum with a fitted terminal cost-to-go?",
       {},
       {{"mpc-terminal-value", {}}}},
  };
  return q;
}

}  // namespace lookahead::cli
