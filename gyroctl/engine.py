"""The fast fixed-step engine: compiled closed loops of the gyroscope and a controller.

The engine integrates the loop of :func:`gyroctl.systems.closed_loop` (the plant of
:func:`gyroctl.plant.gyroscope_acceleration`, the sinusoidal reference of
:func:`gyroctl.laws.sinusoid_reference`, any controller law with the signature of
:data:`gyroctl._numba.LAW_SIGNATURE`) with a fixed step, by classical RK4 or explicit
Euler. It calls the very functions the python-control systems call; only the loop
around them is compiled here, once, and cached across processes.

The disturbance is held over each sample of length ``sample_time`` (a multiple of the
step): every stage of a step sees the sample in force at the step's start, which is
exactly a zero-order hold for a sample time equal to the step. The true rate
``omega_z(t)`` (:class:`gyroctl.sources.RateProfile`) is a continuous signal: every
stage sees its value at the stage's time.

A run stops early when a plant state becomes non-finite or leaves ``[-bound, bound]``,
or a controller state becomes non-finite; what it computed until then is kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import types

from gyroctl._numba import LAW_TYPE, kernel
from gyroctl.laws.design import Controller
from gyroctl.laws.reference import rate_at, sinusoid_reference
from gyroctl.plant import gyroscope_acceleration

__all__ = ["METHODS", "EngineRun", "run_loop"]

METHODS = {"rk4": 0, "euler": 1}
"""Fixed-step methods of the engine and their codes."""

_A1 = types.float64[::1]
_A2 = types.float64[:, ::1]
_KERNEL_SIGNATURE = types.void(
    LAW_TYPE, _A1, _A1, _A1, _A1, _A1, _A1, _A2, types.int64, types.float64, types.int64,
    types.int64, types.float64, _A2, _A2, _A2, _A2, _A2, types.int64, types.int64[::1],
)


@kernel(_KERNEL_SIGNATURE)
def _run_kernel(law, plant, rate, x0, xc0, p, ref, dist, steps_per_sample, h, n_steps, method,
                bound, ylog, ulog, uefflog, olog, xclog, decimate, status):
    nc = xc0.size
    nout = olog.shape[1]
    x = x0.copy()
    xc = xc0.copy()
    xt = np.empty(4)
    xct = np.empty(nc)
    r = np.empty(6)
    kx = np.zeros((4, 4))
    kc = np.zeros((4, nc))
    u = np.empty(2)
    out = np.zeros(nout)
    n_stages = 4 if method == 0 else 1
    ylog[0, :] = x
    xclog[0, :] = xc
    row = 1
    done = n_steps
    bad = -1
    for k in range(n_steps):
        t = k * h
        sample = k // steps_per_sample
        d0 = dist[sample, 0]
        d1 = dist[sample, 1]
        for s in range(n_stages):
            a = 0.0 if s == 0 else (h if s == 3 else 0.5 * h)
            if s == 0:
                for i in range(4):
                    xt[i] = x[i]
                for i in range(nc):
                    xct[i] = xc[i]
            else:
                for i in range(4):
                    xt[i] = x[i] + a * kx[s - 1, i]
                for i in range(nc):
                    xct[i] = xc[i] + a * kc[s - 1, i]
            sinusoid_reference(t + a, ref, r)
            law(t + a, xct, xt, r, p, kc[s], u, out)
            if s == 0:
                ulog[k, 0] = u[0]
                ulog[k, 1] = u[1]
                for i in range(nout):
                    olog[k, i] = out[i]
            # The control the step applies: the method's weighted mean of its stages.
            wu = 1.0 if n_stages == 1 else (1.0 / 6.0 if s == 0 or s == 3 else 1.0 / 3.0)
            if s == 0:
                uefflog[k, 0] = wu * u[0]
                uefflog[k, 1] = wu * u[1]
            else:
                uefflog[k, 0] += wu * u[0]
                uefflog[k, 1] += wu * u[1]
            acc0, acc1 = gyroscope_acceleration(
                xt[0], xt[1], xt[2], xt[3], u[0] + d0, u[1] + d1,
                plant[0], plant[1], plant[2], plant[3], plant[4], plant[5],
                rate_at(t + a, rate),
            )
            kx[s, 0] = xt[2]
            kx[s, 1] = xt[3]
            kx[s, 2] = acc0
            kx[s, 3] = acc1
        if method == 0:
            w = h / 6.0
            for i in range(4):
                x[i] += w * (kx[0, i] + 2.0 * kx[1, i] + 2.0 * kx[2, i] + kx[3, i])
            for i in range(nc):
                xc[i] += w * (kc[0, i] + 2.0 * kc[1, i] + 2.0 * kc[2, i] + kc[3, i])
        else:
            for i in range(4):
                x[i] += h * kx[0, i]
            for i in range(nc):
                xc[i] += h * kc[0, i]
        ylog[k + 1, :] = x
        # The first offending state is reported: plant states before controller states.
        for i in range(4):
            if bad < 0 and not (abs(x[i]) <= bound):  # also catches NaN
                bad = i
        for i in range(nc):
            if bad < 0 and not math.isfinite(xc[i]):
                bad = 4 + i
        if bad >= 0 or (k + 1) % decimate == 0 or k + 1 == n_steps:
            xclog[row, :] = xc
            row += 1
        if bad >= 0:
            done = k + 1
            break
    # Outputs at the last point, from the state reached.
    t = done * h
    sinusoid_reference(t, ref, r)
    if bad < 0:
        law(t, xc, x, r, p, kc[0], u, out)
        ulog[done, 0] = u[0]
        ulog[done, 1] = u[1]
        for i in range(nout):
            olog[done, i] = out[i]
    else:
        ulog[done, 0] = np.nan
        ulog[done, 1] = np.nan
        for i in range(nout):
            olog[done, i] = np.nan
    # No step follows the last point.
    uefflog[done, 0] = np.nan
    uefflog[done, 1] = np.nan
    status[0] = done
    status[1] = bad
    status[2] = row


@dataclass(frozen=True)
class EngineRun:
    """Raw arrays of one engine run (see :func:`run_loop`).

    Parameters
    ----------
    t : numpy.ndarray
        Times ``k h`` [-], ``k = 0 .. n`` (shorter than asked if the run diverged).
    plant_states : numpy.ndarray
        ``(4, len(t))``: ``q[0], q[1], dq[0], dq[1]``.
    control : numpy.ndarray
        ``(2, len(t))``: ``u`` at each time (from the state at that time).
    outputs : numpy.ndarray
        ``(n_outputs, len(t))``: the law's other outputs.
    controller_times : numpy.ndarray
        Times of the recorded controller states (every ``decimate`` steps and the last).
    controller_states : numpy.ndarray
        ``(n_states, len(controller_times))``.
    disturbance : numpy.ndarray
        ``(2, len(t))``: the held disturbance in force at each time.
    diverged : bool
        Whether the run stopped early.
    divergence : str or None
        What stopped it: time, signal and value.
    signals : dict, optional
        Further signals of the loop by name, each ``(len(t),)``: the outputs of the
        extra blocks of a python-control loop (:func:`gyroctl.systems.closed_loop`).
    applied_control : numpy.ndarray, optional
        ``(2, len(t))``: the control each step ``[t_k, t_k+1]`` applies, the method's
        weighted mean of its stages' ``u`` (RK4: 1/6, 1/3, 1/3, 1/6); NaN at the last
        point. It differs from ``control`` (``u`` at ``t_k``) where the law switches
        within a step. ``None`` where not computed.
    """

    t: np.ndarray
    plant_states: np.ndarray
    control: np.ndarray
    outputs: np.ndarray
    controller_times: np.ndarray
    controller_states: np.ndarray
    disturbance: np.ndarray
    diverged: bool
    divergence: str | None
    signals: dict | None = None
    applied_control: np.ndarray | None = None


def run_loop(
    controller: Controller,
    plant: np.ndarray,
    x0: np.ndarray,
    reference: np.ndarray,
    disturbance: np.ndarray,
    *,
    steps_per_sample: int,
    step: float,
    n_steps: int,
    method: str = "rk4",
    bound: float = 1e3,
    decimate: int = 1,
    initial_controller_state: np.ndarray | None = None,
    parameters: np.ndarray | None = None,
    rate: np.ndarray | None = None,
) -> EngineRun:
    """Run one closed loop on the compiled engine.

    Parameters
    ----------
    controller : Controller
        The controller law, parameters and initial state.
    plant : numpy.ndarray
        The true plant, seven dimensionless parameters in
        :data:`~gyroctl.parameters.DIMENSIONLESS_FIELDS` order.
    x0 : numpy.ndarray
        Initial plant state ``[q0, q1, dq0, dq1]`` [-].
    reference : numpy.ndarray
        ``[A_x, A_y, w_x, w_y]`` of the sinusoidal reference.
    disturbance : numpy.ndarray
        ``(n_samples, 2)`` disturbance samples [-], each held ``steps_per_sample`` steps;
        ``n_samples >= ceil(n_steps / steps_per_sample)``.
    steps_per_sample : int
        Steps per disturbance sample.
    step : float
        Step ``h`` [-].
    n_steps : int
        Number of steps.
    method : {"rk4", "euler"}
        Fixed-step method.
    bound : float
        The run stops when ``|q_i|`` or ``|dq_i|`` exceeds this [-].
    decimate : int
        Record the controller states every this many steps.
    initial_controller_state, parameters : numpy.ndarray, optional
        Override the controller's initial state and parameter vector (of the same
        lengths).
    rate : numpy.ndarray, optional
        The rate vector of :meth:`gyroctl.sources.RateProfile.as_array`; default the
        plant's constant ``omega_z`` (``plant[6]``).

    Returns
    -------
    EngineRun

    Raises
    ------
    ParameterError
        If an override does not have the length the law reads and writes.
    """
    # The compiled law trusts the lengths of p and xc: check them before it runs.
    xc0 = (controller.initial_state if initial_controller_state is None
           else controller.check(initial_controller_state, "initial_controller_state"))
    p = controller.parameters if parameters is None else controller.check(parameters, "parameters")
    dist = np.ascontiguousarray(disturbance, dtype=float)
    needed = -(-n_steps // steps_per_sample)
    if dist.shape[0] < needed or dist.shape[1:] != (2,):
        raise ValueError(f"disturbance has shape {dist.shape}; needs ({needed}, 2)")
    nc = xc0.size
    nout = controller.n_outputs
    ylog = np.empty((n_steps + 1, 4))
    ulog = np.empty((n_steps + 1, 2))
    uefflog = np.empty((n_steps + 1, 2))
    olog = np.empty((n_steps + 1, nout))
    n_rows = n_steps // decimate + 2
    xclog = np.empty((n_rows, nc))
    status = np.zeros(3, dtype=np.int64)
    plant = np.ascontiguousarray(plant, dtype=float)
    if rate is None:
        rate = np.zeros(8)
        rate[1] = plant[6]  # code 0: constant
    _run_kernel(
        controller.law, plant, np.ascontiguousarray(rate, dtype=float),
        np.ascontiguousarray(x0, dtype=float), xc0, p,
        np.ascontiguousarray(reference, dtype=float), dist, int(steps_per_sample),
        float(step), int(n_steps), METHODS[method], float(bound), ylog, ulog, uefflog, olog, xclog,
        int(decimate), status,
    )
    done, bad, rows = (int(v) for v in status)
    k = np.arange(done + 1)
    t = k * step
    ctimes = np.minimum(np.arange(rows) * decimate, done) * step
    divergence = None
    if bad >= 0:
        names = ("q[0]", "q[1]", "dq[0]", "dq[1]", *controller.state_names)
        value = ylog[done, bad] if bad < 4 else xclog[rows - 1, bad - 4]
        limit = f"the bound |x| <= {bound:g}" if bad < 4 else "finite values"
        divergence = (f"diverged at t = {done * step:.6g}: {names[bad]} = {value:.6g} "
                      f"left {limit}")
    dist_t = dist[np.minimum(k // steps_per_sample, dist.shape[0] - 1)].T
    return EngineRun(
        t=t,
        plant_states=ylog[: done + 1].T.copy(),
        control=ulog[: done + 1].T.copy(),
        outputs=olog[: done + 1].T.copy(),
        controller_times=ctimes,
        controller_states=xclog[:rows].T.copy(),
        disturbance=np.ascontiguousarray(dist_t),
        diverged=bad >= 0,
        divergence=divergence,
        applied_control=uefflog[: done + 1].T.copy(),
    )
