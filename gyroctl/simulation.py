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

import dataclasses
import warnings

import control
import numpy as np

from gyroctl.engine import EngineRun, run_loop
from gyroctl.engine import _quantise as _engine_quantise
from gyroctl.errors import NegativeResult, ParameterError
from gyroctl.laws.design import Controller, ControllerDesign, as_design
from gyroctl.laws.reference import rate_at, rate_profile_grid
from gyroctl.metrics import METRIC_KEYS, compute_metrics
from gyroctl.noise import NoiseModel
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.plant import STATE_NAMES
from gyroctl.readout import Readout, rate_readout
from gyroctl.sampling import Sampling, observer_design
from gyroctl.sources import Disturbance, RateProfile, Reference
from gyroctl.spec import SPEC, record
from gyroctl.systems import (
    LOOP_SIGNALS,
    REFERENCE_OUTPUTS,
    SystemController,
    as_blocks,
    as_system_controller,
    closed_loop,
    initial_state,
)

__all__ = [
    "ENGINES",
    "ClosedLoopResponse",
    "SimulationDiverged",
    "SimulationSettings",
    "python_control_run",
    "python_control_sampled_run",
    "run_engine",
    "run_metrics",
    "simulate",
]

ENGINES = SPEC.table("simulation").param("engine").allowed
"""The simulation engines (from the spec)."""
MAX_SINGLE_RUN_BYTES = 8 * 2**30
"""Memory a single simulation may use for its full-resolution response [bytes]."""


class SimulationDiverged(NegativeResult):
    """A simulation whose state became non-finite or left its bound (exit code 1)."""


@record(SPEC, "simulation")
class SimulationSettings:
    """Fixed-step simulation settings (the ``[simulation]`` table).

    The default step, 1e-3 (1 us of the paper's device), is discussed in the module
    docstring; the default ``state_bound``, 1e3, is about 70 times the largest velocity
    of a normal run on the paper's reference (14); the default ``transient``, 1 time
    unit, is about 55 time constants of the fast surface pole (-54.9 for the paper's
    gains).

    {parameters}

    Raises
    ------
    ParameterError
        For a value out of range, or a horizon that is not a whole number of steps.
    """

    def _check(self):
        ratio = self.t_final / self.step
        # A horizon within 1e-9 of a whole number of steps is that number (rounding).
        if abs(ratio - round(ratio)) > 1e-9 * max(ratio, 1.0) or round(ratio) < 1:
            raise ParameterError("t_final", self.t_final,
                                 f"be a whole number of steps (step = {self.step!r})")
        if "output_step" in self.given():
            ratio = self.output_step / self.step
            if abs(ratio - round(ratio)) > 1e-9 * max(ratio, 1.0) or round(ratio) < 1:
                raise ParameterError("output_step", self.output_step,
                                     f"be a whole multiple of the step ({self.step!r})")

    @property
    def n_steps(self) -> int:
        """Number of steps, ``t_final / step``."""
        return round(self.t_final / self.step)

    @property
    def output_every(self) -> int:
        """Steps between kept points: ``output_step / step`` (1 when not given)."""
        if "output_step" not in self.given():
            return 1
        return round(self.output_step / self.step)

    def steps_per_sample(self, disturbance: Disturbance) -> int:
        """Steps per disturbance sample; the sample time must be a multiple of the step.

        A kind that does not use ``sample_time`` (``none``, ``constant``) is the same at
        any hold: one sample per step.

        Parameters
        ----------
        disturbance : Disturbance
            The disturbance.

        Returns
        -------
        int
        """
        if not disturbance.held:
            return 1
        sample_time = disturbance.sample_time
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


def resolve_controller(controller, *, plant, reference, x0):
    """The controller to run for a kind, a design, a controller or a python-control system.

    Parameters
    ----------
    controller : str, ControllerDesign, Controller or None
        ``None`` is the paper's NBPIDGSMFC; a kind takes its defaults.
    plant : DimensionlessParameters
        The true plant (the nominal model of a design whose ``model`` is ``None``).
    reference : Reference
        The reference (the paper's global term uses its value at ``t = 0``).
    x0 : sequence of 4 floats
        Initial plant state [-].

    Returns
    -------
    Controller or gyroctl.systems.SystemController
    """
    if controller is None:
        controller = ControllerDesign()
    if isinstance(controller, control.InputOutputSystem):
        return as_system_controller(controller)
    controller = as_design(controller)
    if isinstance(controller, ControllerDesign):
        return controller.controller(x0, reference, plant=plant)
    if isinstance(controller, Controller):
        return controller
    raise ParameterError("controller", controller,
                         "be a kind, a ControllerDesign or a Controller")


