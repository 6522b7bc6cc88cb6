"""Model predictive control and trajectory solvers, as ``lookahead mpc``.

``PendulumMpc`` is one receding-horizon controller: at every step it solves
the swing-up problem over ``horizon`` steps (Pendulum-v1's cost, torque in
[-2, 2]) with a trajectory solver chosen by name, warm-started from its
previous plan, and applies the first control.

``solve`` and ``solve_batch`` run the same solvers on a ``ShootingProblem``
of your own: a built-in model (``pendulum_dynamics``, ``cartpole_dynamics``,
``pendulum_cvode_dynamics``, ``linear_dynamics``) or a Python function
(``python_dynamics``, the slow path), with a quadratic cost and a box on the
controls. Solves run in C++ without the GIL, so Python threads run them side
by side, and Ctrl-C stops a long call with KeyboardInterrupt.
"""

from typing import Any, Callable, Dict, List, Optional, Sequence

from . import _lookahead


def _value_path(terminal_value: Any, who: str) -> str:
    """A terminal value file's name for the extension ("" for none); an empty
    name is refused rather than read as none."""
    if terminal_value is None:
        return ""
    path = str(terminal_value)  # a pathlib.Path too
    if path == "":
        raise _lookahead.Error(f"{who}: terminal_value must be a file name or None")
    return path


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
    terminal_value: a value file of ``lookahead value-fit`` whose V becomes
        the terminal cost (``lookahead mpc --terminal-value``); None: none.
    cold_start_iterations: iLQR's iteration cap on the first tick of an
        episode (``--cold-start-iter``); 0: ``iterations`` like every tick.
    switch_restarts: also solve from the cheapest of 2R one-switch bang-bang
        plans every tick (``--switch-restarts``); 0: off.

    A bad name or value raises ``lookahead.Error`` naming it.
    """

    def __init__(self, solver: str = "ilqr", horizon: int = 10,
                 iterations: Optional[int] = None, eps: Optional[float] = None,
                 samples: Optional[int] = None, model: str = "true", plant: str = "gym",
                 seed: int = 0, terminal_value: Optional[str] = None,
                 cold_start_iterations: int = 0, switch_restarts: int = 0) -> None:
        self._c = _lookahead.PendulumMpc(solver, horizon, iterations, eps, samples, model,
                                         plant, seed, _value_path(terminal_value, "PendulumMpc"),
                                         cold_start_iterations, switch_restarts)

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

    def run_batch(self, init: Any, steps: int, episodes: int,
                  threads: int = 1) -> Dict[str, Any]:
        """``episodes`` closed loops side by side, as ``lookahead mpc --batch``.

        Episode 0 starts at ``init``, episode i > 0 where the plant's
        ``reset(seed + i)`` puts it; each has its own controller with this
        one's settings. Returns ``episodes`` (a list of ``run``'s dicts),
        ``total_rewards`` (numpy), ``total_reward_mean``,
        ``problems_per_second`` (control steps of the batch per wall second)
        and ``wall_seconds``. The numbers do not depend on ``threads``.
        """
        return self._c.run_batch(init, steps, episodes, threads)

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


Dynamics = _lookahead.Dynamics


def pendulum_dynamics(**params: float) -> Dynamics:
    """Pendulum-v1's step as a model: x = (theta, theta_dot), u = (torque,).

    params: ``g``, ``m``, ``l``, ``dt``, ``max_speed``, ``max_torque``
    (Gymnasium's defaults 10, 1, 1, 0.05, 8, 2). Analytic Jacobians.
    """
    return _lookahead.builtin_dynamics("pendulum", params)


def pendulum_cvode_dynamics(**params: float) -> Dynamics:
    """Gymnasium's continuous pendulum ODE integrated over ``dt`` by CVODE.

    params: ``g``, ``m``, ``l``, ``dt``. No speed clip; Jacobians from
    CVODES' sensitivities.
    """
    return _lookahead.builtin_dynamics("pendulum-cvode", params)


def cartpole_dynamics(**params: float) -> Dynamics:
    """CartPole's Euler step with a continuous force: x = (x, x_dot, theta,
    theta_dot), u = (force in newtons,), not clipped.

    params: ``gravity``, ``masscart``, ``masspole``, ``length``,
    ``force_mag``, ``tau``. Analytic Jacobians.
    """
    return _lookahead.builtin_dynamics("cartpole", params)


def linear_dynamics(A: Any, B: Any, c: Any = None) -> Dynamics:
    """x+ = A x + B u + c (c defaults to zero)."""
    return _lookahead.linear_dynamics(A, B, c)


def python_dynamics(step: Callable[[Any, Any], Any], nx: int, nu: int,
                    jacobians: Optional[Callable[[Any, Any], Any]] = None,
                    name: str = "python") -> Dynamics:
    """A model computed by Python: ``step(x, u) -> x_next`` on float64 arrays.

    ``jacobians(x, u) -> (Fx, Fu)`` gives dF/dx (nx, nx) and dF/du (nx, nu);
    without it the gradient-based solvers use central differences of
    ``step`` (2 (nx + nu) calls). This is the slow path: every call crosses
    into Python and takes the GIL (docs/python.md gives the measured cost per
    call). An exception raised by ``step`` ends the solve and reaches the
    caller unchanged; a non-finite or wrongly sized result raises
    ``lookahead.Error``. ``Dynamics.python_calls`` counts the calls.
    """
    return _lookahead.python_dynamics(step, nx, nu, jacobians, name)


class ShootingProblem:
    """min sum_k (x_k - goal)' Q (x_k - goal) + u_k' R u_k + (x_N - goal)' Qf (x_N - goal)
    over the N = ``horizon`` controls, x_{k+1} = F(x_k, u_k), u_min <= u <= u_max.

    dynamics: a ``Dynamics`` (``pendulum_dynamics()``, ``python_dynamics(...)``, ...).
    Q (nx, nx), R (nu, nu): symmetric positive semidefinite weights.
    goal: the target state (default zeros). terminal_Q: Qf, or None for no
    terminal cost. u_min, u_max: both or neither. angle_dims: state entries
    that are angles (their difference to the goal is wrapped to [-pi, pi)).
    """

    def __init__(self, dynamics: Dynamics, horizon: int, Q: Any, R: Any, goal: Any = None,
                 terminal_Q: Any = None, u_min: Any = None, u_max: Any = None,
                 angle_dims: Sequence[int] = ()) -> None:
        self._p = _lookahead.quadratic_problem(dynamics, horizon, Q, R, goal, terminal_Q,
                                               u_min, u_max, list(angle_dims))

    @classmethod
    def pendulum_swingup(cls, horizon: int = 10, model: str = "true",
                         terminal_value: Optional[str] = None,
                         seed: int = 0) -> "ShootingProblem":
        """The problem ``lookahead mpc`` solves each tick: Pendulum-v1's cost
        (Q = diag(1, 0.1), R = 0.001, angle wrapped), torque in [-2, 2], the
        model by name (``"true"``, ``"cvode"``, ``"learned-params"``,
        ``"learned-features"``) and an optional terminal value file."""
        problem = cls.__new__(cls)
        problem._p = _lookahead.swingup_problem(
            horizon, model, _value_path(terminal_value, "ShootingProblem.pendulum_swingup"), seed)
        return problem

    @property
    def horizon(self) -> int:
        return self._p.horizon

    @property
    def nx(self) -> int:
        return self._p.nx

    @property
    def nu(self) -> int:
        return self._p.nu

    @property
    def dynamics(self) -> Dynamics:
        return self._p.dynamics

    @property
    def u_min(self) -> Any:
        return self._p.u_min

    @property
    def u_max(self) -> Any:
        return self._p.u_max

    def rollout(self, x0: Any, controls: Any) -> Any:
        """(states (N + 1, nx), total cost) of the controls (N, nu) from x0."""
        return self._p.rollout(x0, controls)


def solver_names() -> List[str]:
    """The solver names ``solve`` accepts (``nlopt:<ALGORITHM>`` stands for
    any NLopt algorithm name after the colon)."""
    return list(_lookahead.solver_names())


def _spec(solver: str, iterations: Optional[int], eps: Optional[float],
          samples: Optional[int], seed: int, threads: int) -> Any:
    return _lookahead.solver_spec(solver, iterations, eps, samples, seed, threads)


def solve(problem: ShootingProblem, x0: Any, solver: str = "ilqr",
          iterations: Optional[int] = None, eps: Optional[float] = None,
          samples: Optional[int] = None, seed: int = 0, threads: int = 1,
          warm_start: Any = None) -> Dict[str, Any]:
    """Optimises the controls of ``problem`` from ``x0`` with a solver by name.

    solver, iterations, eps, samples, seed: as ``PendulumMpc``; threads: the
    sampling planners' threads. warm_start: initial controls (N, nu), else
    zeros clamped into the box.

    Returns ``states`` (N + 1, nx), ``controls`` (N, nu), ``cost``,
    ``iterations``, ``status`` (``"converged"``, ``"max_iterations"``,
    ``"line_search_failed"``, ``"numerical_failure"``), ``converged``,
    ``message``, ``log`` (per iteration: ``cost``, ``step``,
    ``regularization``, ``control_change``, ``seconds``) and, for iLQR,
    ``feedback`` (N, nu, nx): u = u_k + K_k (x - x_k).
    """
    if not isinstance(problem, ShootingProblem):
        raise TypeError("solve: problem must be a lookahead.mpc.ShootingProblem")
    return _lookahead.solve(problem._p, x0,
                            _spec(solver, iterations, eps, samples, seed, threads), warm_start)


def solve_batch(problem: ShootingProblem, starts: Any, solver: str = "ilqr",
                iterations: Optional[int] = None, eps: Optional[float] = None,
                samples: Optional[int] = None, seed: int = 0,
                threads: int = 1) -> Dict[str, Any]:
    """One solve of ``problem`` from each row of ``starts`` (B, nx), on
    ``threads`` threads (mpc.pytorch's N_BATCH), without the GIL.

    Each start gets a fresh solver with the same settings (and seed), so
    the results equal solving them one by one, whatever ``threads``.
    Returns ``states`` (B, N + 1, nx), ``controls`` (B, N, nu), ``cost``,
    ``iterations``, ``converged`` (B,), ``status`` (a list), ``wall_seconds``
    and ``problems_per_second``.
    """
    if not isinstance(problem, ShootingProblem):
        raise TypeError("solve_batch: problem must be a lookahead.mpc.ShootingProblem")
    return _lookahead.solve_batch(problem._p, starts,
                                  _spec(solver, iterations, eps, samples, seed, 1), threads)
