"""Linear analysis of the sampled-data loop: zoh plant, Euler controller, observer, delay.

:func:`sampled_loop` builds the discrete-time counterpart of
:func:`gyroctl.analysis.linear_loop` for a ``[sampling]`` table
(:mod:`gyroctl.sampling`), at the sample time ``T``:

* the plant discretised with a zero-order hold (``control.sample_system``, ``zoh``):
  what it sees of a held ``u`` and a disturbance held over the sample;
* the linearised controller discretised by its own implementation rule: forward Euler
  at ``T`` (``xc+ = xc + T (A xc + B y)``, ``control.sample_system(..., 'euler')``), or
  with ``controller_rule = "zoh"`` its zero-order-hold equivalent (``'zoh'``);
* with positions only, the observer (the current estimator of the Kalman or Luenberger
  gain, or the differentiator) between the plant and the controller;
* ``delay`` samples of the output, as states ``u_a+ = u``.

:func:`analyze_sampled_loop` reports its stability (every pole inside the unit circle),
its disk margin at the plant input on a grid up to the Nyquist frequency ``pi / T``,
and its largest pole magnitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from gyroctl.analysis.linearisation import linear_controller
from gyroctl.analysis.margins import disk_margin
from gyroctl.laws.design import ControllerDesign, as_design
from gyroctl.parameters import as_dimensionless
from gyroctl.plant import gyroscope_statespace
from gyroctl.sampling import Sampling, observer_design

__all__ = ["SampledLoop", "analyze_sampled_loop", "sampled_loop"]


@dataclass(frozen=True)
class SampledLoop:
    """A linearised sampled-data loop (see the module docstring).

    Parameters
    ----------
    design : ControllerDesign
        The controller.
    sampling : Sampling
        The sample time, the measurement, the observer, the delay.
    period : float
        The sample time ``T`` [time units].
    closed_loop : control.StateSpace
        Discrete (``dt = T``): inputs ``d[0], d[1]``, outputs ``e[0], e[1]``.
    loop_transfer : control.StateSpace
        Discrete, broken at the plant input (2x2), ``S = (I + L)^-1``.
    """

    design: ControllerDesign
    sampling: Sampling
    period: float
    closed_loop: control.StateSpace
    loop_transfer: control.StateSpace

    @property
    def poles(self) -> np.ndarray:
        """Closed-loop poles in the z-plane."""
        return np.linalg.eigvals(self.closed_loop.A)

    @property
    def stable(self) -> bool:
        """Every pole strictly inside the unit circle (``|z| < 1 - 1e-12``)."""
        return bool(np.all(np.abs(self.poles) < 1.0 - 1e-12))


def sampled_loop(design: ControllerDesign | str, sampling: Sampling, plant=None, *,
                 boundary_layer: float | None = None) -> SampledLoop:
    """The linearised loop of a design as a sampled-data controller.

    Parameters
    ----------
    design : ControllerDesign or str
        The controller (its linearisation, :func:`gyroctl.analysis.linear_controller`).
    sampling : Sampling
        The sample time, the measurement and observer, the delay (the converters are
        not linear and are left out).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The true plant; default the design's nominal model.
    boundary_layer : float, optional
        ``phi`` of the linearised switching term [surface units].

    Returns
    -------
    SampledLoop

    Raises
    ------
    ParameterError
        As :func:`gyroctl.analysis.linear_controller` (no linearisation, hard
        switching), or for a sample time that is not positive.
    """
    design = as_design(design)
    p = design.nominal() if plant is None else as_dimensionless(plant)
    period = sampling.period(p)
    k = linear_controller(design, plant=p, boundary_layer=boundary_layer)
    kd = control.sample_system(k, period, method="euler" if sampling.controller_rule
                               == "euler" else "zoh")
    g = gyroscope_statespace(p)
    gd = control.sample_system(control.ss(g.A, g.B, g.C, g.D), period, method="zoh")
    phi, gam = np.asarray(gd.A), np.asarray(gd.B)  # inputs u (0:2), d (2:4)
    ak, bk, ck, dk = (np.asarray(m) for m in (kd.A, kd.B, kd.C, kd.D))
    nominal = design.nominal(p)
    obs = observer_design(sampling, nominal, period)
    c_q = np.hstack([np.eye(2), np.zeros((2, 2))])
    # The measurement block: y -> m (what the controller reads), with its own states.
    # m = Cm s + Dm [x; u_applied], s+ = Am s + Bm [x; u_applied].
    if obs.mode == 0:
        am, bm, cm, dm = (np.zeros((0, 0)), np.zeros((0, 6)), np.zeros((4, 0)),
                          np.hstack([np.eye(4), np.zeros((4, 2))]))
    elif obs.mode == 1:
        mg = obs.gain
        imc = np.eye(4) - mg @ c_q
        am = obs.ad @ imc
        # s = x_bar; x_hat = imc s + M q; s+ = Ad x_hat + Bd u_applied.
        bm = np.hstack([obs.ad @ mg @ c_q, obs.bd])
        sel = np.vstack([np.hstack([np.eye(2), np.zeros((2, 2))]),
                         np.zeros((2, 4))])
        cm = np.vstack([np.zeros((2, 4)), imc[2:4]])
        dm = np.hstack([sel + np.vstack([np.zeros((2, 4)), (mg @ c_q)[2:4]]),
                        np.zeros((4, 2))])
    else:
        a, t = obs.alpha, period
        # s = [v_prev, y_prev]; v = (1 - a) v_prev + (a / T)(q - y_prev); s+ = [v, q].
        am = np.block([[(1 - a) * np.eye(2), -(a / t) * np.eye(2)],
                       [np.zeros((2, 2)), np.zeros((2, 2))]])
        bm = np.vstack([np.hstack([(a / t) * np.eye(2), np.zeros((2, 4))]),
                        np.hstack([np.eye(2), np.zeros((2, 4))])])
        cm = np.vstack([np.zeros((2, 4)), np.hstack([(1 - a) * np.eye(2),
                                                     -(a / t) * np.eye(2)])])
        dm = np.vstack([np.hstack([np.eye(2), np.zeros((2, 4))]),
                        np.hstack([(a / t) * np.eye(2), np.zeros((2, 4))])])
    nd = 2 * sampling.delay
    n_p, n_m, n_k = 4, am.shape[0], ak.shape[0]
    if obs.mode == 1:
        assert not dm[:, 4:6].any()  # the estimator reads u only through its state
    # One discrete system of [x_p, s_m, x_k, z_delay], input w (plant input u_a), d:
    # u = Ck x_k + Dk m, m = Cm s + Dm [x; u_a]; u_a = z (delay) or u (no delay).
    # Build the open loop (u_a an input) first, then close u_a = u_out.
    # m = Cm s + Dm_x x + Dm_u u_a
    dmx, dmu = dm[:, 0:4], dm[:, 4:6]
    n = n_p + n_m + n_k + nd
    a_o = np.zeros((n, n))
    b_o = np.zeros((n, 4))  # [u_a, d]
    ip, im, ik, iz = 0, n_p, n_p + n_m, n_p + n_m + n_k
    a_o[ip:im, ip:im] = phi
    b_o[ip:im, :] = gam
    a_o[im:ik, ip:im] = bm[:, 0:4]
    a_o[im:ik, im:ik] = am
    # x_k+ = Ak x_k + Bk m
    a_o[ik:iz, ip:im] = bk @ dmx
    a_o[ik:iz, im:ik] = bk @ cm
    a_o[ik:iz, ik:iz] = ak
    b_o[ik:iz, 0:2] = bk @ dmu
    # u = Ck x_k + Dk m  (the controller's output)
    c_u = np.zeros((2, n))
    c_u[:, ip:im] = dk @ dmx
    c_u[:, im:ik] = dk @ cm
    c_u[:, ik:iz] = ck
    d_u = np.hstack([dk @ dmu, np.zeros((2, 2))])
    if nd:
        # z+ = u; the applied u_a is z.
        a_o[iz:, :] = c_u
        b_o[iz:, :] = d_u
        c_out = np.zeros((2, n))
        c_out[:, iz:] = np.eye(2)
        d_out = np.zeros((2, 4))
    else:
        c_out, d_out = c_u, d_u
    # The observer is fed the controller's own (delayed) output, not the plant input:
    # broken at the plant input, the loop keeps the observer's error dynamics (the
    # margins of an LQG loop, not of state feedback). (Its u feedthrough dm_u is 0.)
    a_o[im:ik, :] += bm[:, 4:6] @ c_out
    b_o[im:ik, :] += bm[:, 4:6] @ d_out
    loop = control.ss(a_o, b_o[:, 0:2], -c_out, -d_out[:, 0:2], period,
                      name=f"{design.kind}_sampled_loop")
    # Close u_a = u_out: u_a = c_out x + d_out[:, :2] u_a + d_out[:, 2:] d.
    inv = np.linalg.inv(np.eye(2) - d_out[:, 0:2])
    a_cl = a_o + b_o[:, 0:2] @ inv @ c_out
    b_cl = b_o[:, 2:4] + b_o[:, 0:2] @ inv @ d_out[:, 2:4]
    c_e = np.zeros((2, n))
    c_e[:, 0:2] = np.eye(2)
    closed = control.ss(a_cl, b_cl, c_e, np.zeros((2, 2)), period,
                        inputs=["d[0]", "d[1]"], outputs=["e[0]", "e[1]"],
                        name=f"{design.kind}_sampled_closed_loop")
    return SampledLoop(design, sampling, period, closed, loop)


def analyze_sampled_loop(loop: SampledLoop, *, points: int = 400) -> dict:
    """Stability, disk margin and the largest pole of a sampled loop.

    Parameters
    ----------
    loop : SampledLoop
        From :func:`sampled_loop`.
    points : int, optional
        Log-spaced frequencies from ``1e-2`` to the Nyquist frequency ``pi / T``
        [rad per time unit] (the margin is refined around its minimum).

    Returns
    -------
    dict
        ``stable``, ``max_pole_magnitude``, ``disk_margin`` (``None`` if unstable),
        ``disk_gain_margin_db``, ``disk_phase_margin_deg``, ``sample_time``.
    """
    poles = loop.poles
    out = {"sample_time": loop.period, "stable": loop.stable,
           "max_pole_magnitude": float(np.abs(poles).max()),
           "disk_margin": None, "disk_gain_margin_db": None, "disk_phase_margin_deg": None}
    if loop.stable:
        omega = np.geomspace(1e-2, 0.999 * np.pi / loop.period, points)
        dm = disk_margin(loop.loop_transfer, omega)
        alpha = float(dm.alpha)
        out["disk_margin"] = alpha
        if alpha < 2:
            out["disk_gain_margin_db"] = float(20 * np.log10((2 + alpha) / (2 - alpha)))
        out["disk_phase_margin_deg"] = float(np.degrees(2 * np.arctan(alpha / 2)))
    return out
