"""``make(id, **kwargs)``: the worlds by their Gymnasium ids.

Ids, their time limits (``max_episode_steps``) and keyword arguments are
Gymnasium's: ``Pendulum-v1`` (200; ``g``), ``CartPole-v1`` (500) and
``CartPole-v0`` (200; ``sutton_barto_reward``), ``FrozenLake-v1`` (100;
``map_name="4x4"``) and ``FrozenLake8x8-v1`` (200; ``map_name="8x8"``), both
lakes with ``desc``, ``map_name``, ``is_slippery=True``, ``success_rate``,
``reward_schedule``. Every id also takes ``render_mode`` and
``max_episode_steps``, and the C++ world's other physical parameters by name
(e.g. ``m``, ``l``, ``dt`` for the pendulum; ``masspole``, ``force_mag`` for the
cart-pole). An unknown id or argument raises ``lookahead.Error`` listing the
valid ones.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable, Dict, Optional, Sequence

import numpy as np

from . import _lookahead
from ._lookahead import Error
from .envs import CartPoleEnv, Env, FrozenLakeEnv, PendulumEnv

__all__ = ["EnvSpec", "make", "spec", "registry", "generate_random_map"]


@dataclasses.dataclass
class EnvSpec:
    """What Gymnasium's ``env.spec`` holds, for the attributes users read."""

    id: str
    entry_point: str
    reward_threshold: Optional[float] = None
    nondeterministic: bool = False
    max_episode_steps: Optional[int] = None
    order_enforce: bool = True
    disable_env_checker: bool = False
    kwargs: Dict[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.id.split("-v")[0]

    @property
    def version(self) -> int:
        return int(self.id.split("-v")[1])


def _time_limit(id: str, value: Any, registered: int) -> int:
    if value is None:
        return registered
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{id}: max_episode_steps must be an int or None, got {type(value).__name__} {value!r}")
    if value <= 0:
        raise Error(f"{id}: max_episode_steps = {value} must be > 0 (or None for the registered {registered})")
    return int(value)


def _numbers(id: str, kwargs: Dict[str, Any]) -> Dict[str, float]:
    out = {}
    for key, value in kwargs.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise TypeError(f"{id}: argument {key} must be a number, got {type(value).__name__} {value!r}")
        out[key] = float(value)
    return out


def _map_lines(id: str, desc: Any, map_name: Optional[str]) -> Sequence[str]:
    if desc is not None:
        rows = []
        for row in np.asarray(desc).tolist() if isinstance(desc, np.ndarray) else desc:
            if isinstance(row, bytes):
                row = row.decode()
            elif not isinstance(row, str):
                row = "".join(c.decode() if isinstance(c, bytes) else str(c) for c in row)
            rows.append(row)
        return rows
    if map_name is None:
        return generate_random_map()
    if map_name not in ("4x4", "8x8"):
        raise Error(f"{id}: unknown map_name {map_name!r} (valid: '4x4', '8x8'; or pass desc=)")
    return _lookahead.frozen_lake_map(map_name)


def generate_random_map(size: int = 8, p: float = 0.8, seed: Optional[int] = None) -> list:
    """A random ``size``×``size`` lake with a path from S to G (each cell
    frozen with probability ``p``). lookahead's own generator: the same seed
    gives a different map than Gymnasium's ``generate_random_map``."""
    if seed is None:
        seed = int(np.random.default_rng().integers(0, 2**63))
    return list(_lookahead.random_frozen_lake_map(int(size), float(p), int(seed)))


def _make_pendulum(id: str, limit: int, render_mode: Optional[str], kwargs: Dict[str, Any], spec: EnvSpec) -> Env:
    world = _lookahead.make_pendulum(_numbers(id, kwargs), limit)
    return PendulumEnv(world, render_mode, spec)


def _make_cartpole(id: str, limit: int, render_mode: Optional[str], kwargs: Dict[str, Any], spec: EnvSpec) -> Env:
    sutton_barto = kwargs.pop("sutton_barto_reward", False)
    if not isinstance(sutton_barto, (bool, np.bool_)):
        raise TypeError(f"{id}: sutton_barto_reward must be a bool, got {sutton_barto!r}")
    world = _lookahead.make_cartpole(id, _numbers(id, kwargs), bool(sutton_barto), limit)
    return CartPoleEnv(world, render_mode, spec)


def _make_frozen_lake(id: str, limit: int, render_mode: Optional[str], kwargs: Dict[str, Any], spec: EnvSpec) -> Env:
    desc = kwargs.pop("desc", None)
    map_name = kwargs.pop("map_name", None)
    slippery = kwargs.pop("is_slippery", True)
    if not isinstance(slippery, (bool, np.bool_)):
        raise TypeError(f"{id}: is_slippery must be a bool, got {slippery!r}")
    schedule = kwargs.pop("reward_schedule", None)
    if schedule is not None:
        if len(schedule) != 3:
            raise Error(f"{id}: reward_schedule must hold 3 numbers (goal, hole, frozen), got {schedule!r}")
        kwargs.update(zip(("reward_goal", "reward_hole", "reward_frozen"), schedule))
    lines = _map_lines(id, desc, map_name)
    text = "".join(line + "\n" for line in lines)
    world = _lookahead.make_frozen_lake(id, text, bool(slippery), _numbers(id, kwargs), limit)
    return FrozenLakeEnv(world, render_mode, spec)


@dataclasses.dataclass(frozen=True)
class _Registration:
    core_name: str  # the C++ registry's name (for its time limit)
    build: Callable[..., Env]
    entry_point: str
    reward_threshold: Optional[float]
    defaults: Dict[str, Any]


_REGISTRY: Dict[str, _Registration] = {
    "Pendulum-v1": _Registration("pendulum", _make_pendulum, "lookahead.envs:PendulumEnv", None, {}),
    "CartPole-v1": _Registration("cartpole", _make_cartpole, "lookahead.envs:CartPoleEnv", 475.0, {}),
    "CartPole-v0": _Registration("cartpole-v0", _make_cartpole, "lookahead.envs:CartPoleEnv", 195.0, {}),
    "FrozenLake-v1": _Registration(
        "frozenlake", _make_frozen_lake, "lookahead.envs:FrozenLakeEnv", 0.70, {"map_name": "4x4"}
    ),
    "FrozenLake8x8-v1": _Registration(
        "frozenlake8x8", _make_frozen_lake, "lookahead.envs:FrozenLakeEnv", 0.85, {"map_name": "8x8"}
    ),
}

#: The ids ``make`` accepts.
registry = tuple(_REGISTRY)


def _lookup(id: str) -> _Registration:
    if not isinstance(id, str):
        raise TypeError(f"make: id must be a str, got {type(id).__name__}")
    name = id.split("/", 1)[1] if id.startswith("lookahead/") else id
    if name not in _REGISTRY:
        raise Error(f"unknown environment '{id}' (valid: {', '.join(_REGISTRY)})")
    return _REGISTRY[name]


def spec(id: str) -> EnvSpec:
    """The registered spec of an id (its time limit, reward threshold, defaults)."""
    reg = _lookup(id)
    name = id.split("/", 1)[-1]
    return EnvSpec(
        id=name,
        entry_point=reg.entry_point,
        reward_threshold=reg.reward_threshold,
        max_episode_steps=_lookahead.registered_time_limit(reg.core_name),
        kwargs=dict(reg.defaults),
    )


def make(id: str, max_episode_steps: Optional[int] = None, render_mode: Optional[str] = None, **kwargs: Any) -> Env:
    """Builds a world as ``gymnasium.make(id, **kwargs)`` would: the time
    limit applied, ``env.spec`` filled in. See the module doc for the ids and
    their arguments."""
    reg = _lookup(id)
    s = spec(id)
    return _build(reg, s, _time_limit(s.id, max_episode_steps, s.max_episode_steps), render_mode, kwargs)


def _build(reg: _Registration, s: EnvSpec, limit: int, render_mode: Optional[str], kwargs: Dict[str, Any]) -> Env:
    merged = {**reg.defaults, **kwargs}
    if "desc" in kwargs and "map_name" not in kwargs:
        merged.pop("map_name", None)  # desc wins over the registered map, as in Gymnasium
    s.kwargs = dict(merged, render_mode=render_mode) if render_mode is not None else dict(merged)
    s.max_episode_steps = limit if limit > 0 else None
    return reg.build(s.id, limit, render_mode, dict(merged), s)
