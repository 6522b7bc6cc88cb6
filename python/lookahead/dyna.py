"""Dyna-Q and its family on FrozenLake, as ``lookahead dyna``.

``train`` trains one agent per seed (seed, seed + 1, ...) on a lake (or a
Sutton & Barto maze) and, after every episode, computes the exact success
probability of the greedy policy from the lake's transition table. It
returns the summary of ``lookahead dyna --json`` (medians over seeds, a seed
that never got there counting as infinite) with the per-seed N1, N2 and
first optimal episode and every episode's record as numpy arrays, and the
trained agents (``run["agents"]``: one ``DynaAgent`` per seed, whose ``q``
is a numpy view onto its C++ Q table). The training runs in C++ without the
GIL, so Python threads can train side by side.

The exact oracles on their own: ``value_iteration`` (optimal values, Q,
policy and success probability of a lake or maze, to a fixed point or within
a horizon by backward induction over the steps left) and
``success_probability`` (the exact success probability of a given policy,
stationary or per steps left).
"""

from typing import Any, Dict, List, Optional, Sequence, Union

from . import _lookahead


def agent_names() -> List[str]:
    """The agents ``train`` knows, in the order of ``lookahead dyna --help``."""
    return list(_lookahead.dyna_agent_names())


def train(map: str = "8x8", *, agent: str = "dyna", planning: int = 10,
          episodes: int = 500, seeds: int = 10, seed: int = 0, slippery: bool = False,
          maze: Optional[str] = None, explore: str = "epsilon",
          epsilon: Optional[float] = None, temperature: Optional[float] = None,
          bonus: Optional[float] = None, q0: Optional[float] = None, shaping: str = "none",
          time_limit: Union[str, int, None] = "registered", alpha: float = 0.1,
          gamma: float = 0.95, kappa: float = 1e-3, theta: float = 1e-4,
          run_to_empty: bool = False, threads: int = 1) -> Dict[str, Any]:
    """Trains ``seeds`` agents for ``episodes`` episodes each.

    map: ``"4x4"``, ``"8x8"`` or a map file (rows of S, F, H, G).
    agent: ``"q"``, ``"dyna"``, ``"dyna-stoch"``, ``"dyna-stoch-expected"``,
        ``"dyna-plus"``, ``"ps"``, ``"ps-stoch"`` or ``"time-aware"``.
    planning: planning updates per real step (n).
    explore: ``"greedy"``, ``"epsilon"``, ``"epsilon-linear"``, ... ,
        ``"boltzmann"``, ``"ucb"``, ``"optimistic"`` (see ``lookahead dyna
        --help``); ``epsilon``, ``temperature``, ``bonus``, ``q0`` override the
        preset.
    shaping: ``"none"``, ``"potential"``, ``"potential-grid"``, ``"step-penalty"``,
        ``"hole-penalty"``, ``"scaled-goal"``, ``"step-terminal"`` (-1 per step, +100 at
        the goal, -100 in a hole).
    time_limit: ``"registered"`` (100 on 4x4, 200 otherwise), ``None`` (no
        limit) or a number of steps.
    threads: seeds trained in parallel; the numbers do not depend on it.

    Returns a dict: the summary keys of ``lookahead dyna --json``
    (``n1_median``, ``n2_median``, ``first_optimal_episode_median``,
    ``final_success_probability_median``, ``optimal_success_probability``,
    ``total_updates``, ``updates_per_second``, ...), the per-seed lists ``n1``,
    ``n2``, ``first_optimal_episode`` (None where never), and ``per_episode``:
    numpy arrays ``seed``, ``episode``, ``steps``, ``return``, ``success``,
    ``updates`` (cumulative), ``greedy_success`` (exact), ``greedy_optimal``,
    one entry per seed and episode; and ``agents``, the trained agents
    (``DynaAgent``, one per seed in seed order) with ``q`` (a read-only
    (states, actions) float64 numpy view onto the agent's Q table, no copy;
    the agent stays alive while the view does), ``greedy_policy`` (what train
    evaluated after the last episode: the greedy actions (states,), ties to
    the lowest index, or for ``time-aware`` its policy per steps left
    (time_limit + 1, states) as ``success_probability`` takes it), ``name``,
    ``seed``, ``horizon`` (the time limit), ``value_updates``.

    A bad name or value raises ``lookahead.Error`` naming it.
    """
    return _lookahead.dyna_train(map, maze or "", slippery, agent, planning, episodes, seeds,
                                 seed, explore, epsilon, temperature, bonus, q0, shaping,
                                 time_limit, alpha, gamma, kappa, theta, run_to_empty, threads)


DynaAgent = _lookahead.DynaAgent

MapLike = Union[str, Sequence[str]]


def _map_text(map: MapLike) -> str:
    """A map name or file as given; a list of rows as the map's text."""
    if isinstance(map, str):
        return map
    rows = list(map)
    if not rows or not all(isinstance(r, str) for r in rows):
        raise TypeError("map must be \"4x4\", \"8x8\", a map file or a list of rows (str)")
    return "\n".join(rows) + "\n"


def value_iteration(map: MapLike = "8x8", *, slippery: bool = False, gamma: float = 1.0,
                    horizon: Optional[int] = None, maze: Optional[str] = None,
                    tolerance: float = 1e-12, max_iterations: int = 1000000) -> Dict[str, Any]:
    """The exact optimum of a lake (or a Sutton & Barto maze) by dynamic programming.

    map: ``"4x4"``, ``"8x8"``, a map file, or the map's rows (``["SFFF", ...]``).
    gamma: discount in [0, 1] of the lake's rewards (1 at the goal): with
        gamma = 1 the values are success probabilities.
    horizon: ``None``: value iteration to a fixed point (Gauss-Seidel from 0,
        stopping when no value moves by ``tolerance``); a number H >= 0:
        backward induction over h = 0..H steps left, exact - the plan of the
        ``time-aware`` agent on the true model.

    Returns a dict: ``values`` ((states,), or (H + 1, states) with
    ``values[h]`` for h steps left), ``q`` ((states, actions); with H steps
    left), ``policy`` (int64 (states,), ties to the lowest index; or
    (H + 1, states) with ``policy[h]`` the action with h steps left and row 0
    = -1, no step left), ``success_probability`` (the exact success
    probability of that policy from the start, within the horizon),
    ``optimal_success_probability`` (the best possible, as ``lookahead dyna``
    reports it), ``start_state``, ``gamma``, ``horizon``, ``converged``,
    ``iterations``, ``residual``, ``backups``.
    """
    return _lookahead.dyna_value_iteration(_map_text(map), maze or "", slippery, gamma, horizon,
                                           tolerance, max_iterations)


def success_probability(policy: Any, map: MapLike = "8x8", *, slippery: bool = False,
                        horizon: Optional[int] = None, maze: Optional[str] = None) -> float:
    """The exact probability that a deterministic policy reaches the goal from the start.

    policy: integer actions, either one per state (shape (states,):
        stationary) or per steps left (shape (K + 1, states): row h is the
        action with h steps left, row 0 is not used - the layout
        ``value_iteration(horizon=K)["policy"]`` and a ``time-aware`` agent's
        ``greedy_policy`` have); the episode starts with ``horizon`` <= K
        steps left.
    horizon: steps within which the goal must be reached; ``None`` for no
        limit (stationary policies only).

    The number is the library's exact evaluation, the one ``train`` reports
    as ``greedy_success`` after every episode.
    """
    return _lookahead.dyna_success_probability(policy, _map_text(map), maze or "", slippery,
                                               horizon)
