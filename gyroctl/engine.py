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

from gyroctl._numba import LAW_TYPE, helper, kernel
from gyroctl.laws.design import Controller
from gyroctl.laws.reference import rate_at, sinusoid_reference
from gyroctl.plant import gyroscope_acceleration
from gyroctl.sources import SampleStream

__all__ = ["METHODS", "N_STREAM", "STREAM_FIELDS", "EngineRun", "run_loop"]

METHODS = {"rk4": 0, "euler": 1}
"""Fixed-step methods of the engine and their codes."""

_A1 = types.float64[::1]
_A2 = types.float64[:, ::1]
_I1 = types.int64[::1]
_KERNEL_SIGNATURE = types.void(
    LAW_TYPE, _A1, _A1, _A1, _A1, _A1, _A1, _A2, types.int64, types.int64, types.int64,
    types.float64, types.int64, types.int64, types.float64, types.int64, types.int64,
    types.int64, types.float64, _I1, _I1, types.float64, types.int64, _A1, _A2,
    _A2, _A2, _A2, _A1, _A1, _A2, _A1, _A1, _A1, types.int64, types.int64, _A1, _A1,
    types.int64, _A1, types.int64, _I1,
)

# The streamed metrics' accumulators (see STREAM_FIELDS): offsets into `acc`.
STREAM_FIELDS = (
    ("points", 1), ("finite", 1), ("u2", 2), ("u_peak", 2), ("iae", 2), ("prev_abs_e", 2),
    ("steady", 1), ("e2", 2), ("e_peak", 2), ("u2_steady", 2), ("u_peak_steady", 2),
    ("u_variation", 2), ("prev_u", 2), ("t_first", 1), ("t_last", 1), ("gamma_error2", 2),
    ("s_peak", 2), ("s_seen", 2), ("s_last_outside", 2), ("quarter_seen", 1),
    ("s_band", 2), ("s_band_seen", 2),
)
"""The streamed accumulators of a run: name and width, in the order of the vector."""
_OFF = {}
_at = 0
for _name, _width in STREAM_FIELDS:
    _OFF[_name] = _at
    _at += _width
N_STREAM = _at
"""Length of the accumulator vector."""
_SEGMENT = 1 << 16
"""Steps per kernel call (rounded to whole disturbance samples)."""
_PTS, _FIN, _U2, _UPK, _IAE, _PAE = (_OFF[n] for n in ("points", "finite", "u2", "u_peak",
                                                        "iae", "prev_abs_e"))
_NST, _E2, _EPK, _U2S, _UPKS = (_OFF[n] for n in ("steady", "e2", "e_peak", "u2_steady",
                                                  "u_peak_steady"))
_TV, _PU, _T0, _T1, _DG2 = (_OFF[n] for n in ("u_variation", "prev_u", "t_first", "t_last",
                                              "gamma_error2"))
_SPK, _SSEEN, _SOUT, _QSEEN = (_OFF[n] for n in ("s_peak", "s_seen", "s_last_outside",
                                                 "quarter_seen"))
_SBAND, _SBSEEN = _OFF["s_band"], _OFF["s_band_seen"]


@helper
def _quantise(v, bits, full_scale):
    """``v`` rounded to a ``bits``-bit converter over ``[-full_scale, full_scale]``
    (mid-tread, saturating); ``bits <= 0`` leaves it."""
    if bits <= 0.0:
        return v
    lsb = 2.0 * full_scale / 2.0**bits
    q = round(v / lsb) * lsb
    return max(-full_scale, min(full_scale, q))


@helper
def _keep(row, t, x, u, out, readout, tlog, ylog, ulog, olog, rolog):
    """Write a kept point (time, plant state, control, outputs, readout) to row ``row``."""
    tlog[row] = t
    for i in range(4):
        ylog[row, i] = x[i]
    ulog[row, 0] = u[0]
    ulog[row, 1] = u[1]
    for i in range(olog.shape[1]):
        olog[row, i] = out[i]
    rolog[row] = readout


