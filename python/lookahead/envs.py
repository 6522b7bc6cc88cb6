"""The worlds with Gymnasium's ``Env`` interface, over lookahead's C++ worlds.

``reset(seed=None, options=None) -> (obs, info)`` and
``step(action) -> (obs, reward, terminated, truncated, info)`` behave as
Gymnasium's do for the same world, with the time limit applied (``make``
builds the env the way ``gymnasium.make`` does, TimeLimit included). The
numbers of each step are the C++ world's, which match Gymnasium's bit for bit.

One difference: the start state that ``reset(seed=s)`` draws comes from
lookahead's own generator (xoshiro256++), so it differs from Gymnasium's for
the same ``s``; the dynamics from any given state are the same. The lookahead
CLI draws the same start for the same seed.
"""

from __future__ import annotations

import math
import warnings
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _lookahead, rendering
from ._lookahead import Error
from .spaces import Box, Discrete, Space

__all__ = ["Env", "PendulumEnv", "CartPoleEnv", "FrozenLakeEnv"]

_SEED_LIMIT = 2**64


def _check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"reset: seed must be an int or None, got {type(seed).__name__} {seed!r}")
    if not 0 <= int(seed) < _SEED_LIMIT:
        raise Error(f"reset: seed = {seed} must be in [0, 2**64)")
    return int(seed)


class Env:
    """What every world shares: spaces, spec, seeding, render mode.

    ``unwrapped`` is the env itself: the time limit lives in the C++ world
    (``spec.max_episode_steps``), so there is no wrapper to peel off.
    """

    metadata: Dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 30}
    action_space: Space
    observation_space: Space

    def __init__(self, world: "_lookahead.World", render_mode: Optional[str], spec: Any):
        modes = self.metadata["render_modes"]
        if render_mode == "human":
            raise Error(
                f"{world.name}: render_mode='human' is not supported (lookahead opens no window); "
                "use render_mode='rgb_array' and show or record the frames render() returns"
            )
        if render_mode is not None and render_mode not in modes:
            raise Error(f"{world.name}: unknown render_mode {render_mode!r} (valid: None, {', '.join(map(repr, modes))})")
        self._world = world
        self.render_mode = render_mode
        self.spec = spec
        self._np_random: Optional[np.random.Generator] = None
        self._np_random_seed: Optional[int] = None

    # -- Gymnasium's Env -------------------------------------------------
    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> Tuple[Any, dict]:
        """Starts an episode. ``seed`` fixes the start; ``None`` continues
        from the generator of the last seed (or fresh entropy the first time)."""
        if seed is not None:
            core_seed = _check_seed(seed)
            self._np_random = np.random.default_rng(core_seed)
            self._np_random_seed = core_seed
        else:
            core_seed = int(self.np_random.integers(0, 2**63))
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"reset: options must be a dict or None, got {type(options).__name__}")
        return self._reset(core_seed, options or {}), self._reset_info()

    def step(self, action: Any) -> Tuple[Any, float, bool, bool, dict]:
        """One step: ``(observation, reward, terminated, truncated, info)``."""
        return self._world.step(action)

    def render(self) -> Any:
        """The frame of the current state (``rgb_array``: uint8, H×W×3)."""
        if self.render_mode is None:
            warnings.warn(
                f"{self._world.name}: render() without a render_mode; pass render_mode='rgb_array' to make()",
                stacklevel=2,
            )
            return None
        return self._render(self.render_mode)

    def close(self) -> None:
        """Nothing to release; present for Gymnasium's interface."""

    @property
    def unwrapped(self) -> "Env":
        return self

    @property
    def np_random(self) -> np.random.Generator:
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @property
    def np_random_seed(self) -> Optional[int]:
        return self._np_random_seed

    def __enter__(self) -> "Env":
        return self

    def __exit__(self, *args: Any) -> bool:
        self.close()
        return False

    def __str__(self) -> str:
        return f"<{type(self).__name__}<{self.spec.id if self.spec else self._world.name}>>"

    __repr__ = __str__

    # -- lookahead's additions -------------------------------------------
    @property
    def elapsed_steps(self) -> int:
        """Steps since the last reset (what the time limit counts)."""
        return self._world.elapsed_steps

    @property
    def params(self) -> Dict[str, float]:
        """The world's physical parameters as the C++ world holds them."""
        return dict(self._world.params())

    def _get_obs(self) -> Any:
        return self._world.observation()

    # -- per world -------------------------------------------------------
    def _reset(self, seed: int, options: dict) -> Any:
        if options:
            raise Error(f"{self._world.name}: reset options {sorted(options)} are not supported")
        return self._world.reset(seed)

    def _reset_info(self) -> dict:
        return {}

    def _render(self, mode: str) -> Any:
        raise NotImplementedError


