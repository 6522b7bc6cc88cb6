#include <lookahead/lab/questions.hpp>

#include <algorithm>
#include <map>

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
      {"slippery-more-planning-worse",
       "with the deterministic model unchanged, more planning on the slippery lake is worse (the "
       "official answer)"},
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

namespace {

// The conceptual answers, by question id (the measurements that test them
// are the experiments' findings).
const std::map<std::string, std::string>& answers() {
  static const std::map<std::string, std::string> a = {
      {"1.1",
       "Every simulation walks from the root. **Selection** descends by the tree policy (UCB1 or "
       "pUCT) through expanded nodes; **expansion** adds a child (UCT) or all children with their "
       "priors (pUCT); **simulation** values the new leaf by a random rollout to a depth limit "
       "(UCT) or by the value network (MuZero); **backpropagation** updates every node on the "
       "path back to the root: N ← N + 1, W ← W + G, Q = W / N, with G ← r + γG at each step up."},
      {"1.2",
       "UCB1 picks argmax_a Q(s, a) + c·√(ln N(s) / N(s, a)): the mean so far (exploitation) "
       "plus a bonus that grows slowly with the parent's visits and shrinks as the action is "
       "tried (exploration); an untried action's bonus is infinite. c = √2 is the constant of "
       "UCB1's regret bound for rewards in [0, 1] (Auer et al. 2002), not an optimum for a given "
       "problem: returns of another scale (CartPole's, up to 500) need c scaled with them."},
      {"1.3",
       "One rollout from a node is one sample of its return; the node's value is the mean of N "
       "samples, whose standard error SE = σ/√N falls as N grows, so more simulations rank the "
       "root's "
       "actions more reliably. In a tree they also deepen the search: visits concentrate on the "
       "good lines, whose values then rest on deeper estimates."},
      {"1.4",
       "A random rollout's return G is an unbiased estimate of the value of the random policy, "
       "E[G] = V^π_random(s), not of the optimal V*(s): it needs no evaluation function, but it is "
       "biased below V* by the gap between random and good play (a random CartPole falls within "
       "about 20 steps), and its variance falls only as 1/K with K rollouts per leaf."},
      {"1.5",
       "pUCT selects argmax_a Q(s, a) + c·P(s, a)·√(Σ_b N(s, b)) / (1 + N(s, a)), with "
       "MuZero's c = c1 + ln((Σ_b N(s, b) + c2 + 1) / c2): the policy network's prior P scales "
       "each action's exploration bonus, so the moves it likes are tried first and the unlikely "
       "ones rarely. The value network's v(s) replaces the rollout at a new leaf (G = v), "
       "trading the rollout's noise for the network's bias."},
      {"1.6",
       "Back from a leaf of value G, each node (s, a) on the path updates N ← N + 1, W ← W + G, "
       "Q = W / N (the incremental mean Q ← Q + (G − Q) / N), then G ← r + γG before its "
       "parent; MuZero normalises Q to [0, 1] by the least and greatest Q in the tree before "
       "pUCT uses it. Sums instead of means, a missing discount or the reward added on the wrong "
       "side make Q depend on how often a node was visited rather than on how good it is."},
      {"1.7",
       "c weighs the exploration term c·P·√(Σ_b N) / (1 + N) against Q: small c makes the search "
       "greedy (it deepens the "
       "first promising line and can miss a better one), large c spreads the visits toward the "
       "prior or uniformly. Its right value depends on the scale of Q — why MuZero normalises Q "
       "to [0, 1] by Q̄ = (Q − Q_min) / (Q_max − Q_min) — so it is tuned by sweeping c on the "
       "task's own return."},
      {"1.8",
       "The move is drawn from the root's visit counts, π(a) ∝ N(s, a)^(1/τ): τ = 1 plays in "
       "proportion to the visits (varied play, broad training data), τ → 0 plays argmax N (the "
       "search's best move). Lowering τ over training explores early, when the network and its "
       "visit counts are poor, and exploits late, when they are reliable."},
      {"1.9",
       "Minimax / alpha-beta searches every move to a fixed depth d and needs an evaluation "
       "function at the leaves: O(b^d) nodes, O(b^(d/2)) with perfect move ordering. MCTS grows "
       "an asymmetric tree toward the promising moves, can stop at any time with an answer "
       "(anytime), and values leaves by rollouts or a learned value, so it needs no hand-written "
       "evaluation. The homework's worlds have no adversary, so the comparison here is with a "
       "single-agent full-width search, not with alpha-beta on a game."},
      {"1.x",
       "MuZero learns a representation s⁰ = h(o), dynamics (r, s′) = g(s, a) and prediction "
       "(p, v) = f(s), trained unrolled K steps against the search's visit policy, the observed "
       "rewards and n-step value targets z_t = Σ_{i<n} γ^i r_{t+i} + γ^n v_{t+n}. The MCTS agent "
       "acts by pUCT over the learned model, the naive agent by a full-width depth search over "
       "it, the policy agent by p alone. The homework trains on CartPole-v0 (episodes end at 200 "
       "steps, solved at a mean of 195); the experiments here use CartPole-v1 (500 steps, solved "
       "at 475), whose longer episodes separate the agents and settings that all reach v0's "
       "ceiling. The homework's own v0 settings (40 simulations, K = 7, n = 15, γ = 0.99, its "
       "temperature schedule; examples/configs/muzero_cartpole_v0_homework.toml) reach a "
       "200-step self-play episode within 100 episodes on 5 of 5 seeds (docs/rl.md)."},
      {"2.1",
       "Dyna-Q: after each real step the Q-learning update Q(s, a) ← Q(s, a) + α[r + γ max_a′ "
       "Q(s′, a′) − Q(s, a)] and the model update Model(s, a) ← (r, s′), then n planning steps "
       "repeat that update on pairs drawn from the model. Each real step can so spread value "
       "n + 1 times, which cuts the real episodes needed once there is a value to spread, at a "
       "cost per step linear in n; on the deterministic lake every n converges to the same "
       "optimal policy."},
      {"2.2",
       "On the slippery lake a move goes where intended with probability 1/3 only; a "
       "deterministic model that keeps the last (r, s′) seen per pair is then mostly wrong, and "
       "planning spreads values along transitions that rarely happen. A count model P̂(s′ | s, "
       "a) = N(s, a, s′) / N(s, a) with expected updates Q(s, a) ← Σ_s′ P̂(s′ | s, a)[r + γ max "
       "Q(s′, ·)] plans with the right expectation."},
      {"2.3",
       "With a sparse reward (1 at the goal, 0 elsewhere) and Q0 = 0, no update changes anything "
       "before the first goal (every target is 0), so planning cannot shorten the search for it. "
       "After it, planning carries the goal's value back along the remembered path many times "
       "per real step, where Q-learning moves it one step per visit."},
      {"2.4",
       "N1 is the exploration's time to stumble on the goal: before it planning only spreads "
       "zeros, so N1 does not depend on n (except through the random stream). N2 depends on how "
       "far the goal's value has spread back after one success: with n planning steps per real "
       "step it covers the path quickly, so N2 falls sharply with n (about n + 1 backups per real "
       "step: N2 ∝ path length / (n + 1) at best)."},
      {"2.5",
       "A positive baseline Q0 is optimism: untried actions look better than tried ones, so even "
       "greedy play explores systematically. Decaying ε (ε_t = max(ε_min, ε0·d^t)), Boltzmann "
       "(π(a) ∝ exp(Q / T)) or a count bonus changes how the first goal is found. Changing n "
       "over time spends planning where the model is informative. Potential shaping F = "
       "γΦ(s′) − Φ(s) keeps the optimal policy (Ng, Harada and Russell 1999); other reward "
       "changes change the task. Prioritized sweeping backs up first the pairs whose value would "
       "change most, priority P = |r + γ max_a′ Q(s′, a′) − Q(s, a)|, queueing predecessors "
       "when P > θ."},
      {"3.1",
       "Each control step solves min over u_0..u_{T−1} of Σ_t θ_t² + 0.1 θ̇_t² + 0.001 u_t² "
       "subject to x_{t+1} = f(x_t, u_t) and |u_t| ≤ 2, applies u_0 and solves again from the "
       "next state (receding horizon). Box-constrained iLQR linearises f along the current plan, "
       "solves the LQR backward pass with a box QP for the controls, and takes a line-searched "
       "forward pass; LQR_ITER caps its iterations per step. Warm-started by the shifted "
       "previous plan, few iterations suffice once the plan has settled."},
      {"3.2",
       "MPC needs something to predict with. Without the true dynamics it can plan with a model "
       "learned from data, x_{t+1} = f̂(x_t, u_t) fitted by min Σ_t ‖x_{t+1} − f̂(x_t, u_t)‖² "
       "(here Ceres fits of the pendulum's physical parameters, or of a feature model whose "
       "features contain the true dynamics), or with a black-box simulator "
       "queried by sampling planners (random shooting, CEM, MPPI) that need no derivatives — "
       "derivative-free is not model-free: those planners still simulate."},
      {"3.3",
       "The horizon T sets how far the plan looks: too short and the payoff of swinging up lies "
       "beyond it, so the controller does not pump energy; longer costs more per solve (iLQR's "
       "work ∝ T) "
       "and compounds a learned model's error. N_BATCH is how many problems are solved at once: "
       "it changes no single solution, only the throughput, which the hardware's parallelism "
       "bounds."},
      {"3.4",
       "The torque limit, 2, is below the gravity torque m·g·l = 10 of a horizontal pendulum, so "
       "from hanging down (θ = π, θ̇ = 0) it cannot be lifted directly: the controller must pump "
       "energy by swinging, then catch and balance at the top. The start tests both the "
       "nonlinear swing-up and the linear stabilisation."},
      {"3.5",
       "Early the controller applies large torques that alternate with the swing, often at the "
       "±2 limit, to pump energy; near the top it applies small corrections. The reward −(θ² + "
       "0.1 θ̇² + 0.001 u²) rises toward 0 as the pendulum settles upright. Nothing is learned "
       "over time with a fixed model (f_t = f at every t): the controller re-plans from each new "
       "state, so "
       "what "
       "changes is the state, not the controller."},
      {"3.x",
       "With a terminal cost V(x_T) = the infinite-horizon cost-to-go, the T-step problem "
       "min Σ_{t<T} c(x_t, u_t) + V(x_T) has the long-horizon problem's solution (Bellman's "
       "principle of optimality); the fitted V here is the cost-to-go computed by value "
       "iteration on a grid and fitted by B-splines, so the short horizon comes as close as V "
       "is exact."},
  };
  return a;
}

}  // namespace

const std::vector<Question>& questions() {
  static const std::vector<Question> q = [] {
    // The questions without their answers (those come from answers()).
    struct Asked {
      std::string id;
      int task = 0;
      std::string number, text;
      std::vector<std::string> claims;
    };
    const std::vector<Asked> asked = {
        // Task 1
        {"1.1",
         1,
         "1",
         "The four phases of MCTS (selection, expansion, simulation, backpropagation): each at "
         "work.",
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
         "The MuZero agent: learning curves of MCTS, naive depth search and policy-only acting, "
         "and "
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
         {"slippery-model-wrong", "slippery-more-planning-worse", "slippery-shrink-n",
          "slippery-target", "slippery-time-aware"}},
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
         "How would each help: a Q baseline; changing epsilon over time or another policy; "
         "changing "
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
    std::vector<Question> list;
    for (const Asked& x : asked) {
      const auto it = answers().find(x.id);
      if (it == answers().end()) throw make_error("question ", x.id, " has no answer");
      list.push_back({x.id, x.task, x.number, x.text, x.claims, it->second});
    }
    return list;
  }();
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
