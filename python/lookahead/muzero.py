"""MuZero, as ``lookahead muzero train|eval``.

``train(config, env=..., seed=..., out=...)`` runs the MuZero learning loop
(self-play with search over the learned model, prioritised replay, unrolled
training, periodic greedy evaluation) on a discrete world. The configuration
is what ``lookahead muzero train --config`` reads — a TOML file, or a dict
of the same sections and keys (``{"budget": {"max_env_steps": 2000}}``),
which is written as TOML and read by the same C++ reader, so a key is
accepted or refused exactly as the program would. It returns the summary of
``lookahead muzero train --json`` and the training log, one entry per
episode, as numpy arrays. With ``out`` the run directory is the program's
(checkpoint.bin, log.csv, config.toml, run.toml): ``lookahead muzero eval
--checkpoint out`` reads it, and ``load`` reads the program's.

``load(checkpoint)`` loads a run back as a ``MuZeroAgent`` whose ``act(obs)``
plans from an observation of ``lookahead.make(agent.env_id)`` with the
configured search (greedy by default), so it drops into a Gymnasium loop.

Training and acting run in C++ without the GIL: two Python threads train
side by side.
"""

import json
import math
import os
import re
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _lookahead
from ._lookahead import Error

__all__ = ["train", "load", "MuZeroAgent", "to_toml", "environment_names", "search_names"]

PathLike = Union[str, "os.PathLike[str]"]

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def environment_names() -> List[str]:
    """The worlds MuZero trains on: ``cartpole`` (CartPole-v1),
    ``cartpole-v0``, ``frozenlake``, ``frozenlake8x8`` (non-slippery),
    ``frozenlake-slippery``, ``frozenlake8x8-slippery`` (``muzero train --env``)."""
    return list(_lookahead.muzero_environment_names())


def search_names() -> List[str]:
    """The ways an agent acts: ``mcts``, ``gumbel``, ``naive``, ``policy``."""
    return list(_lookahead.muzero_acting_modes())


def _key(key: Any, path: str) -> str:
    if not isinstance(key, str):
        raise TypeError(f"muzero config: key {key!r} in {path or 'the root'} must be a str")
    return key if _BARE_KEY.match(key) else json.dumps(key)


def _value(value: Any, path: str) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        text = repr(v)
        # TOML floats need a fraction or an exponent ("1e-05" and "2.0" are fine).
        return text if any(c in text for c in ".eE") else text + ".0"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(v, f"{path}[{i}]") for i, v in enumerate(list(value))) + "]"
    raise TypeError(f"muzero config: {path} = {value!r} ({type(value).__name__}) is not a TOML value "
                    "(use bool, int, float, str or a list of them)")


def to_toml(config: Mapping[str, Any]) -> str:
    """The TOML text of a configuration dict: its scalar entries at the top,
    each nested dict a ``[section]``. Types only are checked here (keys and
    ranges are the C++ reader's)."""
    if not isinstance(config, Mapping):
        raise TypeError(f"muzero config must be a dict, got {type(config).__name__}")
    lines: List[str] = []

    def table(d: Mapping[str, Any], prefix: str, header: Optional[str]) -> None:
        scalars = [(k, v) for k, v in d.items() if not isinstance(v, Mapping)]
        tables = [(k, v) for k, v in d.items() if isinstance(v, Mapping)]
        if header is not None:
            lines.append(f"[{header}]")
        for k, v in scalars:
            path = f"{prefix}.{k}" if prefix else str(k)
            lines.append(f"{_key(k, prefix)} = {_value(v, path)}")
        for k, v in tables:
            path = f"{prefix}.{k}" if prefix else str(k)
            name = _key(k, prefix)
            table(v, path, f"{header}.{name}" if header else name)

    table(config, "", None)
    return "\n".join(lines) + "\n"


def _path(value: Any, name: str) -> str:
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"muzero: {name} must be a path, got {type(value).__name__}")
    return os.fspath(value)


def train(config: Union[None, Mapping[str, Any], PathLike] = None, *, env: str = "cartpole",
          seed: Optional[int] = None, out: Optional[PathLike] = None,
          stop_when_solved: bool = False, resume: bool = False) -> Dict[str, Any]:
    """Trains MuZero on ``env`` (``environment_names()``).

    config: None (the built-in CartPole configuration, as
        examples/configs/muzero_cartpole.toml), a TOML file path, or a dict of
        the file's sections and keys.
    seed: overrides the configuration's seed (``--seed``).
    out: the run directory (``--out``): new, empty, or an earlier run's; None
        keeps the run in memory (nothing written; ``load`` needs a directory).
    stop_when_solved: stop at the first evaluation at or above the threshold.
    resume: continue the checkpoint in ``out`` exactly.

    Returns a dict: the keys of ``lookahead muzero train --json`` (``status``,
    ``env_steps``, ``episodes``, ``training_steps``, ``evaluations``,
    ``wall_seconds``, ``eval_mean_return`` (NaN before the first
    evaluation), ``best_eval_mean_return``, ``final_eval_mean_return`` (with
    ``eval.keep_best``, the default: the kept network on held-out episodes;
    NaN with ``keep_best = false``),
    ``solve_threshold``,
    ``env_steps_to_solve`` (None when never), ``episodes_to_solve``,
    ``wall_seconds_to_solve``, ``message``, ...) and ``log``: numpy arrays with
    one entry per episode, the columns of log.csv (``episode``,
    ``env_steps``, ``training_steps``, ``length`` as int64; ``wall_seconds``,
    ``return``, ``temperature``, ``loss_total``, ``loss_policy``,
    ``loss_value``, ``loss_reward`` — NaN where no training step followed —,
    ``eval_mean``, ``eval_std`` — NaN where no evaluation ran).

    A bad key or value raises ``lookahead.Error`` naming it (the program's
    message); a non-finite loss stops the run with ``status`` ``"non_finite_loss"``.
    """
    if not isinstance(env, str):
        raise TypeError(f"muzero.train: env must be a str, got {type(env).__name__}")
    config_path: Optional[str] = None
    config_text: Optional[str] = None
    if isinstance(config, Mapping):
        config_text = to_toml(config)
    elif config is not None:
        config_path = _path(config, "config")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
        raise TypeError(f"muzero.train: seed must be an int or None, got {type(seed).__name__}")
    if seed is not None and not -2**63 <= int(seed) < 2**63:
        raise Error(f"muzero.train: seed = {seed} is out of range")
    for name, flag in (("stop_when_solved", stop_when_solved), ("resume", resume)):
        if not isinstance(flag, bool):
            raise TypeError(f"muzero.train: {name} must be a bool, got {type(flag).__name__}")
    return _lookahead.muzero_train(env, config_path, config_text, "config dict",
                                   None if seed is None else int(seed),
                                   None if out is None else _path(out, "out"),
                                   stop_when_solved, resume)