class PendulumEnv(Env):
    """Pendulum-v1. ``state`` is (theta, thetadot), theta = 0 upright, never wrapped."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, world: "_lookahead.World", render_mode: Optional[str] = None, spec: Any = None):
        super().__init__(world, render_mode, spec)
        p = world.params()
        self.max_speed, self.max_torque = p["max_speed"], p["max_torque"]
        self.dt, self.g, self.m, self.l = p["dt"], p["g"], p["m"], p["l"]
        self.action_space = Box(-self.max_torque, self.max_torque, (1,), np.float32)
        high = np.array([1.0, 1.0, self.max_speed], dtype=np.float32)
        self.observation_space = Box(-high, high, dtype=np.float32)

    @property
    def state(self) -> np.ndarray:
        """A float64 copy of (theta, thetadot); assign to set it (e.g. ``[np.pi, 1]``)."""
        return self._world.state

    @state.setter
    def state(self, value: Any) -> None:
        self._world.state = value

    def _reset(self, seed: int, options: dict) -> Any:
        unknown = sorted(set(options) - {"x_init", "y_init"})
        if unknown:
            raise Error(f"Pendulum-v1: unknown reset options {unknown} (valid: x_init, y_init)")
        x = options.get("x_init")
        y = options.get("y_init")
        if x is None and y is None:
            return self._world.reset(seed)
        x = math.pi if x is None else x
        y = 1.0 if y is None else y
        for name, v in (("x_init", x), ("y_init", y)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise TypeError(f"Pendulum-v1: reset option {name} must be a number, got {type(v).__name__}")
        return self._world.reset_pendulum(seed, float(x), float(y))

    def _render(self, mode: str) -> np.ndarray:
        return rendering.pendulum_frame(float(self._world.state[0]))


class CartPoleEnv(Env):
    """CartPole-v1 / v0. ``state`` is (x, x_dot, theta, theta_dot)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, world: "_lookahead.World", render_mode: Optional[str] = None, spec: Any = None):
        super().__init__(world, render_mode, spec)
        p = world.params()
        self.x_threshold = p["x_threshold"]
        self.theta_threshold_radians = p["theta_threshold"]
        self.length = p["length"]
        self.action_space = Discrete(2)
        f32max = np.finfo(np.float32).max
        high = np.array([self.x_threshold * 2, f32max, self.theta_threshold_radians * 2, f32max], dtype=np.float32)
        self.observation_space = Box(-high, high, dtype=np.float32)

    @property
    def state(self) -> np.ndarray:
        """A float64 copy of (x, x_dot, theta, theta_dot); assign to set it."""
        return self._world.state

    @state.setter
    def state(self, value: Any) -> None:
        self._world.state = value

    def _render(self, mode: str) -> np.ndarray:
        return rendering.cartpole_frame(self._world.state, self.x_threshold, self.length)


class FrozenLakeEnv(Env):
    """FrozenLake-v1 / FrozenLake8x8-v1. ``s`` (also ``state``) is row * ncol + col."""

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 4}

    def __init__(self, world: "_lookahead.World", render_mode: Optional[str] = None, spec: Any = None):
        super().__init__(world, render_mode, spec)
        self._lines: List[str] = list(world.map_lines())
        self.desc = np.asarray([list(line) for line in self._lines], dtype="c")
        self.nrow, self.ncol = self.desc.shape
        self.action_space = Discrete(4)
        self.observation_space = Discrete(int(world.num_states))
        self._P: Optional[Dict[int, Dict[int, list]]] = None
        self.lastaction: Optional[int] = None

    def step(self, action: Any) -> Tuple[Any, float, bool, bool, dict]:
        result = self._world.step(action)
        self.lastaction = int(action)
        return result

    @property
    def s(self) -> int:
        return self._world.state

    @s.setter
    def s(self, value: Any) -> None:
        self._world.state = value

    state = s

    @property
    def P(self) -> Dict[int, Dict[int, list]]:
        """Gymnasium's transition table: ``P[s][a]`` is a list of
        ``(prob, next_state, reward, terminated)`` in Gymnasium's order."""
        if self._P is None:
            w = self._world
            self._P = {s: {a: list(w.transitions(s, a)) for a in range(4)} for s in range(int(w.num_states))}
        return self._P

    def queue_uniforms(self, uniforms: Any) -> None:
        """lookahead's addition: the next steps use these draws in [0, 1) in
        order instead of the generator's, to replay a recorded slippery run."""
        self._world.queue_uniforms([float(u) for u in uniforms])

    @property
    def last_uniform(self) -> float:
        """The uniform draw the last reset or step used."""
        return self._world.last_uniform

    def _reset(self, seed: int, options: dict) -> Any:
        self.lastaction = None
        return self._world.reset(seed)  # Gymnasium's lake has no reset options: ignored

    def _reset_info(self) -> dict:
        return {"prob": 1}

    def _render(self, mode: str) -> Any:
        if mode == "ansi":
            return rendering.frozen_lake_text(self._lines, self._world.state, self.lastaction)
        return rendering.frozen_lake_frame(self._lines, self._world.state)