def warn_no_steady_state(settings: SimulationSettings) -> None:
    """Warn (``UserWarning``) when ``t_final <= transient``: no steady-state metrics.

    Parameters
    ----------
    settings : SimulationSettings
        The horizon and the transient.
    """
    if settings.t_final <= settings.transient:
        warnings.warn(
            f"t_final = {settings.t_final:g} <= transient = {settings.transient:g}: the "
            "steady-state metrics (rms_error, max_error, chattering_index, "
            "dynamics_estimate_rms_error) are null", UserWarning, stacklevel=3)


def _true_gamma(plant: DimensionlessParameters, states: np.ndarray,
                t: np.ndarray | None = None, rate_vec: np.ndarray | None = None) -> np.ndarray:
    """``Gamma(X) = -(D + 2 Omega(t)) q' - K q`` along a run (Omega of the true rate)."""
    q, dq = states[0:2], states[2:4]
    if rate_vec is None:
        return -(plant.damping_coriolis() @ dq) - plant.stiffness @ q
    wz = np.empty(t.size)
    rate_profile_grid(np.ascontiguousarray(t, dtype=float), rate_vec, wz)
    coriolis = 2.0 * wz * np.array([-dq[1], dq[0]])
    return -(plant.damping @ dq) - coriolis - plant.stiffness @ q


def python_control_run(controller, plant, x0, reference, samples, sps, settings,
                       blocks=(), rate=None, applied=False, drift=None):
    """Step the python-control interconnection's right-hand side with a fixed step.

    Parameters
    ----------
    controller : Controller or gyroctl.systems.SystemController
        The controller (resolved by :func:`resolve_controller`).
    plant : DimensionlessParameters
        The true plant.
    x0 : numpy.ndarray
        Initial plant state [-].
    reference : Reference
        The reference.
    samples : numpy.ndarray
        ``(n, 2)`` disturbance samples, each held for ``sps`` steps.
    sps : int
        Steps per disturbance sample.
    settings : SimulationSettings
        Horizon, step, method and bound.
    blocks : sequence of python-control systems, optional
        Extra blocks of the loop (:func:`gyroctl.systems.closed_loop`); their states
        start at zero and their outputs are kept as ``signals``.
    rate : numpy.ndarray, optional
        The rate vector (:meth:`gyroctl.sources.RateProfile.as_array`), evaluated at
        every stage; default the plant's constant ``omega_z``.
    applied : bool, optional
        Also compute the control each step applies (``applied_control``: the
        outputs at every stage, which costs three more output evaluations a step).
    drift : numpy.ndarray, optional
        Per step, a drift added to the rate the plant sees (the flicker of
        :mod:`gyroctl.noise`).

    Returns
    -------
    gyroctl.engine.EngineRun
        The same record as the fast engine's.

    Raises
    ------
    ParameterError
        For a block input that no system of the loop provides (only ``d`` and
        ``omega_z`` are fed).
    """
    sys = closed_loop(controller, plant, reference, x0=x0, blocks=blocks)
    if sys.ninputs > 3:
        raise ParameterError("block input", sys.input_labels[3], "be provided by the loop "
                             "(simulate feeds d[0], d[1] and omega_z only; give the block "
                             "its own source, or build the loop with closed_loop)")
    n, h = settings.n_steps, settings.step
    nc = controller.n_states
    x = initial_state(sys)
    states = np.empty((n + 1, x.size))
    outs = np.empty((n + 1, sys.noutputs))
    states[0] = x
    rate = RateProfile().as_array(plant.omega_z) if rate is None else rate
    labels = list(sys.output_labels)
    u_rows = [labels.index("u[0]"), labels.index("u[1]")]
    u_applied = np.full((n + 1, 2), np.nan) if applied else None
    x_applied = np.full((n + 1, 4), np.nan) if applied else None
    done, bad = n, -1
    rk4 = settings.method == "rk4"
    for k in range(n):
        t = k * h
        d = samples[k // sps]
        b = 0.0 if drift is None else drift[k]
        u = np.array([d[0], d[1], rate_at(t, rate) + b])
        outs[k] = sys.output(t, x, u)
        k1 = sys.dynamics(t, x, u)
        if rk4:
            u[2] = rate_at(t + h / 2, rate) + b
            x2 = x + h / 2 * k1
            k2 = sys.dynamics(t + h / 2, x2, u)
            x3 = x + h / 2 * k2
            k3 = sys.dynamics(t + h / 2, x3, u)
            if applied:
                mid = (sys.output(t + h / 2, x2, u)[u_rows]
                       + sys.output(t + h / 2, x3, u)[u_rows])
                x_applied[k] = (x[:4] + 2 * x2[:4] + 2 * x3[:4] + (x + h * k3)[:4]) / 6
            u[2] = rate_at(t + h, rate) + b
            x4 = x + h * k3
            k4 = sys.dynamics(t + h, x4, u)
            if applied:
                u_applied[k] = (outs[k, u_rows] + 2 * mid
                                + sys.output(t + h, x4, u)[u_rows]) / 6
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        else:
            if applied:
                u_applied[k] = outs[k, u_rows]
                x_applied[k] = x[:4]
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
        b = 0.0 if drift is None else drift[min(done, drift.size - 1)]
        outs[done] = sys.output(t_last, states[done], [d[0], d[1], rate_at(t_last, rate) + b])
    else:
        outs[done] = np.nan
    outs = outs[: done + 1].T
    o_rows = [labels.index(name) for name in controller.output_names]
    divergence = None
    if bad >= 0:
        names = (*STATE_NAMES, *controller.state_names)
        value = states[done, bad]
        limit = f"the bound |x| <= {settings.state_bound:g}" if bad < 4 else "finite values"
        divergence = f"diverged at t = {t_last:.6g}: {names[bad]} = {value:.6g} left {limit}"
    steps = np.arange(done + 1)
    n_known = 4 + 6 + 2 + len(controller.output_names)  # q, dq, the reference, u, law's
    extra = {label: outs[row] for row, label in enumerate(labels) if row >= n_known}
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
        signals=extra or None,
        applied_control=u_applied[: done + 1].T.copy() if applied else None,
        applied_state=x_applied[: done + 1].T.copy() if applied else None,
    )


