"""Dyna-Q and its family on FrozenLake, as ``lookahead dyna``.

``train`` trains one agent per seed (seed, seed + 1, ...) on a lake (or a
Sutton & Barto maze) and, after every episode, computes the exact success
probability of the greedy policy from the lake's transition table. It
returns the summary of ``lookahead dyna --json`` (medians over seeds, a seed
that never got there counting as infinite) with the per-seed N1, N2 and
first optimal episode and every episode's record as numpy arrays. The
training runs in C++ without the GIL, so Python threads can train side by
side.
"""

from typing import Any, Dict, List, Optional, Union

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
        ``"hole-penalty"``, ``"scaled-goal"``, ``"notebook"`` (-1 per step, +100 at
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
    one entry per seed and episode.

    A bad name or value raises ``lookahead.Error`` naming it.
    """
    return _lookahead.dyna_train(map, maze or "", slippery, agent, planning, episodes, seeds,
                                 seed, explore, epsilon, temperature, bonus, q0, shaping,
                                 time_limit, alpha, gamma, kappa, theta, run_to_empty, threads)
