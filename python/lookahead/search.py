"""Tree search over the true simulator of a world, as ``lookahead search``.

``search(env, ...)`` searches once from the current state of a
``lookahead.make`` env (the env is not changed: the search steps clones of
it) and returns the chosen action with the root's statistics. A
``Searcher`` keeps its searcher and its simulator model between calls, so a
loop of ``search`` / ``env.step`` / ``advance`` is the program's episode
move for move (the same random streams; pUCT's kept tree with
``reuse_tree``); ``episode`` runs that loop.

Algorithms (``algorithm_names()``): ``"uct"`` (UCB1 selection, one child
expanded per simulation, random rollouts at the leaves), ``"puct"``
(MuZero's pUCT with Dirichlet root noise, the default), ``"gumbel"``
(Gumbel MuZero's root: Gumbel-top-m and sequential halving), ``"depth"``
(also ``"naive"``: every action sequence to ``depth`` plies) and
``"prior"`` (the uniform prior alone, no search). Leaf values come from
``rollouts_per_leaf`` random rollouts of at most ``rollout_depth`` steps.
CartPole-v1/v0 and the lakes are searched directly; Pendulum-v1 through
``torques`` torques spread over [-2, 2], with ``value`` (a file from
``lookahead value-fit``) as the leaf value. The search runs in C++ without
the GIL.
"""

import os
from typing import Any, Dict, List, Optional

import numpy as np

from . import _lookahead
from ._lookahead import Error

__all__ = ["Searcher", "search", "episode", "algorithm_names"]


def algorithm_names() -> List[str]:
    """The algorithms ``Searcher`` knows (``"naive"`` is also accepted for ``"depth"``)."""
    return list(_lookahead.search_algorithm_names())


def _integer(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"search: {name} must be an integer, got {type(value).__name__} {value!r}")
    # Beyond a C++ int the ranges of the C++ side cannot be reached; say so here
    # rather than as pybind11's "incompatible function arguments".
    if not -2**31 <= int(value) < 2**31:
        raise Error(f"search: {name} = {value} is out of range")
    return int(value)


def _seed(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"search: seed must be an integer, got {type(value).__name__} {value!r}")
    if not -2**63 <= int(value) < 2**63:
        raise Error(f"search: seed = {value} is out of range")
    return int(value)


def _real(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"search: {name} must be a number, got {type(value).__name__} {value!r}")
    return float(value)


def _world(env: Any) -> "_lookahead.World":
    world = getattr(getattr(env, "unwrapped", None), "_world", None)
    if not isinstance(world, _lookahead.World):
        raise TypeError(f"search: env must be a lookahead env (lookahead.make(...)), got {type(env).__name__}")
    return world