class MuZeroAgent:
    """A trained run: its networks, the world it trained on, and the search it
    acts by. Made by ``load``."""

    def __init__(self, agent: "_lookahead.MuZeroAgent") -> None:
        self._agent = agent

    @property
    def env(self) -> str:
        """The world's registry name (``cartpole``, ...)."""
        return self._agent.env

    @property
    def env_id(self) -> str:
        """Its id for ``lookahead.make`` (``CartPole-v1``, ...)."""
        return self._agent.env_id

    @property
    def search(self) -> str:
        """How it acts: ``mcts``, ``gumbel``, ``naive`` or ``policy``."""
        return self._agent.search

    @property
    def num_actions(self) -> int:
        return self._agent.num_actions

    @property
    def stack_frames(self) -> int:
        """Observations stacked into the network's input (the run's replay.stack_frames)."""
        return self._agent.stack_frames

    def reset(self, seed: int = 0) -> None:
        """Starts an episode: reseeds the searches and forgets the stacked
        observations. Call it after each ``env.reset``."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise TypeError(f"MuZeroAgent.reset: seed must be an int, got {type(seed).__name__} {seed!r}")
        if not 0 <= int(seed) < 2**64:
            raise Error(f"MuZeroAgent.reset: seed = {seed} must be in [0, 2**64)")
        self._agent.reset(int(seed))

    def decide(self, observation: Any, temperature: float = 0.0) -> Dict[str, Any]:
        """Plans from ``observation`` (an observation of ``lookahead.make(env_id)``:
        CartPole's float array, the lake's state index) and returns ``action``,
        ``root_value`` and ``policy`` (the search's policy target).
        ``temperature`` 0 is the greedy move (no root noise)."""
        return self._agent.decide(observation, float(temperature))

    def act(self, observation: Any, temperature: float = 0.0) -> int:
        """The action for ``observation``: ``decide(observation, temperature)["action"]``."""
        return self._agent.decide(observation, float(temperature))["action"]

    def evaluate(self, episodes: int = 20) -> Dict[str, Any]:
        """``lookahead muzero eval``'s greedy episodes from the run's evaluation
        seed: ``returns``, ``lengths`` (numpy), ``mean_return``, ``std_return``."""
        if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)):
            raise TypeError(f"MuZeroAgent.evaluate: episodes must be an int, got {type(episodes).__name__}")
        if not -2**31 <= int(episodes) < 2**31:
            raise Error(f"MuZeroAgent.evaluate: episodes = {episodes} is out of range")
        return self._agent.evaluate(int(episodes))

    @property
    def summary(self) -> Dict[str, Any]:
        """The run's summary when it was saved (``train``'s keys)."""
        return self._agent.summary()

    @property
    def log(self) -> Dict[str, np.ndarray]:
        """The run's log when it was saved (``train``'s ``log``)."""
        return self._agent.log()

    def __repr__(self) -> str:
        return f"<MuZeroAgent {self.env_id} by {self.search}>"


def load(checkpoint: PathLike, *, search: Optional[str] = None,
         simulations: Optional[int] = None) -> MuZeroAgent:
    """Loads a run directory (``train(out=...)`` or ``lookahead muzero train
    --out``). ``search`` and ``simulations`` override the configuration's, as
    ``lookahead muzero eval --search/--simulations`` do. A missing or damaged
    checkpoint raises ``lookahead.Error`` naming the file."""
    if search is not None and not isinstance(search, str):
        raise TypeError(f"muzero.load: search must be a str, got {type(search).__name__}")
    if simulations is not None and (isinstance(simulations, bool) or not isinstance(simulations, (int, np.integer))):
        raise TypeError(f"muzero.load: simulations must be an int, got {type(simulations).__name__}")
    if simulations is not None and not -2**31 <= int(simulations) < 2**31:
        raise Error(f"muzero.load: simulations = {simulations} is out of range")
    return MuZeroAgent(_lookahead.MuZeroAgent(_path(checkpoint, "checkpoint"), search,
                                              None if simulations is None else int(simulations)))