@helper
def _accumulate(acc, k, t, h, x, r, u, out, plant, rate, transient, sidx, gidx, tol):
    """Add point k (time t, state x, reference r, control u, outputs out) to the
    streamed metrics (the definitions of :func:`gyroctl.metrics.compute_metrics`)."""
    acc[_PTS] += 1.0
    e0 = x[0] - r[0]
    e1 = x[1] - r[1]
    fin = (math.isfinite(u[0]) and math.isfinite(u[1]) and math.isfinite(e0)
           and math.isfinite(e1))
    for i in range(2):
        e = e0 if i == 0 else e1
        a = abs(e) if fin else 0.0
        if k > 0:
            acc[_IAE + i] += 0.5 * h * (acc[_PAE + i] + a)
        acc[_PAE + i] = a
    if fin:
        acc[_FIN] += 1.0
        for i in range(2):
            acc[_U2 + i] += u[i] * u[i]
            acc[_UPK + i] = max(acc[_UPK + i], abs(u[i]))
        if t >= transient:
            if acc[_NST] == 0.0:
                acc[_T0] = t
            else:
                for i in range(2):
                    acc[_TV + i] += abs(u[i] - acc[_PU + i])
            acc[_T1] = t
            acc[_NST] += 1.0
            g0 = 0.0
            g1 = 0.0
            if gidx[0] >= 0:
                # Gamma(X) = -(D + 2 Omega(t)) q' - K q of the true plant.
                g0, g1 = gyroscope_acceleration(
                    x[0], x[1], x[2], x[3], 0.0, 0.0, plant[0], plant[1], plant[2],
                    plant[3], plant[4], plant[5], rate_at(t, rate))
            for i in range(2):
                e = e0 if i == 0 else e1
                acc[_PU + i] = u[i]
                acc[_E2 + i] += e * e
                acc[_EPK + i] = max(acc[_EPK + i], abs(e))
                acc[_U2S + i] += u[i] * u[i]
                acc[_UPKS + i] = max(acc[_UPKS + i], abs(u[i]))
                if gidx[i] >= 0:
                    dg = (g0 if i == 0 else g1) - out[gidx[i]]
                    acc[_DG2 + i] += dg * dg
    for i in range(2):
        if sidx[i] >= 0:
            sv = out[sidx[i]]
            if math.isfinite(sv):
                acc[_SSEEN + i] = 1.0
                acc[_SPK + i] = max(acc[_SPK + i], abs(sv))
                if t >= transient:
                    acc[_SBSEEN + i] = 1.0
                    acc[_SBAND + i] = max(acc[_SBAND + i], abs(sv))
            if not (abs(sv) <= tol):  # also NaN
                acc[_SOUT + i] = k


