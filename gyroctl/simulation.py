"""Simulation of the closed loops: one result type, two paths held to each other.

:func:`simulate` runs the loop of :func:`gyroctl.systems.closed_loop` with a fixed
step (RK4 by default, or explicit Euler) and the disturbance held per sample, on

* the fast compiled engine (``engine="fast"``, the default; :mod:`gyroctl.engine`), or
* python-control (``engine="python-control"``): the very ``control.interconnect``
  closed loop, its right-hand side ``sys.dynamics`` stepped by the same fixed-step
  method with the same held disturbance.

Both return a :class:`ClosedLoopResponse`, a :class:`control.TimeResponseData`
carrying every named signal and the metrics of :mod:`gyroctl.metrics`.

Why fixed steps: the paper's switching law ``rho S / |S|`` is discontinuous.
python-control's variable-step path (``solve_ivp``) stalls or fails on it (LSODA and
BDF shrink the step without end; RK45 chatters at tiny steps), and interpolates the
inputs linearly between the given time points, so a held disturbance is not held.
The default step, 1e-3 (1 us of the paper's device), resolves the fastest closed-loop
pole (the surface pole near -55, about 18 steps per time constant) and the
disturbance sample time; the smooth laws give the same metrics to three digits at
1e-4. The chattering of the hard switching law grows as the step shrinks, so every
report states the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from gyroctl.engine import METHODS, EngineRun, run_loop
from gyroctl.errors import NegativeResult, ParameterError
from gyroctl.laws.design import KINDS, Controller, ControllerDesign, global_offset
from gyroctl.metrics import compute_metrics
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.plant import STATE_NAMES
from gyroctl.sources import Disturbance, Reference
from gyroctl.systems import REFERENCE_OUTPUTS, closed_loop

__all__ = [
    "ENGINES",
    "ClosedLoopResponse",
    "SimulationDiverged",
    "SimulationSettings",
    "run_metrics",
    "simulate",
]

ENGINES = ("fast", "python-control")
MAX_SINGLE_RUN_BYTES = 8 * 2**30
"""Memory a single simulation may use for its full-resolution response [bytes]."""


class SimulationDiverged(NegativeResult):
    """A simulation whose state became non-finite or left its bound (exit code 1)."""


@dataclass(frozen=True)
class SimulationSettings:
    """Fixed-step simulation settings.

    Parameters
    ----------
    t_final : float
        Horizon [-]; default 20 (20 ms of the paper's device; the paper gives none).
    step : float
        Fixed step ``h`` [-]; default 1e-3 (see the module docstring).
    method : {"rk4", "euler"}
        Classical fourth-order Runge-Kutta (default) or explicit Euler.
    engine : {"fast", "python-control"}
        Compiled engine (default) or python-control's interconnection.
    state_bound : float
        A run stops, marked as diverged, when a plant state leaves
        ``[-state_bound, state_bound]`` [-]; default 1e3, about 70 times the largest
        velocity of a normal run on the paper's reference (14).
    transient : float
        Start of the steady-state window of the metrics [-]; default 1.

    Raises
    ------
    ParameterError
        For a value out of range, or a horizon that is not a whole number of steps.
    """

    t_final: float = 20.0
    step: float = 1e-3
    method: str = "rk4"
    engine: str = "fast"
    state_bound: float = 1e3
    transient: float = 1.0

    def __post_init__(self):
        for name in ("t_final", "step", "state_bound"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not math.isfinite(value) or not value > 0:
                raise ParameterError(name, value, "be a finite number > 0")
            object.__setattr__(self, name, float(value))
        if isinstance(self.transient, bool) or not (
                isinstance(self.transient, int | float) and math.isfinite(self.transient)
                and self.transient >= 0):
            raise ParameterError("transient", self.transient, "be a finite number >= 0")
        if self.method not in METHODS:
            raise ParameterError("method", self.method, 'be "rk4" or "euler"')
        if self.engine not in ENGINES:
            raise ParameterError("engine", self.engine, 'be "fast" or "python-control"')
        ratio = self.t_final / self.step
        # A horizon within 1e-9 of a whole number of steps is that number (rounding).
        if abs(ratio - round(ratio)) > 1e-9 * max(ratio, 1.0) or round(ratio) < 1:
            raise ParameterError("t_final", self.t_final,
                                 f"be a whole number of steps (step = {self.step!r})")

    @property
    def n_steps(self) -> int:
        """Number of steps, ``t_final / step``."""
        return round(self.t_final / self.step)

    def steps_per_sample(self, sample_time: float) -> int:
        """Steps per disturbance sample; the sample time must be a multiple of the step.

        Parameters
        ----------
        sample_time : float
            Disturbance sample time [-].

        Returns
        -------
        int
        """
        ratio = sample_time / self.step
        if abs(ratio - round(ratio)) > 1e-9 * max(ratio, 1.0) or round(ratio) < 1:
            raise ParameterError("disturbance.sample_time", sample_time,
                                 f"be a whole multiple of the step ({self.step!r})")
        return round(ratio)


class ClosedLoopResponse(control.TimeResponseData):
    """The response of a closed loop: every named signal, metrics, divergence.

    A :class:`control.TimeResponseData` whose outputs are all the loop's signals
    (``q[i], dq[i], qd[i], dqd[i], ddqd[i], u[i]``, the controller's outputs,
    ``d[i]``, the error ``e[i] = q[i] - qd[i]`` and the true ``gamma[i] = Gamma_i(X)``),
    whose states are the plant's then the controller's, and whose inputs are the
    held disturbance ``d[0], d[1]``. It works with :func:`control.time_response_plot`.

    Attributes
    ----------
    metrics : dict
        See :mod:`gyroctl.metrics`.
    diverged : bool
        Whether the run stopped early; :attr:`message` says where and why.
    settings : SimulationSettings
        How it was computed (engine, method, step).
    controller_name : str
        The controller's name.
    """

    def signal(self, name: str) -> np.ndarray:
        """The trace of the output signal ``name`` (e.g. ``"s[0]"``).

        Parameters
        ----------
        name : str
            An output label.

        Returns
        -------
        numpy.ndarray
        """
        try:
            index = self.output_labels.index(name)
        except ValueError:
            raise KeyError(f"no signal {name!r}; signals: {', '.join(self.output_labels)}") \
                from None
        return self.y[index]

    def select(self, names) -> control.TimeResponseData:
        """A plain :class:`control.TimeResponseData` with only some output signals.

        Parameters
        ----------
        names : sequence of str
            Output labels, e.g. ``["q[0]", "qd[0]"]``.

        Returns
        -------
        control.TimeResponseData
            For :func:`control.time_response_plot` of just those signals.
        """
        names = list(names)
        rows = [self.signal(n) for n in names]
        return control.TimeResponseData(
            self.time, np.vstack(rows), output_labels=names, issiso=False,
            title=self.title, sysname=self.sysname, plot_inputs=False,
        )

    def check(self) -> ClosedLoopResponse:
        """Raise :class:`SimulationDiverged` if the run diverged; else return self."""
        if self.diverged:
            raise SimulationDiverged(f"{self.controller_name}: {self.message}")
        return self


def _resolve_controller(controller, x0, reference) -> Controller:
    if controller is None:
        controller = ControllerDesign()
    if isinstance(controller, str):
        if controller not in KINDS:
            raise ParameterError("controller", controller, "be one of " + ", ".join(KINDS))
        controller = ControllerDesign(kind=controller)
    if isinstance(controller, ControllerDesign):
        return controller.controller(global_offset(controller, x0, reference.evaluate(0.0)))
    if isinstance(controller, Controller):
        return controller
    raise ParameterError("controller", controller,
                         "be a kind, a ControllerDesign or a Controller")


def _true_gamma(plant: DimensionlessParameters, states: np.ndarray) -> np.ndarray:
    q, dq = states[0:2], states[2:4]
    return -(plant.damping_coriolis() @ dq) - plant.stiffness @ q


def _python_control_run(controller, plant, x0, reference, samples, sps, settings):
    """Step the python-control interconnection's right-hand side with a fixed step."""
    sys = closed_loop(controller, plant, reference, x0=x0)
    n, h = settings.n_steps, settings.step
    nc = controller.n_states
    x = np.concatenate([np.asarray(x0, float), controller.initial_state])
    states = np.empty((n + 1, x.size))
    outs = np.empty((n + 1, sys.noutputs))
    states[0] = x
    wz = plant.omega_z
    done, bad = n, -1
    rk4 = settings.method == "rk4"
    for k in range(n):
        t = k * h
        d = samples[k // sps]
        u = np.array([d[0], d[1], wz])
        outs[k] = sys.output(t, x, u)
        k1 = sys.dynamics(t, x, u)
        if rk4:
            k2 = sys.dynamics(t + h / 2, x + h / 2 * k1, u)
            k3 = sys.dynamics(t + h / 2, x + h / 2 * k2, u)
            k4 = sys.dynamics(t + h, x + h * k3, u)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        else:
            x = x + h * k1
        states[k + 1] = x
        over = np.flatnonzero(~(np.abs(x[:4]) <= settings.state_bound))
        nonfinite = np.flatnonzero(~np.isfinite(x[4:]))
        if over.size or nonfinite.size:
            bad = int(over[0]) if over.size else 4 + int(nonfinite[0])
            done = k + 1
            break
    t_last = done * h
    d = samples[min(done // sps, samples.shape[0] - 1)]
    if bad < 0:
        outs[done] = sys.output(t_last, states[done], [d[0], d[1], wz])
    else:
        outs[done] = np.nan
    outs = outs[: done + 1].T
    labels = list(sys.output_labels)
    u_rows = [labels.index("u[0]"), labels.index("u[1]")]
    o_rows = [labels.index(name) for name in controller.output_names]
    divergence = None
    if bad >= 0:
        names = (*STATE_NAMES, *controller.state_names)
        value = states[done, bad]
        limit = f"the bound |x| <= {settings.state_bound:g}" if bad < 4 else "finite values"
        divergence = f"diverged at t = {t_last:.6g}: {names[bad]} = {value:.6g} left {limit}"
    steps = np.arange(done + 1)
    return EngineRun(
        t=steps * h,
        plant_states=states[: done + 1, :4].T.copy(),
        control=outs[u_rows],
        outputs=outs[o_rows] if o_rows else np.zeros((0, done + 1)),
        controller_times=steps * h,
        controller_states=states[: done + 1, 4:4 + nc].T.copy(),
        disturbance=samples[np.minimum(steps // sps, samples.shape[0] - 1)].T.copy(),
        diverged=bad >= 0,
        divergence=divergence,
    )


def simulate(
    controller: Controller | ControllerDesign | str | None = None,
    *,
    plant: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    reference: Reference | None = None,
    disturbance: Disturbance | None = None,
    x0=(0.0, 0.0, 0.0, 0.0),
    settings: SimulationSettings | None = None,
    run: int = 0,
    surface_tolerance: float = 1.0,
    **setting_changes,
) -> ClosedLoopResponse:
    """Simulate a closed loop with a fixed step; return every signal and the metrics.

    Parameters
    ----------
    controller : Controller, ControllerDesign or str, optional
        The controller: a kind (``"bpidgsmc"``, ``"nbpidgsmc"``, ``"nbpidgsmfc"``)
        with the paper's gains, a :class:`ControllerDesign`, or any
        :class:`Controller` (a user's law). Default: the paper's NBPIDGSMFC. A design's
        global offset is computed from ``x0`` so that ``S(0) = 0``.
    plant : PhysicalParameters or DimensionlessParameters
        The true plant (the design keeps its own nominal ``model``).
    reference : Reference, optional
        Default: the paper's ``sin(6.17 t)``, ``sin(5.11 t)``.
    disturbance : Disturbance, optional
        Default: the paper's ``10 randn`` per axis, held for 1e-3, seed 0.
    x0 : sequence of 4 floats
        Initial plant state [-]; default zero (the paper's).
    settings : SimulationSettings, optional
        Horizon, step, method, engine, bound, transient.
    run : int
        Run index: selects the random disturbance stream, as in a batch.
    surface_tolerance : float
        Band for the reaching time [surface units] (see :func:`compute_metrics`).
    **setting_changes
        Fields of :class:`SimulationSettings` to change (``t_final=5``, ...).

    Returns
    -------
    ClosedLoopResponse
        With ``diverged`` set (and the computed part kept) if the run left its bound.
    """
    settings = (settings or SimulationSettings())
    if setting_changes:
        import dataclasses

        settings = dataclasses.replace(settings, **setting_changes)
    reference = reference or Reference()
    disturbance = disturbance or Disturbance()
    true_plant = as_dimensionless(plant)
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (4,) or not np.all(np.isfinite(x0)):
        raise ParameterError("x0", x0.tolist(), "be four finite numbers [q0, q1, dq0, dq1]")
    ctrl = _resolve_controller(controller, x0, reference)
    # Every step of a single run is kept (plant, control, outputs, controller states),
    # about three times over once the response is built: refuse what would not fit.
    row = 8 * (4 + 2 + ctrl.n_outputs + ctrl.n_states + 16)
    need = 3 * row * (settings.n_steps + 1)
    if need > MAX_SINGLE_RUN_BYTES:
        raise ParameterError(
            "t_final", settings.t_final,
            f"give at most {MAX_SINGLE_RUN_BYTES // (3 * row):,} steps for one run of "
            f"{ctrl.name} (it would need {need / 2**30:.1f} GiB; use a larger step or "
            "simulate_batch, which keeps decimated trajectories)")
    sps = settings.steps_per_sample(disturbance.sample_time)
    n_samples = -(-settings.n_steps // sps) + 1
    samples = disturbance.samples(n_samples, run)
    if settings.engine == "fast":
        raw = run_loop(
            ctrl, true_plant.as_array(), x0, reference.as_array(), samples,
            steps_per_sample=sps, step=settings.step, n_steps=settings.n_steps,
            method=settings.method, bound=settings.state_bound,
        )
    else:
        raw = _python_control_run(ctrl, true_plant, x0, reference, samples, sps, settings)
    return _response(raw, ctrl, true_plant, reference, settings, surface_tolerance)


def run_metrics(raw: EngineRun, ctrl: Controller, plant: DimensionlessParameters,
                reference: Reference, settings: SimulationSettings,
                surface_tolerance: float = 1.0) -> dict:
    """The metrics of one raw run (see :mod:`gyroctl.metrics`).

    Parameters
    ----------
    raw : EngineRun
        The arrays of a run, from either path.
    ctrl : Controller
        The controller that ran (its output names locate ``s`` and ``gamma_hat``).
    plant : DimensionlessParameters
        The true plant, for ``Gamma(X)``.
    reference : Reference
        The reference.
    settings : SimulationSettings
        Gives the transient.
    surface_tolerance : float
        Band for the reaching time [surface units].

    Returns
    -------
    dict
    """
    t = raw.t
    ref = reference.evaluate(t)
    error = raw.plant_states[0:2] - ref[0:2]
    names = list(ctrl.output_names)

    def rows(prefix):
        wanted = [f"{prefix}[0]", f"{prefix}[1]"]
        if all(w in names for w in wanted):
            return raw.outputs[[names.index(w) for w in wanted]]
        return None

    design = ctrl.design
    has_rbf = rows("gamma_hat") is not None and (design is None or design.has_rbf)
    theta = raw.controller_states[-6:] if design is not None and design.has_fuzzy else None
    return compute_metrics(
        t, error, raw.control,
        surface=rows("s"),
        gamma=_true_gamma(plant, raw.plant_states) if has_rbf else None,
        gamma_hat=rows("gamma_hat") if has_rbf else None,
        theta_times=raw.controller_times if theta is not None else None,
        theta=theta,
        transient=settings.transient,
        surface_tolerance=surface_tolerance,
    )


def _response(raw: EngineRun, ctrl: Controller, plant, reference, settings,
              surface_tolerance) -> ClosedLoopResponse:
    t = raw.t
    ref = reference.evaluate(t)
    q = raw.plant_states
    error = q[0:2] - ref[0:2]
    gamma = _true_gamma(plant, q)
    names = list(ctrl.output_names)
    metrics = run_metrics(raw, ctrl, plant, reference, settings, surface_tolerance)
    labels = [*STATE_NAMES, *REFERENCE_OUTPUTS, "u[0]", "u[1]", *names,
              "d[0]", "d[1]", "e[0]", "e[1]", "gamma[0]", "gamma[1]"]
    y = np.vstack([q, ref, raw.control, raw.outputs, raw.disturbance, error, gamma])
    same_grid = raw.controller_times.size == t.size
    states = np.vstack([q, raw.controller_states]) if same_grid else q
    state_labels = [*STATE_NAMES, *ctrl.state_names] if same_grid else list(STATE_NAMES)
    resp = ClosedLoopResponse(
        t, y, states, raw.disturbance,
        output_labels=labels, state_labels=state_labels, input_labels=["d[0]", "d[1]"],
        title=f"{ctrl.name} closed loop ({settings.engine}, {settings.method}, "
              f"h = {settings.step:g})",
        sysname=ctrl.name,
        success=not raw.diverged,
        message=raw.divergence or "completed",
        plot_inputs=False,
    )
    resp.metrics = metrics
    resp.diverged = raw.diverged
    resp.settings = settings
    resp.controller_name = ctrl.name
    resp.controller_times = raw.controller_times
    resp.controller_states = raw.controller_states
    return resp
