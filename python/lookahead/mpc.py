"""Model predictive control of the pendulum swing-up, as ``lookahead mpc``.

``PendulumMpc`` is one receding-horizon controller: at every step it solves
the swing-up problem over ``horizon`` steps (Pendulum-v1's cost, torque in
[-2, 2]) with a trajectory solver chosen by name, warm-started from its
previous plan, and applies the first control. The solve runs in C++ without
the GIL, so Python threads can run controllers side by side.
"""

from typing import Any, Dict, Optional

from . import _lookahead


class PendulumMpc:
    """A pendulum swing-up controller.

    solver: ``"ilqr"`` (box-constrained iLQR), ``"ceres"``, ``"ceres-ms"``,
        ``"cem"``, ``"mppi"``, ``"random"`` or ``"nlopt:<ALGORITHM>"``.
    horizon: planning horizon T in steps.
    iterations: per-step budget (iLQR iterations — mpc.pytorch's LQR_ITER —,
        CEM/MPPI iterations, NLopt evaluations); None: the solver's default.
    eps: iLQR's convergence threshold on the control change; None: default.
    samples: CEM / MPPI / random shooting samples; None: default.
    model: the model inside the controller: ``"true"`` (Pendulum-v1's step),
        ``"cvode"``, ``"learned-params"`` or ``"learned-features"`` (fitted to
        random-torque data of the plant when the controller is made).
    plant: what ``run`` acts on: ``"gym"`` (Pendulum-v1) or ``"cvode"``.
    seed: seed of the sampling planners and of the learned models' data.

    A bad name or value raises ``lookahead.Error`` naming it.
    """

    def __init__(self, solver: str = "ilqr", horizon: int = 10,
                 iterations: Optional[int] = None, eps: Optional[float] = None,
                 samples: Optional[int] = None, model: str = "true", plant: str = "gym",
                 seed: int = 0) -> None:
        self._c = _lookahead.PendulumMpc(solver, horizon, iterations, eps, samples, model,
                                         plant, seed)

    def act(self, state: Any) -> float:
        """The torque for ``state`` = (theta, theta_dot); plans from the last plan."""
        return self._c.act(state)

    def run(self, init: Any, steps: int) -> Dict[str, Any]:
        """A closed-loop episode of ``steps`` steps on the plant from ``init``.

        Returns numpy arrays ``states`` (steps + 1, 2), ``actions``,
        ``rewards``, ``solve_seconds`` and ``iterations`` (steps,), and
        ``total_reward``, ``unconverged``, ``solver_failures``. The controller
        starts cold (its plan is forgotten first).
        """
        return self._c.run(init, steps)

    def reset(self) -> None:
        """Forgets the plan: the next ``act`` starts cold."""
        self._c.reset()

    @property
    def solver_name(self) -> str:
        return self._c.solver_name

    @property
    def horizon(self) -> int:
        return self._c.horizon

    @property
    def learned_model(self) -> Dict[str, float]:
        """For a learned model: samples, held-out errors (and g, l); else empty."""
        return self._c.learned_model
