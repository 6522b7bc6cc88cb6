#include <lookahead/lab/questions.hpp>

#include <algorithm>

#include <lookahead/dynamics/error.hpp>

namespace lookahead::lab {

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

const std::vector<Claim>& claims() {
  // A claim with a target from the textbook or an issue says whose it is.
  static const std::vector<Claim> c = {
      // Task 1: search and MuZero
      {"trace-incremental-means", "incremental means of discounted returns give the right values"},
      {"ucb-sqrt2-cartpole", "c = √2 is the theoretical optimum (CartPole, returns above 1)"},
      {"ucb-sqrt2-lake", "c = √2 is the theoretical optimum (FrozenLake, rewards in [0, 1])"},
      {"ucb-c-explores", "smaller c exploits, larger c explores"},
      {"sims-variance-falls",
       "estimates become more reliable (variance falls) as simulations grow"},
      {"sims-better-decisions", "more simulations give better decisions"},
      {"rollouts-unbiased",
       "rollouts give an unbiased, heuristic-free estimate (unbiased only for the rollout "
       "policy's value)"},
      {"priors-steer", "priors steer which moves get explored"},
      {"pendulum-fitted-value", "MCTS with fitted values swings up and holds"},
      {"temperature-greedy-explores", "τ → 0 is greedy, larger τ explores; lower it over training"},
      {"mcts-asymmetric", "MCTS grows an asymmetric tree; full-width search costs O(b^d)"},
      {"mcts-no-evaluation", "MCTS needs no evaluation function"},
      {"muzero-simulations", "more simulations give more reliable estimates and better play"},
      {"muzero-c-puct", "the exploration constant c_puct changes the result and must be tuned"},
      {"muzero-temperature",
       "temperature should start high to explore and be lowered over training"},
      // Task 2: Dyna-Q
      {"dyna-n-plus-1", "sample efficiency improves roughly by (n+1)"},
      {"dyna-time-linear", "time per episode grows linearly in n"},
      {"dyna-same-final", "all n converge to similar final performance"},
      {"dyna-episodes-to-80",
       "the textbook's numbers: n=0: 800 episodes to 80% success, n=5: 300, n=10: 150, n=50: 80"},
      {"maze-figure-8-2", "Figure 8.2: near-optimal after ~25 (n=0), ~5 (n=5), ~3 (n=50) episodes"},
      {"dyna-n1-n2", "planning barely changes N1 and cuts N2 sharply"},
      {"slippery-model-wrong",
       "on the slippery lake the deterministic model is wrong and success falls"},
      {"slippery-shrink-n", "shrinking n when the model keeps changing limits the damage"},
      {"slippery-target",
       "the issue's slippery 8x8 target: greedy success >= 0.89 within 2000 episodes (median of "
       "10 seeds)"},
      {"slippery-time-aware",
       "a policy that knows the steps left (finite-horizon DP on the learned model) passes every "
       "stationary one: greedy success >= 0.905 within 2000 episodes (median of 10 seeds)"},
      {"improve-baseline", "a baseline added to the Q-values helps"},
      {"improve-epsilon", "changing epsilon over time or another policy helps"},
      {"improve-n-schedule", "changing n over time helps"},
      {"improve-shaping", "modifying the reward function helps"},
      {"improve-ps", "prioritized sweeping helps (fewer updates)"},
      {"ps-maze-fewer-updates",
       "prioritized sweeping needs 5 to 10 times fewer updates than Dyna-Q (Example 8.4)"},
      {"dyna-plus-blocking", "Dyna-Q+ recovers faster when the path is blocked (Figure 8.4)"},
      {"dyna-plus-shortcut", "Dyna-Q+ finds the shortcut and Dyna-Q does not (Figure 8.5)"},
      // Task 3: MPC
      {"lqr-iter-balance",
       "1-3 iterations are fast but suboptimal; 5-10 are a good balance; diminishing returns "
       "past 10-15"},
      {"lqr-converges-5-10", "LQR typically converges within 5-10 iterations"},
      {"lqr-time-linear", "time per action grows linearly with the iterations"},
      {"no-model-sampling", "MPC works without model derivatives (sampling-based planners)"},
      {"no-model-learned", "MPC works on a learned model"},
      {"horizon-plans-better", "longer horizons plan better"},
      {"horizon-costs-more", "longer horizons cost more"},
      {"batch-parallel", "larger batches use parallel hardware better"},
      {"init-tests-both", "it tests both swing-up and balance"},
      {"episode-actions-rewards",
       "large alternating torques early, small corrections later; rewards rise toward 0"},
  };
  return c;
}

const std::vector<Question>& questions() {
  static const std::vector<Question> q = {
      // Task 1
      {"1.1",
       1,
       "1",
       "The four phases of MCTS (selection, expansion, simulation, backpropagation): each at work.",
       {}},
      {"1.2",
       1,
       "2",
       "How does UCB balance exploration and exploitation?",
       {"ucb-sqrt2-cartpole", "ucb-sqrt2-lake", "ucb-c-explores"}},
      {"1.3",
       1,
       "3",
       "Why many simulations from a node rather than one?",
       {"sims-variance-falls", "sims-better-decisions", "muzero-simulations"}},
      {"1.4",
       1,
       "4",
       "What do random rollouts contribute to a position's value?",
       {"rollouts-unbiased"}},
      {"1.5",
       1,
       "5",
       "How do policy priors and value networks enter the search, and how do priors steer which "
       "moves get explored?",
       {"priors-steer", "pendulum-fitted-value"}},
      {"1.6",
       1,
       "6",
       "How does backpropagation update visit counts and values; why does careful aggregation "
       "matter?",
       {"trace-incremental-means"}},
      {"1.7",
       1,
       "7",
       "How does the exploration constant (c, c_puct) change search, and how to tune it?",
       {"muzero-c-puct"}},
      {"1.8",
       1,
       "8",
       "How does temperature shape final move selection, and why lower it over training?",
       {"temperature-greedy-explores", "muzero-temperature"}},
      {"1.9",
       1,
       "9",
       "How does MCTS differ from minimax / alpha-beta on deep or wide trees, and what does it "
       "offer when no evaluation function exists?",
       {"mcts-asymmetric", "mcts-no-evaluation"}},
      {"1.x",
       1,
       "extra",
       "The MuZero agent: learning curves of MCTS, naive depth search and policy-only acting, and "
       "the effect of its settings.",
       {}},
      // Task 2
      {"2.1",
       2,
       "1",
       "How does increasing the number of planning steps n affect learning?",
       {"dyna-n-plus-1", "dyna-time-linear", "dyna-same-final", "dyna-episodes-to-80",
        "maze-figure-8-2"}},
      {"2.2",
       2,
       "2",
       "What happens when training on the slippery lake with the deterministic algorithm "
       "unchanged?",
       {"slippery-model-wrong", "slippery-shrink-n", "slippery-target", "slippery-time-aware"}},
      {"2.3",
       2,
       "3",
       "Does planning even help here, and how (the reward is sparse: 1 at the goal)?",
       {"dyna-n-plus-1", "dyna-n1-n2"}},
      {"2.4",
       2,
       "4",
       "With N1 episodes to the first goal and N2 more to the second, how does n affect N1 and "
       "N2?",
       {"dyna-n1-n2"}},
      {"2.5",
       2,
       "5",
       "How would each help: a Q baseline; changing epsilon over time or another policy; changing "
       "n over time; modifying the reward; prioritized sweeping?",
       {"improve-baseline", "improve-epsilon", "improve-n-schedule", "improve-shaping",
        "improve-ps", "ps-maze-fewer-updates", "dyna-plus-blocking", "dyna-plus-shortcut"}},
      // Task 3
      {"3.1",
       3,
       "1",
       "How does the number of LQR iterations affect the MPC?",
       {"lqr-iter-balance", "lqr-converges-5-10", "lqr-time-linear"}},
      {"3.2",
       3,
       "2",
       "Without access to the model dynamics, can MPC still be used?",
       {"no-model-sampling", "no-model-learned"}},
      {"3.3",
       3,
       "3",
       "Do TIMESTEPS or N_BATCH matter?",
       {"horizon-plans-better", "horizon-costs-more", "batch-parallel"}},
      {"3.4", 3, "4", "Why start the pendulum in the downward position?", {"init-tests-both"}},
      {"3.5",
       3,
       "5",
       "As time goes on, what happens to the actions and the rewards? Why?",
       {"episode-actions-rewards"}},
      {"3.x",
       3,
       "extra",
       "Can a short horizon reach the optimum with a fitted terminal cost-to-go?",
       {}},
  };
  return q;
}

const Question& find_question(const std::string& id) {
  const auto& q = questions();
  const auto it = std::find_if(q.begin(), q.end(), [&](const Question& x) { return x.id == id; });
  if (it == q.end()) {
    std::vector<std::string> valid;
    for (const auto& x : q) valid.push_back(x.id);
    throw make_error("unknown question id '", id, "' (valid: ", join(valid), ")");
  }
  return *it;
}

const Claim& find_claim(const std::string& id) {
  const auto& c = claims();
  const auto it = std::find_if(c.begin(), c.end(), [&](const Claim& x) { return x.id == id; });
  if (it == c.end()) throw make_error("unknown claim id '", id, "'");
  return *it;
}

std::vector<const Question*> questions_of_claim(const std::string& claim_id) {
  std::vector<const Question*> out;
  for (const auto& q : questions())
    if (std::find(q.claims.begin(), q.claims.end(), claim_id) != q.claims.end()) out.push_back(&q);
  return out;
}

}  // namespace lookahead::lab