@kernel(_KERNEL_SIGNATURE)
def _run_kernel(law, plant, rate, x, xc, p, ref, dist, first_sample, k_start, k_stop, h,
                n_steps, method, bound, out_step, state_step, quarter, transient, sidx, gidx,
                tol, readout_width, nominal, ring, ylog, ulog, olog, rolog, tlog, xclog, xq,
                acc, fstate, sample_every, delay, quant, hold, obs_mode, obs, rule, status):
    # One segment of a run, steps k_start .. k_stop - 1; x, xc, acc, ring, fstate and
    # status carry the run from segment to segment. dist holds the samples from
    # first_sample on. status: done, bad, kept rows, state rows, readout fill, slot,
    # steps per sample. Sampled (sample_every > 0): the law runs every sample_every
    # steps on the sampled, quantised state, its state by forward Euler at the sample
    # time, and u is held (after `delay` samples); hold carries u, the pending u and the
    # outputs between samples.
    nc = xc.size
    sampled = sample_every > 0
    ts = sample_every * h
    # hold: u (2), pending u (2), outputs (nout), the observer's prediction x_bar (4),
    # the differentiator's previous position (2) and velocity (2).
    nout = olog.shape[1]
    xb = 4 + nout
    xh = np.empty(4)
    # rule 1 (zoh): the controller's state integrated by the step's method with its
    # inputs (measurement, reference) held from the sample, at hold[xb + 8:xb + 18].
    zoh = sampled and rule == 1
    yh = xb + 8
    utmp = np.empty(2)
    otmp = np.zeros(olog.shape[1])
    ymh = np.empty(4)
    rh = np.empty(6)
    steps_per_sample = status[6]
    xprev = np.empty(4)
    xt = np.empty(4)
    ym = np.empty(4)
    noisy = dist.shape[1] > 2
    xct = np.empty(nc)
    r = np.empty(6)
    kx = np.zeros((4, 4))
    kc = np.zeros((4, nc))
    u = np.empty(2)
    uapp = np.empty(2)
    xapp = np.empty(4)
    out = np.zeros(nout)
    n_stages = 4 if method == 0 else 1
    num = fstate[0]
    den = fstate[1]
    readout = fstate[2]
    row = status[2]
    srow = status[3]
    filled = status[4]
    slot = status[5]
    done = n_steps
    bad = -1
    for k in range(k_start, k_stop):
        t = k * h
        sample = k // steps_per_sample - first_sample
        d0 = dist[sample, 0]
        d1 = dist[sample, 1]
        # With noise (gyroctl.noise): the rate's flicker drift and the measurement noise.
        drift = dist[sample, 2] if noisy else 0.0
        for i in range(4):
            xprev[i] = x[i]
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
            if sampled:
                if s == 0 and k % sample_every == 0:
                    for i in range(4):
                        ym[i] = x[i] + (dist[sample, 3 + i] if noisy else 0.0)
                    for i in range(2):
                        ym[i] = _quantise(ym[i], quant[0], quant[1])
                    if obs_mode == 1:
                        # Current estimator: x_hat = x_bar + M (y - C x_bar).
                        e0 = ym[0] - hold[xb]
                        e1 = ym[1] - hold[xb + 1]
                        for i in range(4):
                            xh[i] = hold[xb + i] + obs[24 + 2 * i] * e0 \
                                + obs[25 + 2 * i] * e1
                        ym[2] = xh[2]
                        ym[3] = xh[3]
                    elif obs_mode == 2:
                        for i in range(2):
                            v = hold[xb + 6 + i]
                            v += obs[32] * ((ym[i] - hold[xb + 4 + i]) / ts - v)
                            hold[xb + 6 + i] = v
                            hold[xb + 4 + i] = ym[i]
                            ym[2 + i] = v
                    law(t, xc, ym, r, p, kc[0], u, out)
                    for i in range(4):
                        hold[yh + i] = ym[i]
                    for i in range(6):
                        hold[yh + 4 + i] = r[i]
                    for i in range(2):
                        un = _quantise(u[i], quant[2], quant[3])
                        if delay > 0:
                            hold[i] = hold[2 + i]
                            hold[2 + i] = un
                        else:
                            hold[i] = un
                    for i in range(nout):
                        hold[4 + i] = out[i]
                    if obs_mode == 1:
                        # The prediction for the next sample: x_bar = Ad x_hat + Bd u,
                        # with the u the hold applies over this sample.
                        for i in range(4):
                            acc_i = obs[16 + 2 * i] * hold[0] + obs[17 + 2 * i] * hold[1]
                            for j in range(4):
                                acc_i += obs[4 * i + j] * xh[j]
                            hold[xb + i] = acc_i
                elif zoh:
                    # Between samples: the controller's equations on its held inputs.
                    for i in range(4):
                        ymh[i] = hold[yh + i]
                    for i in range(6):
                        rh[i] = hold[yh + 4 + i]
                    law(t + a, xct, ymh, rh, p, kc[s], utmp, otmp)
                u[0] = hold[0]
                u[1] = hold[1]
                for i in range(nout):
                    out[i] = hold[4 + i]
            elif noisy:
                for i in range(4):
                    ym[i] = xt[i] + dist[sample, 3 + i]
                law(t + a, xct, ym, r, p, kc[s], u, out)
            else:
                law(t + a, xct, xt, r, p, kc[s], u, out)
            # The control the step applies: the method's weighted mean of its stages.
            wu = 1.0 if n_stages == 1 else (1.0 / 6.0 if s == 0 or s == 3 else 1.0 / 3.0)
            if s == 0:
                _accumulate(acc, k, t, h, x, r, u, out, plant, rate, transient, sidx,
                            gidx, tol)
                if k == quarter:
                    acc[_QSEEN] = 1.0
                    for i in range(nc):
                        xq[i] = xc[i]
                if k % out_step == 0:
                    _keep(row, t, x, u, out, readout, tlog, ylog, ulog, olog, rolog)
                    row += 1
                if state_step > 0 and k % state_step == 0:
                    for i in range(nc):
                        xclog[srow, i] = xc[i]
                    srow += 1
                uapp[0] = wu * u[0]
                uapp[1] = wu * u[1]
                for i in range(4):
                    xapp[i] = wu * xt[i]
            else:
                uapp[0] += wu * u[0]
                uapp[1] += wu * u[1]
                for i in range(4):
                    xapp[i] += wu * xt[i]
            acc0, acc1 = gyroscope_acceleration(
                xt[0], xt[1], xt[2], xt[3], u[0] + d0, u[1] + d1,
                plant[0], plant[1], plant[2], plant[3], plant[4], plant[5],
                rate_at(t + a, rate) + drift,
            )
            kx[s, 0] = xt[2]
            kx[s, 1] = xt[3]
            kx[s, 2] = acc0
            kx[s, 3] = acc1
        if method == 0:
            w = h / 6.0
            for i in range(4):
                x[i] += w * (kx[0, i] + 2.0 * kx[1, i] + 2.0 * kx[2, i] + kx[3, i])
            if not sampled or zoh:
                for i in range(nc):
                    xc[i] += w * (kc[0, i] + 2.0 * kc[1, i] + 2.0 * kc[2, i] + kc[3, i])
        else:
            for i in range(4):
                x[i] += h * kx[0, i]
            if not sampled or zoh:
                for i in range(nc):
                    xc[i] += h * kc[0, i]
        if sampled and not zoh and k % sample_every == 0:
            # The controller's integrals and adaptive laws: forward Euler at the sample
            # time.
            for i in range(nc):
                xc[i] += ts * kc[0, i]
        if readout_width > 0:
            # The step's averaged Eq. (4) (gyroctl.readout): y = omega_z phi + d, with
            # the means the integrator applied (its stages' weighted mean), so that
            # the equation holds to rounding whatever the law does within the step.
            qm0 = xapp[0]
            qm1 = xapp[1]
            vm0 = xapp[2]
            vm1 = xapp[3]
            # nominal: [omega_x^2, omega_y^2, omega_xy, d_xx, d_yy, d_xy, omega_z].
            y0 = ((x[2] - xprev[2]) / h + nominal[3] * vm0 + nominal[5] * vm1
                  + nominal[0] * qm0 + nominal[2] * qm1 - uapp[0])
            y1 = ((x[3] - xprev[3]) / h + nominal[5] * vm0 + nominal[4] * vm1
                  + nominal[2] * qm0 + nominal[1] * qm1 - uapp[1])
            f0 = 2.0 * vm1
            f1 = -2.0 * vm0
            pv = f0 * y0 + f1 * y1
            pp = f0 * f0 + f1 * f1
            if filled == readout_width:
                num -= ring[slot, 0]
                den -= ring[slot, 1]
            else:
                filled += 1
            ring[slot, 0] = pv
            ring[slot, 1] = pp
            num += pv
            den += pp
            slot += 1
            if slot == readout_width:
                slot = 0
                # Recompute the window's sums once per window: no drift on long runs.
                num = 0.0
                den = 0.0
                for i in range(filled):
                    num += ring[i, 0]
                    den += ring[i, 1]
            readout = num / den if den > 0.0 else 0.0
        # The first offending state is reported: plant states before controller states.
        for i in range(4):
            if bad < 0 and not (abs(x[i]) <= bound):  # also catches NaN
                bad = i
        for i in range(nc):
            if bad < 0 and not math.isfinite(xc[i]):
                bad = 4 + i
        if bad >= 0:
            done = k + 1
            break
    fstate[0] = num
    fstate[1] = den
    fstate[2] = readout
    status[1] = bad
    status[4] = filled
    status[5] = slot
    if bad < 0 and k_stop < n_steps:
        status[2] = row
        status[3] = srow
        return
    # The last point, from the state reached (outputs NaN after a divergence).
    t = done * h
    sinusoid_reference(t, ref, r)
    if bad < 0 and sampled:
        # The control in force at the end: the held one.
        u[0] = hold[0]
        u[1] = hold[1]
        for i in range(nout):
            out[i] = hold[4 + i]
    elif bad < 0:
        law(t, xc, x, r, p, kc[0], u, out)
    else:
        u[0] = np.nan
        u[1] = np.nan
        for i in range(nout):
            out[i] = np.nan
    _accumulate(acc, done, t, h, x, r, u, out, plant, rate, transient, sidx, gidx, tol)
    _keep(row, t, x, u, out, readout, tlog, ylog, ulog, olog, rolog)
    row += 1
    for i in range(nc):
        xclog[srow, i] = xc[i]
    srow += 1
    status[0] = done
    status[2] = row
    status[3] = srow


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
    applied_state : numpy.ndarray, optional
        ``(4, len(t))``: the same weighted mean of the stages' plant states, the
        ``q``, ``q'`` the step's update used; with ``applied_control`` the step's
        Eq. (4) holds to rounding. ``None`` where not computed.
    stream : dict, optional
        The fast engine's streamed accumulators (:data:`STREAM_FIELDS`), taken on every
        step whatever was kept; :func:`gyroctl.simulation.run_metrics` turns them into
        the metrics. ``None`` from the python-control engine, whose metrics come from
        its full arrays.
    readout : numpy.ndarray, optional
        The streamed rate readout at the kept points, when asked for.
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
    applied_state: np.ndarray | None = None
    stream: dict | None = None
    readout: np.ndarray | None = None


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
    output_step: int = 1,
    transient: float = 1.0,
    surface_tolerance: float = 1.0,
    readout_window: int = 0,
    readout_model: np.ndarray | None = None,
    noise=None,
    sample_every: int = 0,
    delay: int = 0,
    quantisation=(0.0, 1.0, 0.0, 1.0),
    observer=None,
    rule: str = "euler",
) -> EngineRun:
    """Run one closed loop on the compiled engine.

    Everything but the kept points is streamed: the metrics' sums and peaks are taken
    on every step (:attr:`EngineRun.stream`), so the memory depends on the number of
    kept points, not on the length of the run.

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
    disturbance : numpy.ndarray or gyroctl.sources.SampleStream
        The disturbance samples [-], each held ``steps_per_sample`` steps: an
        ``(n_samples, 2)`` array with ``n_samples >= n_steps // steps_per_sample + 1``,
        or a stream (:meth:`gyroctl.sources.Disturbance.stream`) drawn a segment at a
        time.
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
        Record the controller states every this many steps (0: the final state only);
        the final state is always recorded.
    initial_controller_state, parameters : numpy.ndarray, optional
        Override the controller's initial state and parameter vector (of the same
        lengths).
    rate : numpy.ndarray, optional
        The rate vector of :meth:`gyroctl.sources.RateProfile.as_array`; default the
        plant's constant ``omega_z`` (``plant[6]``).
    output_step : int
        Keep the plant state, the control and the law's outputs every this many steps
        (and at the last point).
    transient : float
        Start of the steady-state window of the streamed metrics [-].
    surface_tolerance : float
        Band of the streamed reaching time [surface units].
    readout_window : int
        Steps in the window of the rate readout (:mod:`gyroctl.readout`), streamed;
        0 for none.
    readout_model : numpy.ndarray, optional
        The readout's nominal model (seven entries, ``DIMENSIONLESS_FIELDS`` order; the
        rate is not used); default ``plant``.
    noise : gyroctl.noise.NoiseStream, optional
        Per-step noise (:meth:`gyroctl.noise.NoiseModel.stream`): a force added to the
        disturbance, a drift of the rate the Coriolis coupling sees, and noise on the
        state the law measures. The kept ``disturbance`` is then the total force.
    sample_every : int
        0: the law is continuous (evaluated at every stage). ``N > 0``: sampled data,
        the law runs every ``N`` steps on the sampled state, its state advances by
        forward Euler at ``T = N h``, and ``u`` is held (zero-order hold).
    delay : int
        Samples between the law's computation and its output (0 or 1; the first
        held ``u`` is 0).
    quantisation : sequence of 4 floats
        ``[adc_bits, adc_full_scale, dac_bits, dac_full_scale]``: converters on the
        measured positions and on ``u`` (bits 0: none).
    observer : gyroctl.sampling.Observer, optional
        With positions only: the law sees the measured positions and the observer's
        velocities (:func:`gyroctl.sampling.observer_design`). Default: full state.
    rule : {"euler", "zoh"}
        How a sampled controller's state advances: forward Euler at the sample time,
        or its equations integrated by the step's method on its held inputs.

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
    stream = (disturbance if isinstance(disturbance, SampleStream)
              else SampleStream(np.asarray(disturbance, dtype=float)))
    output_step, decimate = int(output_step), int(decimate)
    nc = xc0.size
    names = list(controller.output_names)

    def index(prefix):
        wanted = (f"{prefix}[0]", f"{prefix}[1]")
        return np.array([names.index(w) if w in names else -1 for w in wanted],
                        dtype=np.int64)

    n_keep = n_steps // output_step + 2
    ylog = np.empty((n_keep, 4))
    ulog = np.empty((n_keep, 2))
    olog = np.empty((n_keep, len(names)))
    rolog = np.zeros(n_keep)
    tlog = np.empty(n_keep)
    xclog = np.empty(((n_steps // decimate if decimate > 0 else 0) + 2, nc))
    xq = np.zeros(nc)
    acc = np.zeros(N_STREAM)
    acc[_SOUT:_SOUT + 2] = -1.0  # no point outside the band yet
    fstate = np.zeros(3)
    status = np.zeros(7, dtype=np.int64)
    status[6] = sps = int(steps_per_sample)
    plant = np.ascontiguousarray(plant, dtype=float)
    if rate is None:
        rate = np.zeros(8)
        rate[1] = plant[6]  # code 0: constant
    rate = np.ascontiguousarray(rate, dtype=float)
    model = plant if readout_model is None else np.ascontiguousarray(readout_model, float)
    ring = np.zeros((max(int(readout_window), 1), 2))
    hold = np.zeros(4 + len(names) + 18)
    # The observer starts from the measured positions at rest (its prediction), the
    # differentiator from the initial positions.
    hold[4 + len(names):4 + len(names) + 2] = np.asarray(x0, dtype=float)[0:2]
    hold[4 + len(names) + 4:4 + len(names) + 6] = np.asarray(x0, dtype=float)[0:2]
    quant = np.ascontiguousarray(quantisation, dtype=float)
    obs_mode = 0 if observer is None else observer.mode
    obs = np.zeros(33) if observer is None else np.ascontiguousarray(observer.as_array())
    quarter = int(np.floor(0.75 * n_steps))
    x = np.array(x0, dtype=float)
    xc = xc0.copy()
    ref = np.ascontiguousarray(reference, dtype=float)
    # Segments of whole samples: the disturbance is drawn one segment at a time, so
    # that the memory does not grow with the run (only the kept points do).
    segment = max(_SEGMENT // sps, 1) * sps
    kept_samples = []
    for k0 in range(0, n_steps, segment):
        k1 = min(k0 + segment, n_steps)
        first = k0 // sps
        # The samples of steps k0 .. k1 - 1 and of the point k1 (the last kept one).
        chunk = stream.get(first, k1 // sps + 1)
        if noise is not None:
            # Per step: the held disturbance plus the noise (then one sample a step).
            steps = np.arange(k0, k1 + 1)
            extra = noise.get(k0, k1 + 1)
            extra[:, 0:2] += chunk[steps // sps - first]
            chunk, first = extra, k0
            status[6] = 1
        row0 = int(status[2])
        _run_kernel(
            controller.law, plant, rate, x, xc, p, ref, chunk, first, k0, k1,
            float(step), int(n_steps), METHODS[method], float(bound), output_step,
            decimate, quarter, float(transient), index("s"), index("gamma_hat"),
            float(surface_tolerance), int(readout_window), model, ring, ylog, ulog, olog,
            rolog, tlog, xclog, xq, acc, fstate, int(sample_every), int(delay), quant, hold,
            int(obs_mode), obs, int(rule == "zoh"), status,
        )
        rows_k = np.rint(tlog[row0:int(status[2])] / step).astype(np.int64)
        per = int(status[6])
        kept_samples.append(chunk[np.minimum(rows_k // per - first, chunk.shape[0] - 1), :2])
        if status[1] >= 0:
            break
    done, bad, rows, srows = (int(v) for v in status[:4])
    t = tlog[:rows].copy()
    if decimate > 0:
        ctimes = np.minimum(np.arange(srows) * decimate, done) * step
    else:
        ctimes = np.array([done * step])
    divergence = None
    if bad >= 0:
        state_names = ("q[0]", "q[1]", "dq[0]", "dq[1]", *controller.state_names)
        value = ylog[rows - 1, bad] if bad < 4 else xclog[srows - 1, bad - 4]
        limit = f"the bound |x| <= {bound:g}" if bad < 4 else "finite values"
        divergence = (f"diverged at t = {done * step:.6g}: {state_names[bad]} = "
                      f"{value:.6g} left {limit}")
    dist_t = np.vstack(kept_samples).T
    streamed = {name: acc[_OFF[name]:_OFF[name] + width].copy()
              for name, width in STREAM_FIELDS}
    streamed["quarter_state"] = xq
    streamed["step"] = float(step)
    streamed["final_time"] = done * step
    return EngineRun(
        t=t,
        plant_states=ylog[:rows].T.copy(),
        control=ulog[:rows].T.copy(),
        outputs=olog[:rows].T.copy(),
        controller_times=ctimes,
        controller_states=xclog[:srows].T.copy(),
        disturbance=np.ascontiguousarray(dist_t),
        diverged=bad >= 0,
        divergence=divergence,
        stream=streamed,
        readout=rolog[:rows].copy() if readout_window > 0 else None,
    )