def python_control_sampled_run(controller, plant, x0, reference, samples, sps, settings,
                               every, delay=0, quantisation=(0.0, 1.0, 0.0, 1.0), rate=None,
                               drift=None, observer=None, rule="euler"):
    """A sampled-data loop on python-control's systems: the plant's ``NonlinearIOSystem``
    stepped by RK4 at the simulation step with ``u`` held, the controller's updated
    every ``every`` steps (forward Euler at the sample time), python-control's pattern
    for sampled-data loops.

    Parameters
    ----------
    controller : Controller or gyroctl.systems.SystemController
        The controller (its system: :func:`gyroctl.systems.controller_nlsys` or the
        user's).
    plant : DimensionlessParameters
        The true plant.
    x0 : numpy.ndarray
        Initial plant state [-].
    reference : Reference
        The reference.
    samples : numpy.ndarray
        Disturbance samples, each held for ``sps`` steps.
    sps : int
        Steps per disturbance sample.
    settings : SimulationSettings
        Horizon, step, method (RK4 or Euler for the plant) and bound.
    every : int
        Steps per controller sample.
    delay : int, optional
        Samples of computation delay (0 or 1).
    quantisation : sequence of 4 floats, optional
        ``[adc_bits, adc_full_scale, dac_bits, dac_full_scale]``.
    rate : numpy.ndarray, optional
        The rate vector; default the plant's constant ``omega_z``.
    drift : numpy.ndarray, optional
        Per step, a drift added to the rate the plant sees.
    observer : gyroctl.sampling.Observer, optional
        With positions only, the observer of the velocities.
    rule : {"euler", "zoh"}, optional
        The controller's state: forward Euler at the sample time, or its equations
        integrated by the step's method on its held inputs.

    Returns
    -------
    gyroctl.engine.EngineRun
    """
    from gyroctl.plant import gyroscope_nlsys
    from gyroctl.systems import controller_nlsys

    def _quantise(v, bits, full_scale):  # the engine's converter, called from Python
        return _engine_quantise(float(v), float(bits), float(full_scale))

    plant_sys = gyroscope_nlsys(plant, name="gyroscope")
    if isinstance(controller, SystemController):
        ctrl_sys = controller.system
    else:
        ctrl_sys = controller_nlsys(controller, name="controller")
    labels = list(ctrl_sys.output_labels)
    u_rows = [labels.index("u[0]"), labels.index("u[1]")]
    o_rows = [labels.index(name) for name in controller.output_names]
    inputs = list(ctrl_sys.input_labels)
    rate = RateProfile().as_array(plant.omega_z) if rate is None else rate
    n, h = settings.n_steps, settings.step
    ts = every * h
    adc_bits, adc_fs, dac_bits, dac_fs = quantisation
    x = np.asarray(x0, dtype=float).copy()
    xc = controller.initial_state.copy()
    nc = xc.size
    states = np.empty((n + 1, 4))
    cstates = np.empty((n + 1, nc))
    u_log = np.empty((n + 1, 2))
    o_log = np.empty((n + 1, len(o_rows)))
    u_applied = np.full((n + 1, 2), np.nan)
    x_applied = np.full((n + 1, 4), np.nan)
    u_hold, u_pending, o_hold = np.zeros(2), np.zeros(2), np.zeros(len(o_rows))
    rk4 = settings.method == "rk4"
    done, bad = n, -1

    mode = 0 if observer is None else observer.mode
    x_bar = np.r_[np.asarray(x0, float)[0:2], 0.0, 0.0]  # the observer's prediction
    y_prev, v_hat = np.asarray(x0, float)[0:2].copy(), np.zeros(2)
    x_hat = np.zeros(4)

    def measure(x):
        nonlocal v_hat, y_prev, x_hat
        y = x.copy()
        y[0:2] = [_quantise(v, adc_bits, adc_fs) for v in y[0:2]]
        if mode == 1:
            x_hat = x_bar + observer.gain @ (y[0:2] - x_bar[0:2])
            y[2:4] = x_hat[2:4]
        elif mode == 2:
            v_hat = v_hat + observer.alpha * ((y[0:2] - y_prev) / ts - v_hat)
            y_prev = y[0:2].copy()
            y[2:4] = v_hat
        return y

    held = {}

    def sample(t, x, xc):
        r = reference.evaluate(t)
        y = measure(x)
        signals = dict(zip(("q[0]", "q[1]", "dq[0]", "dq[1]"), y, strict=True))
        signals.update(zip(REFERENCE_OUTPUTS, r, strict=True))
        signals["omega_z"] = rate_at(t, rate)
        uc = np.array([signals[name] for name in inputs])
        held["uc"] = uc
        out = np.asarray(ctrl_sys.output(t, xc, uc), dtype=float)
        dxc = np.asarray(ctrl_sys.dynamics(t, xc, uc), dtype=float) if nc else np.zeros(0)
        return out, dxc

    def rhs(t, x, u, d, b):
        return np.asarray(plant_sys.dynamics(t, x, [u[0], u[1], d[0], d[1],
                                                    rate_at(t, rate) + b]), dtype=float)

    for k in range(n):
        t = k * h
        d = samples[k // sps]
        b = 0.0 if drift is None else drift[k]
        states[k], cstates[k] = x, xc
        if k % every == 0:
            out, dxc = sample(t, x, xc)
            un = np.array([_quantise(v, dac_bits, dac_fs) for v in out[u_rows]])
            if delay:
                u_hold, u_pending = u_pending, un
            else:
                u_hold = un
            o_hold = out[o_rows]
            if rule != "zoh":
                xc = xc + ts * dxc
            if mode == 1:
                x_bar = observer.ad @ x_hat + observer.bd @ u_hold
        if rule == "zoh" and nc:
            # The controller's equations on the inputs held from the sample.
            def f(tt, z):
                return np.asarray(ctrl_sys.dynamics(tt, z, held["uc"]), dtype=float)
            c1 = f(t, xc)
            if rk4:
                c2 = f(t + h / 2, xc + h / 2 * c1)
                c3 = f(t + h / 2, xc + h / 2 * c2)
                c4 = f(t + h, xc + h * c3)
                xc_next = xc + h / 6 * (c1 + 2 * c2 + 2 * c3 + c4)
            else:
                xc_next = xc + h * c1
        else:
            xc_next = xc
        u_log[k], o_log[k] = u_hold, o_hold
        k1 = rhs(t, x, u_hold, d, b)
        if rk4:
            x2 = x + h / 2 * k1
            k2 = rhs(t + h / 2, x2, u_hold, d, b)
            x3 = x + h / 2 * k2
            k3 = rhs(t + h / 2, x3, u_hold, d, b)
            x4 = x + h * k3
            k4 = rhs(t + h, x4, u_hold, d, b)
            x_applied[k] = (x + 2 * x2 + 2 * x3 + x4) / 6
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        else:
            x_applied[k] = x
            x = x + h * k1
        u_applied[k] = u_hold
        xc = xc_next
        over = np.flatnonzero(~(np.abs(x) <= settings.state_bound))
        nonfinite = np.flatnonzero(~np.isfinite(xc))
        if over.size or nonfinite.size:
            bad = int(over[0]) if over.size else 4 + int(nonfinite[0])
            done = k + 1
            break
    states[done], cstates[done] = x, xc
    t_last = done * h
    if bad < 0:
        u_log[done], o_log[done] = u_hold, o_hold  # the control in force at the end
    else:
        u_log[done], o_log[done] = np.nan, np.nan
    divergence = None
    if bad >= 0:
        names = (*STATE_NAMES, *controller.state_names)
        value = states[done, bad] if bad < 4 else cstates[done, bad - 4]
        limit = f"the bound |x| <= {settings.state_bound:g}" if bad < 4 else "finite values"
        divergence = f"diverged at t = {t_last:.6g}: {names[bad]} = {value:.6g} left {limit}"
    steps = np.arange(done + 1)
    return EngineRun(
        t=steps * h, plant_states=states[: done + 1].T.copy(),
        control=u_log[: done + 1].T.copy(), outputs=o_log[: done + 1].T.copy(),
        controller_times=steps * h, controller_states=cstates[: done + 1].T.copy(),
        disturbance=samples[np.minimum(steps // sps, samples.shape[0] - 1)].T.copy(),
        diverged=bad >= 0, divergence=divergence,
        applied_control=u_applied[: done + 1].T.copy(),
        applied_state=x_applied[: done + 1].T.copy())


def run_engine(ctrl, plant, x0, reference, disturbance, settings, run=0, *, rate_vec,
               readout=None, noise=None, sampling=None, blocks=(),
               surface_tolerance=1.0, output_step=None, state_step=None) -> EngineRun:
    """One run on the engine ``settings.engine`` names, with everything a loop can have.

    The one place where a resolved controller meets the engines: :func:`simulate` and
    :func:`gyroctl.batch.simulate_batch` both run through it.

    Parameters
    ----------
    ctrl : Controller or gyroctl.systems.SystemController
        The resolved controller.
    plant : DimensionlessParameters
        The true plant.
    x0 : numpy.ndarray
        Initial plant state [-].
    reference : Reference
        The reference.
    disturbance : Disturbance
        The disturbance (run ``run``'s stream).
    settings : SimulationSettings
        Horizon, step, method, engine, bound, transient, output step.
    run : int
        Run index (the random streams).
    rate_vec : numpy.ndarray
        The rate vector (:meth:`gyroctl.sources.RateProfile.as_array`).
    readout : Readout, optional
        The rate readout.
    noise : NoiseModel, optional
        The noise.
    sampling : Sampling, optional
        A sampled-data controller.
    blocks : tuple, optional
        Extra blocks (python-control engine).
    surface_tolerance : float, optional
        Band of the reaching time [surface units].
    output_step, state_step : int, optional
        Steps between kept points and between kept controller states on the fast
        engine (default ``settings.output_every`` both; ``state_step = 0`` keeps the
        final controller state only).

    Returns
    -------
    EngineRun
    """
    sps = settings.steps_per_sample(disturbance)
    n_samples = -(-settings.n_steps // sps) + 1
    true_plant = plant
    every, observer = 0, None
    if sampling is not None:
        every = sampling.steps(true_plant, settings.step)
        design_ = getattr(ctrl, "design", None)
        nominal_ = design_.nominal(true_plant) if design_ is not None else true_plant
        observer = observer_design(sampling, nominal_, sampling.period(true_plant))
    if noise is not None and noise.measures and settings.engine != "fast":
        raise ParameterError("noise.position_psd", noise.position_psd, "be 0 on the "
                             "python-control engine, and so must velocity_psd (measurement "
                             "noise runs on the fast engine)")
    if settings.engine == "fast":
        design = getattr(ctrl, "design", None)
        model = (design.nominal(true_plant) if design is not None else true_plant).as_array()
        window = round(readout.window / settings.step) if readout is not None else 0
        kept = settings.output_every if output_step is None else output_step
        return run_loop(
            ctrl, true_plant.as_array(), x0, reference.as_array(), disturbance.stream(run),
            steps_per_sample=sps, step=settings.step, n_steps=settings.n_steps,
            method=settings.method, bound=settings.state_bound, rate=rate_vec,
            output_step=kept, decimate=kept if state_step is None else state_step,
            transient=settings.transient, surface_tolerance=surface_tolerance,
            readout_window=max(window, 1) if readout is not None else 0,
            readout_model=model,
            noise=None if noise is None else noise.stream(true_plant, settings.step,
                                                          settings.n_steps, run),
            sample_every=every, delay=sampling.delay if sampling else 0,
            quantisation=sampling.quantisation() if sampling else (0.0, 1.0, 0.0, 1.0),
            observer=observer, rule=sampling.controller_rule if sampling else "euler",
        )
    samples = disturbance.samples(n_samples, run)
    drift = None
    if noise is not None:
        n = settings.n_steps
        extra = noise.stream(true_plant, settings.step, n, run).get(0, n + 1)
        samples = samples[np.arange(n + 1) // sps] + extra[:, 0:2]
        sps, drift = 1, extra[:, 2]
    if sampling is not None:
        return python_control_sampled_run(
            ctrl, true_plant, x0, reference, samples, sps, settings, every,
            sampling.delay, sampling.quantisation(), rate_vec, drift, observer,
            sampling.controller_rule)
    return python_control_run(ctrl, true_plant, x0, reference, samples, sps, settings,
                              blocks, rate_vec, applied=readout is not None, drift=drift)


def simulate(
    controller: Controller | ControllerDesign | str | None = None,
    *,
    plant: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    reference: Reference | None = None,
    disturbance: Disturbance | None = None,
    settings: SimulationSettings | None = None,
    run: int = 0,
    surface_tolerance: float = 1.0,
    blocks=(),
    rate: RateProfile | None = None,
    readout: Readout | None = None,
    noise: NoiseModel | None = None,
    sampling: Sampling | None = None,
    **setting_changes,
) -> ClosedLoopResponse:
    """Simulate a closed loop with a fixed step; return every signal and the metrics.

    Parameters
    ----------
    controller : Controller, ControllerDesign, str or a python-control system, optional
        The controller: a kind (``"bpidgsmc"``, ``"nbpidgsmc"``, ``"nbpidgsmfc"``, or
        any registered kind) with its defaults, a :class:`ControllerDesign`, any
        :class:`Controller` (a user's compiled law), or a python-control system with
        named signals (:func:`gyroctl.systems.as_system_controller`), which runs on the
        python-control engine with the same fixed-step method and held disturbance.
        Default: the paper's NBPIDGSMFC. A design whose ``model`` is ``None`` takes
        ``plant`` as its nominal model.
    plant : PhysicalParameters or DimensionlessParameters
        The true plant.
    reference : Reference, optional
        Default: the paper's ``sin(6.17 t)``, ``sin(5.11 t)``.
    disturbance : Disturbance, optional
        Default: the paper's ``10 randn`` per axis, held for 1e-3, seed 0.
    settings : SimulationSettings, optional
        Horizon, step, method, engine, initial state ``x0``, bound, transient.
    run : int
        Run index: selects the random disturbance stream, as in a batch.
    surface_tolerance : float
        Band for the reaching time [surface units] (see :func:`compute_metrics`).
    blocks : sequence of python-control systems, optional
        Extra blocks in the loop (sensors, filters, actuators), placed by signal name
        as in :func:`gyroctl.systems.closed_loop`; their outputs are kept as signals
        (``lag_q[0]``). With blocks the loop runs on the python-control engine.
    rate : RateProfile, optional
        The true rate ``omega_z(t)``; default constant, the plant's ``omega_z``. Under
        a non-constant profile a design that was not given ``design_rate`` assumes 0
        (:meth:`ControllerDesign.for_rate`). The response's signal ``omega_z`` is the
        true rate.
    readout : Readout, optional
        Add the signal ``omega_z_readout``, the rate read from the loop's signals
        (:func:`gyroctl.readout.rate_readout`; the nominal ``D``, ``K`` are the design's,
        or the plant's for a controller without a design). Default: no readout.
    noise : NoiseModel, optional
        Noise (:mod:`gyroctl.noise`): the thermomechanical force (for a physical
        device), a flicker drift of the rate, measurement noise (fast engine only),
        drawn from run ``run``'s own stream. The signals ``d[0]``, ``d[1]`` are then
        the total force. Default: none.
    sampling : Sampling, optional
        A sampled-data controller (:mod:`gyroctl.sampling`): the law every ``T``, its
        state by forward Euler at ``T``, ``u`` held, with the delay and converters; on
        both engines. Default: continuous.
    **setting_changes
        Fields of :class:`SimulationSettings` to change (``t_final=5``, ``x0=...``).

    Returns
    -------
    ClosedLoopResponse
        With ``diverged`` set (and the computed part kept) if the run left its bound.

    Warns
    -----
    UserWarning
        If ``t_final <= transient``: the steady-state metrics are ``None``.

    Examples
    --------
    >>> import gyroctl
    >>> resp = gyroctl.simulate("bpidgsmc", t_final=2.0)
    >>> resp.signal("q[0]").shape
    (2001,)
    >>> design = gyroctl.ControllerDesign(kind="nbpidgsmc", rho=50.0)
    >>> resp = gyroctl.simulate(design, t_final=2.0, engine="python-control")
    """
    settings = settings or SimulationSettings()
    if setting_changes:
        settings = settings.replace(**setting_changes)
    warn_no_steady_state(settings)
    reference = reference or Reference()
    disturbance = disturbance or Disturbance()
    true_plant = as_dimensionless(plant)
    x0 = np.asarray(settings.x0, dtype=float)
    rate = rate or RateProfile()
    rate_vec = rate.as_array(true_plant.omega_z)
    if isinstance(controller, str | ControllerDesign):
        controller = as_design(controller).for_rate(rate)
    blocks = as_blocks(blocks)
    if blocks and isinstance(controller, control.InputOutputSystem):
        provided = tuple(n for b in blocks for n in b.output_labels)
        ctrl = as_system_controller(controller, (*LOOP_SIGNALS, *provided))
    else:
        ctrl = resolve_controller(controller, plant=true_plant, reference=reference, x0=x0)
    if isinstance(ctrl, SystemController) or blocks:
        # A python-control system runs on python-control's engine: the fast engine
        # needs a compiled law, and a loop of compiled blocks.
        if "engine" in settings.given() and settings.engine == "fast":
            what = "extra blocks" if blocks else "a python-control system"
            raise ParameterError("engine", "fast", f"be \"python-control\" for {what} "
                                 "(the fast engine runs compiled laws, a gyroctl.laws."
                                 "Controller or a registered kind, without blocks)")
        settings = settings.replace(engine="python-control")
    # Every kept point of a single run (plant, control, outputs, controller states) is
    # held about three times over once the response is built: refuse what would not
    # fit. The python-control engine keeps every step until it has the metrics.
    row = 8 * (4 + 2 + ctrl.n_outputs + ctrl.n_states + 16)
    every = settings.output_every if settings.engine == "fast" else 1
    need = 3 * row * (settings.n_steps // every + 2)
    if need > MAX_SINGLE_RUN_BYTES:
        raise ParameterError(
            "t_final", settings.t_final,
            f"give at most {MAX_SINGLE_RUN_BYTES // (3 * row):,} kept points for one run "
            f"of {ctrl.name} (it would need {need / 2**30:.1f} GiB; keep fewer with a "
            "larger output_step on the fast engine)")
    if sampling is not None and blocks:
        raise ParameterError("blocks", len(blocks), "be none in a sampled loop (give the "
                             "sensor's effect through [sampling] and [noise])")
    raw = run_engine(ctrl, true_plant, x0, reference, disturbance, settings, run,
                     rate_vec=rate_vec, readout=readout, noise=noise, sampling=sampling,
                     blocks=blocks, surface_tolerance=surface_tolerance)
    return _response(raw, ctrl, true_plant, reference, settings, surface_tolerance,
                     rate_vec, readout)


def run_metrics(raw: EngineRun, ctrl: Controller, plant: DimensionlessParameters,
                reference: Reference, settings: SimulationSettings,
                surface_tolerance: float = 1.0, rate_vec: np.ndarray | None = None) -> dict:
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
    rate_vec : numpy.ndarray, optional
        The true rate's vector (:meth:`gyroctl.sources.RateProfile.as_array`), for
        ``Gamma(X)``; default the plant's constant ``omega_z``.

    Returns
    -------
    dict
    """
    if raw.stream is not None:
        return _stream_metrics(raw, ctrl)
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
    layout = ctrl.state_layout
    theta = None
    if "theta_hat" in dict(layout.blocks) and layout.width("theta_hat") > 0:
        theta = raw.controller_states[layout.slice("theta_hat")]
    return compute_metrics(
        t, error, raw.control,
        surface=rows("s"),
        gamma=_true_gamma(plant, raw.plant_states, t, rate_vec) if has_rbf else None,
        gamma_hat=rows("gamma_hat") if has_rbf else None,
        theta_times=raw.controller_times if theta is not None else None,
        theta=theta,
        transient=settings.transient,
        surface_tolerance=surface_tolerance,
    )


def _has_rbf(ctrl) -> bool:
    names = ctrl.output_names
    design = getattr(ctrl, "design", None)
    return ("gamma_hat[0]" in names and "gamma_hat[1]" in names
            and (design is None or design.has_rbf))


def _stream_metrics(raw: EngineRun, ctrl) -> dict:
    """The metrics from the fast engine's streamed accumulators: the definitions of
    :func:`gyroctl.metrics.compute_metrics`, taken on every step."""
    st = raw.stream
    out = dict.fromkeys(METRIC_KEYS)

    def pair(v):
        return [float(v[0]), float(v[1])]

    finite, steady = st["finite"][0], st["steady"][0]
    if st["points"][0] >= 2 and finite > 0:
        out["iae"] = pair(st["iae"])
        out["control_rms"] = pair(np.sqrt(st["u2"] / finite))
        out["control_peak"] = pair(st["u_peak"])
    if steady >= 2:
        out["rms_error"] = pair(np.sqrt(st["e2"] / steady))
        out["max_error"] = pair(st["e_peak"])
        out["control_rms_steady"] = pair(np.sqrt(st["u2_steady"] / steady))
        out["control_peak_steady"] = pair(st["u_peak_steady"])
        span = st["t_last"][0] - st["t_first"][0]
        if span > 0:
            out["chattering_index"] = pair(st["u_variation"] / span)
        if _has_rbf(ctrl):
            out["dynamics_estimate_rms_error"] = pair(np.sqrt(st["gamma_error2"] / steady))
    names = ctrl.output_names
    if "s[0]" in names and "s[1]" in names and st["s_seen"].all():
        out["surface_peak"] = pair(st["s_peak"])
        if st["s_band_seen"].all():
            out["surface_band"] = pair(st["s_band"])
        last = round(st["final_time"] / st["step"])
        reach = []
        for axis in range(2):
            k = int(st["s_last_outside"][axis])
            reach.append(0.0 if k < 0 else None if k == last else (k + 1) * st["step"])
        out["reaching_time"] = None if reach == [None, None] else reach
    layout = ctrl.state_layout
    if ("theta_hat" in dict(layout.blocks) and layout.width("theta_hat") > 0
            and st["quarter_seen"][0] and not raw.diverged):
        block = layout.slice("theta_hat")
        change = np.abs(raw.controller_states[block, -1] - st["quarter_state"][block])
        out["theta_drift"] = pair(change.reshape(2, 3).max(axis=1))
    return out


def _decimated(raw: EngineRun, every: int) -> EngineRun:
    """A full-resolution run kept every ``every`` steps and at its last point."""
    if every == 1:
        return raw
    n = raw.t.size
    keep = np.unique(np.r_[np.arange(0, n, every), n - 1])

    def cut(a):
        return None if a is None else a[..., keep]

    return dataclasses.replace(
        raw, t=raw.t[keep], plant_states=cut(raw.plant_states), control=cut(raw.control),
        outputs=cut(raw.outputs), disturbance=cut(raw.disturbance),
        applied_control=cut(raw.applied_control), applied_state=cut(raw.applied_state),
        readout=cut(raw.readout),
        signals=None if raw.signals is None else {k: v[keep] for k, v in raw.signals.items()},
        controller_times=raw.controller_times[keep] if raw.controller_times.size == n
        else raw.controller_times,
        controller_states=raw.controller_states[:, keep]
        if raw.controller_states.shape[1] == n else raw.controller_states)


def _response(raw: EngineRun, ctrl: Controller, plant, reference, settings,
              surface_tolerance, rate_vec, readout=None) -> ClosedLoopResponse:
    # Metrics (and the python-control engine's readout) from the full run, then the
    # points kept every output_step (the fast engine streamed both already).
    metrics = run_metrics(raw, ctrl, plant, reference, settings, surface_tolerance, rate_vec)
    if readout is not None and raw.readout is None:
        design = getattr(ctrl, "design", None)
        nominal = design.nominal(plant) if design is not None else plant
        raw = dataclasses.replace(raw, readout=rate_readout(
            raw.t, raw.plant_states[2:4], raw.applied_state, raw.applied_control,
            nominal, readout.window))
    if raw.stream is None:
        raw = _decimated(raw, settings.output_every)
    t = raw.t
    ref = reference.evaluate(t)
    q = raw.plant_states
    error = q[0:2] - ref[0:2]
    gamma = _true_gamma(plant, q, t, rate_vec)
    names = list(ctrl.output_names)
    extra = dict(raw.signals or {})
    if readout is not None:
        extra["omega_z_readout"] = raw.readout
    wz = np.empty(t.size)
    rate_profile_grid(np.ascontiguousarray(t), rate_vec, wz)
    labels = [*STATE_NAMES, *REFERENCE_OUTPUTS, "u[0]", "u[1]", *names,
              "d[0]", "d[1]", "e[0]", "e[1]", "gamma[0]", "gamma[1]", "omega_z", *extra]
    y = np.vstack([q, ref, raw.control, raw.outputs, raw.disturbance, error, gamma,
                   wz[None, :], *(np.atleast_2d(v) for v in extra.values())])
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
