"""Registering lookahead's worlds with Gymnasium, when it is installed.

``lookahead.gym.register()`` adds ``lookahead/Pendulum-v1``,
``lookahead/CartPole-v1``, ``lookahead/CartPole-v0``,
``lookahead/FrozenLake-v1`` and ``lookahead/FrozenLake8x8-v1`` to Gymnasium's
registry, so ``gymnasium.make("lookahead/Pendulum-v1")`` returns a
``gymnasium.Env`` (with Gymnasium's own spaces and wrappers: TimeLimit,
OrderEnforcing, the env checker) whose steps are computed by lookahead.
Gymnasium is imported only here, and only when ``register()`` is called.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

__all__ = ["register", "to_gymnasium_space"]


def to_gymnasium_space(space: Any) -> Any:
    """The gymnasium.spaces equivalent of a lookahead space."""
    import gymnasium

    from .spaces import Box, Discrete

    if isinstance(space, Discrete):
        return gymnasium.spaces.Discrete(int(space.n), start=int(space.start))
    if isinstance(space, Box):
        return gymnasium.spaces.Box(space.low, space.high, space.shape, space.dtype)
    raise TypeError(f"no Gymnasium equivalent for {space!r}")


def _adapter_class() -> type:
    import gymnasium

    from .registration import _build, _lookup, spec

    class LookaheadGymnasiumEnv(gymnasium.Env):
        """A lookahead world behind gymnasium.Env; Gymnasium's TimeLimit
        (from the registration) ends the episodes, so the world has none."""

        def __init__(self, lookahead_id: str, render_mode: Optional[str] = None, **kwargs: Any):
            reg = _lookup(lookahead_id)
            self._env = _build(reg, spec(lookahead_id), 0, render_mode, kwargs)
            self.metadata = dict(self._env.metadata)
            self.render_mode = render_mode
            self.action_space = to_gymnasium_space(self._env.action_space)
            self.observation_space = to_gymnasium_space(self._env.observation_space)

        def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
            super().reset(seed=seed)
            if seed is None:
                seed = int(self.np_random.integers(0, 2**63))
            return self._env.reset(seed=seed, options=options)

        def step(self, action: Any):
            return self._env.step(action)

        def render(self):
            return self._env.render()

        @property
        def state(self) -> Any:
            return self._env.state

        @state.setter
        def state(self, value: Any) -> None:
            self._env.state = value

        def __getattr__(self, name: str) -> Any:
            if name.startswith("_"):
                raise AttributeError(name)
            return getattr(self._env, name)

    return LookaheadGymnasiumEnv


_registered = False


def register() -> None:
    """Registers the ``lookahead/<id>`` ids with Gymnasium (idempotent).
    Raises ImportError when gymnasium is not installed."""
    global _registered
    import gymnasium

    from .registration import _REGISTRY, spec

    if _registered:
        return
    cls = _adapter_class()
    for id in _REGISTRY:
        s = spec(id)
        gymnasium.register(
            id=f"lookahead/{id}",
            entry_point=cls,
            max_episode_steps=s.max_episode_steps,
            reward_threshold=s.reward_threshold,
            kwargs={"lookahead_id": id, **s.kwargs},
        )
    _registered = True


del np