class Searcher:
    """One tree search, its settings those of ``lookahead search``.

    algorithm: ``"uct"``, ``"puct"`` (default), ``"gumbel"``, ``"depth"`` /
        ``"naive"`` or ``"prior"``.
    simulations: simulations per search (1 to 1,000,000; default 100).
    depth: plies of ``"depth"`` (1 to 100; default 3).
    rollout_depth: steps of each random rollout at a leaf (default 50).
    exploration: UCT's c (default sqrt 2; scale it with the return range,
        e.g. 20 for CartPole).
    discount: of backups and rollouts, in [0, 1] (default 1).
    c1: pUCT's c1 (default 1.25; also Gumbel's interior pUCT).
    rollouts_per_leaf: random rollouts averaged per leaf (default 1).
    reuse_tree: pUCT keeps the chosen child's subtree as the next root (after
        ``advance``).
    seed: of the searches and rollouts (0 to 2**32 - 1).
    value: Pendulum-v1 only: a value file from ``lookahead value-fit``; its
        -V is the leaf value.
    torques: Pendulum-v1 only: the torque set's size (2 to 1000; default 5).

    A bad name or value raises ``lookahead.Error`` naming it; a value of the
    wrong type raises ``TypeError``. One Searcher searches one world (the
    first it is given).
    """

    def __init__(self, algorithm: str = "puct", *, simulations: int = 100, depth: int = 3,
                 rollout_depth: int = 50, exploration: Optional[float] = None,
                 discount: float = 1.0, c1: float = 1.25, rollouts_per_leaf: int = 1,
                 reuse_tree: bool = False, seed: int = 0, value: Optional[str] = None,
                 torques: int = 5) -> None:
        if not isinstance(algorithm, str):
            raise TypeError(f"search: algorithm must be a str, got {type(algorithm).__name__}")
        if not isinstance(reuse_tree, bool):
            raise TypeError(f"search: reuse_tree must be a bool, got {type(reuse_tree).__name__}")
        if value is not None:
            if not isinstance(value, (str, os.PathLike)):
                raise TypeError(f"search: value must be a path or None, got {type(value).__name__}")
            value = os.fspath(value)
        self._searcher = _lookahead.Searcher(
            algorithm, _integer("simulations", simulations), _integer("depth", depth),
            _integer("rollout_depth", rollout_depth),
            None if exploration is None else _real("exploration", exploration),
            _real("discount", discount), _real("c1", c1),
            _integer("rollouts_per_leaf", rollouts_per_leaf), reuse_tree,
            _seed(seed), value, _integer("torques", torques))

    @property
    def algorithm(self) -> str:
        """The algorithm's name (``"depth"`` for ``"naive"``)."""
        return self._searcher.algorithm

    @property
    def env_steps(self) -> int:
        """Simulator steps taken so far (tree transitions and rollouts)."""
        return self._searcher.env_steps

    def search(self, env: Any) -> Dict[str, Any]:
        """Searches from ``env``'s current state (the env is left as it is).

        Returns a dict: ``action`` (int; the Pendulum's ``torque`` too),
        ``visit_counts`` (int64, one per action), ``values`` (Q of each root
        action, 0 where unvisited), ``policy`` (the root visit distribution;
        Gumbel's improved policy), ``prior``, ``root_value``,
        ``simulations``, ``max_depth``, ``nodes``.
        """
        return self._searcher.search(_world(env))

    def advance(self, action: int) -> None:
        """Tells the search that ``action`` was taken (pUCT with
        ``reuse_tree`` keeps that child's subtree)."""
        self._searcher.advance(_integer("action", action))


def search(env: Any, *, algorithm: str = "puct", simulations: int = 100, **settings: Any) -> Dict[str, Any]:
    """One search from ``env``'s current state by a new ``Searcher(algorithm,
    simulations=..., **settings)``; see ``Searcher.search``."""
    return Searcher(algorithm, simulations=simulations, **settings).search(env)


def episode(env: Any, *, seed: int = 0, max_steps: int = 500, init: Any = None,
            searcher: Optional[Searcher] = None, **settings: Any) -> Dict[str, Any]:
    """One closed-loop episode as ``lookahead search`` plays it: ``reset(seed)``
    (then ``state = init`` when given), search, step with the chosen action,
    ``advance``, until the episode ends or ``max_steps`` steps.

    ``searcher`` continues a Searcher (as the program's episodes share one);
    without it a new ``Searcher(**settings)`` is made with ``settings['seed']``
    defaulting to ``seed``. Returns ``steps``, ``return``, ``terminated``,
    ``truncated``, ``mean_root_value``, ``max_depth``, ``simulations`` and the
    ``actions`` (int64 array).
    """
    seed = _integer("seed", seed)
    if _integer("max_steps", max_steps) < 1:
        raise Error(f"search.episode: max_steps = {max_steps} must be >= 1")
    if searcher is None:
        settings.setdefault("seed", seed)
        searcher = Searcher(**settings)
    elif settings:
        raise TypeError(f"search.episode: pass settings {sorted(settings)} to the Searcher, not with searcher=")
    env.reset(seed=seed)
    if init is not None:
        env.unwrapped.state = init
    actions: List[int] = []
    total = 0.0
    value_sum = 0.0
    max_depth = 0
    simulations = 0
    terminated = truncated = False
    while len(actions) < max_steps:
        r = searcher.search(env)
        simulations += r["simulations"]
        value_sum += r["root_value"]
        max_depth = max(max_depth, r["max_depth"])
        searcher.advance(r["action"])
        step_action = r["action"] if "torque" not in r else np.array([r["torque"]])
        _, reward, terminated, truncated, _ = env.step(step_action)
        actions.append(r["action"])
        total += reward
        if terminated or truncated:
            break
    return {"steps": len(actions), "return": total, "terminated": terminated,
            "truncated": truncated, "mean_root_value": value_sum / len(actions),
            "max_depth": max_depth, "simulations": simulations,
            "actions": np.array(actions, dtype=np.int64)}
