"""lookahead: planning with models, from Python.

The worlds: ``lookahead.make(id)`` builds Pendulum-v1, CartPole-v1/v0,
FrozenLake-v1 and FrozenLake8x8-v1 with Gymnasium's interface (``reset``,
``step``, spaces, ``spec``, ``render``), computed by lookahead's C++ worlds.
MPC: ``lookahead.mpc.PendulumMpc`` is the pendulum swing-up controller of
``lookahead mpc``. Dyna: ``lookahead.dyna.train`` trains the agents of
``lookahead dyna`` on FrozenLake with the exact oracle. Solvers:
``lookahead.mpc.solve`` and ``solve_batch`` run the trajectory solvers on a
problem of your own, with built-in or Python dynamics. Search:
``lookahead.search.search(env)`` searches from a world's state by UCT, pUCT,
Gumbel or naive depth search over the true simulator, as ``lookahead
search``. MuZero: ``lookahead.muzero.train(config)`` and
``lookahead.muzero.load(run)`` are ``lookahead muzero train|eval``. The lab: ``lookahead.experiment(name)`` runs one of its experiments and
``lookahead.report(out=...)`` writes its report. See docs/python.md.

Errors: every misuse raises ``lookahead.Error``, a subclass of ``ValueError``,
with the C++ library's one-line message; a value of the wrong type (a str
where a number belongs) raises ``TypeError``.
"""

from ._lookahead import Error
from . import spaces
from .envs import CartPoleEnv, Env, FrozenLakeEnv, PendulumEnv
from .registration import EnvSpec, generate_random_map, make, registry, spec
from . import gym
from . import mpc
from . import dyna
from . import search
from . import muzero
from . import lab
from .lab import experiment, experiment_names, experiment_spec, report

__version__ = "0.1.0"

__all__ = [
    "Error",
    "Env",
    "EnvSpec",
    "PendulumEnv",
    "CartPoleEnv",
    "FrozenLakeEnv",
    "make",
    "spec",
    "registry",
    "generate_random_map",
    "spaces",
    "gym",
    "mpc",
    "dyna",
    "search",
    "muzero",
    "lab",
    "experiment",
    "experiment_names",
    "experiment_spec",
    "report",
]
