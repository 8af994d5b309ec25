"""Adaptive SMC: sliding-mode control that estimates ``Omega_z`` online, with the
stiffness and damping, by composite adaptation.

The plant's dynamics are linear in seven parameters,
``theta = [d_xx, d_xy, d_yy, omega_x^2, omega_xy, omega_y^2, omega_z]``::

    (D + 2 Omega) q' + K q = Y(q, q') theta,
    Y = [[q0', q1', 0, q0, q1, 0, -2 q1'],
         [0, q0', q1', 0, q0, q1, 2 q0']].

The law (per axis ``s = e' + slope e``, ``e = q - qd``) is the certainty-equivalence
sliding mode

    u = Y(q, q') theta_hat + qd'' - slope e' - eta sat(s / phi),

so that ``s' = Y theta_tilde - eta sat(s / phi) + d`` with ``theta_tilde = theta_hat -
theta``. The estimate adapts from two errors (composite adaptation, Slotine and Li,
*Applied Nonlinear Control*, 1991, Ch. 8): the surface ``s`` and the prediction
error ``eps`` of the plant's equation filtered by ``H = a / (p + a)``. With ``u_f = H
u``, ``q_f = H q`` and ``v_f = H q'``, ``H q'' = a (q' - v_f)`` exactly, so

    u_f - a (q' - v_f) = W theta + H d,   W = Y(q_f, v_f),
    eps = W theta_hat - (u_f - a (q' - v_f))   (= W theta_tilde when d = 0),

and the least-squares gain ``P`` with bounded-gain forgetting (Slotine and Li, Ch. 8)
is

    theta_hat' = -P (Y^T s + W^T eps),
    P' = beta P - P W^T W P,   beta = beta0 max(0, 1 - ||P||_F / k0).

With ``V = s^T s / 2 + theta_tilde^T P^-1 theta_tilde / 2``, for a constant
``theta`` and ``d = 0``, ``V' = -eta s^T sat(s / phi) - |eps|^2 / 2 - (beta / 2)
theta_tilde^T P^-1 theta_tilde <= 0``. The two-frequency reference makes ``W``
persistently exciting, so ``P^-1`` stays bounded below and ``theta_tilde -> 0``
exponentially (docs/theory.md, "Online estimation of the rate"). In the line of
Park and Horowitz's adaptive control of MEMS gyroscopes and of Fei and Batur's
adaptive sliding mode (docs/theory.md cites both).

The estimate starts from the nominal model's damping and stiffness and from
``omega_z_hat(0) = 0``: the law uses no rate from its model. State: ``dtheta[0:7]``
(``theta_hat - theta_hat(0)``), ``P[0:49]`` (row-major, kept exactly symmetric), the
filters ``u_f[0:2]``, ``q_f[0:2]``, ``v_f[0:2]``. Outputs: ``s[0:2]`` and
``omega_z_hat``.
"""

from __future__ import annotations

import math

import numpy as np

from gyroctl._numba import helper, law
from gyroctl.laws.layout import Layout
from gyroctl.laws.registry import ControllerKind
from gyroctl.laws.smc import saturation

__all__ = ["KIND", "PARAMETERS", "STATE", "adaptive_smc_law", "regressor_entry"]

N_THETA = 7
"""Entries of ``theta``: ``d_xx, d_xy, d_yy, omega_x^2, omega_xy, omega_y^2, omega_z``."""

PARAMETERS = Layout((("slope", 1), ("eta", 1), ("boundary_layer", 1),
                     ("estimator_filter", 1), ("forgetting", 1), ("covariance_bound", 1),
                     ("theta0", N_THETA)))
"""The packed parameters: the gains, then ``theta_hat(0)`` (nominal D, K; rate 0)."""
STATE = Layout((("dtheta", N_THETA), ("P", N_THETA * N_THETA), ("u_f", 2), ("q_f", 2),
                ("v_f", 2)))
"""The controller state."""

_SLOPE, _ETA, _PHI = (PARAMETERS.offset(n) for n in ("slope", "eta", "boundary_layer"))
_A, _BETA, _K0 = (PARAMETERS.offset(n) for n in ("estimator_filter", "forgetting",
                                                 "covariance_bound"))
_TH0 = PARAMETERS.offset("theta0")
_DTH, _P = STATE.offset("dtheta"), STATE.offset("P")
_UF, _QF, _VF = STATE.offset("u_f"), STATE.offset("q_f"), STATE.offset("v_f")


@helper
def regressor_entry(row, j, q0, q1, v0, v1):
    """Entry ``(row, j)`` of ``Y(q, q')``, with ``Y theta = (D + 2 Omega) q' + K q``.

    Parameters
    ----------
    row : int
        Axis, 0 (x) or 1 (y).
    j : int
        Parameter index, 0 to 6 (``d_xx, d_xy, d_yy, omega_x^2, omega_xy, omega_y^2,
        omega_z``).
    q0, q1, v0, v1 : float
        Positions and velocities [-].

    Returns
    -------
    float
    """
    if row == 0:
        if j == 0:
            return v0
        if j == 1:
            return v1
        if j == 3:
            return q0
        if j == 4:
            return q1
        if j == 6:
            return -2.0 * v1
        return 0.0
    if j == 1:
        return v0
    if j == 2:
        return v1
    if j == 4:
        return q0
    if j == 5:
        return q1
    if j == 6:
        return 2.0 * v0
    return 0.0


@helper
def _pw(xc, i, row, qf0, qf1, vf0, vf1):
    """Entry ``(i, row)`` of ``P W^T``."""
    acc = 0.0
    for j in range(N_THETA):
        acc += xc[_P + N_THETA * i + j] * regressor_entry(row, j, qf0, qf1, vf0, vf1)
    return acc


@law
def adaptive_smc_law(t, xc, y, r, p, dxc, u, out):
    """Adaptive SMC: certainty-equivalence sliding mode, composite least-squares adaptation
    of ``theta = [D, K, omega_z]``."""
    slope, eta, phi = p[_SLOPE], p[_ETA], p[_PHI]
    a, beta0, k0 = p[_A], p[_BETA], p[_K0]
    q0, q1, v0, v1 = y[0], y[1], y[2], y[3]
    qf0, qf1, vf0, vf1 = xc[_QF], xc[_QF + 1], xc[_VF], xc[_VF + 1]
    # Prediction error eps = W theta_hat - (u_f - a (q' - v_f)), and the control.
    eps0 = -(xc[_UF] - a * (v0 - vf0))
    eps1 = -(xc[_UF + 1] - a * (v1 - vf1))
    yth0 = 0.0
    yth1 = 0.0
    for j in range(N_THETA):
        th = p[_TH0 + j] + xc[_DTH + j]
        yth0 += regressor_entry(0, j, q0, q1, v0, v1) * th
        yth1 += regressor_entry(1, j, q0, q1, v0, v1) * th
        eps0 += regressor_entry(0, j, qf0, qf1, vf0, vf1) * th
        eps1 += regressor_entry(1, j, qf0, qf1, vf0, vf1) * th
    s0 = 0.0
    s1 = 0.0
    for i in range(2):
        e = y[i] - r[i]
        de = y[2 + i] - r[2 + i]
        s = de + slope * e
        sat = saturation(s, phi)
        u[i] = (yth0 if i == 0 else yth1) + r[4 + i] - slope * de - eta * sat
        out[i] = s
        if i == 0:
            s0 = s
        else:
            s1 = s
    out[2] = p[_TH0 + 6] + xc[_DTH + 6]
    # theta_hat' = -P (Y^T s + W^T eps); the regression vector first.
    norm2 = 0.0
    for i in range(N_THETA * N_THETA):
        norm2 += xc[_P + i] * xc[_P + i]
    beta = beta0 * (1.0 - math.sqrt(norm2) / k0)
    if beta < 0.0:
        beta = 0.0
    for i in range(N_THETA):
        acc = 0.0
        for j in range(N_THETA):
            g = (regressor_entry(0, j, q0, q1, v0, v1) * s0
                 + regressor_entry(1, j, q0, q1, v0, v1) * s1
                 + regressor_entry(0, j, qf0, qf1, vf0, vf1) * eps0
                 + regressor_entry(1, j, qf0, qf1, vf0, vf1) * eps1)
            acc += xc[_P + N_THETA * i + j] * g
        dxc[_DTH + i] = -acc
    # P' = beta P - (P W^T)(P W^T)^T: the same products for (i, j) and (j, i), so P
    # stays exactly symmetric.
    for i in range(N_THETA):
        a0 = _pw(xc, i, 0, qf0, qf1, vf0, vf1)
        a1 = _pw(xc, i, 1, qf0, qf1, vf0, vf1)
        for j in range(i, N_THETA):
            b0 = _pw(xc, j, 0, qf0, qf1, vf0, vf1)
            b1 = _pw(xc, j, 1, qf0, qf1, vf0, vf1)
            d = beta * xc[_P + N_THETA * i + j] - (a0 * b0 + a1 * b1)
            dxc[_P + N_THETA * i + j] = d
            dxc[_P + N_THETA * j + i] = d
    for i in range(2):
        dxc[_UF + i] = a * (u[i] - xc[_UF + i])
        dxc[_QF + i] = a * (y[i] - xc[_QF + i])
        dxc[_VF + i] = a * (y[2 + i] - xc[_VF + i])


class _AdaptiveSMCKind(ControllerKind):
    """The registry entry of the adaptive SMC."""

    def parameter_layout(self, design) -> Layout:
        """:data:`PARAMETERS`."""
        return PARAMETERS

    def state_layout(self, design) -> Layout:
        """:data:`STATE`."""
        return STATE

    def pack(self, design, *, nominal, x0, r0) -> np.ndarray:
        """The gains and ``theta_hat(0)``: the nominal damping and stiffness, rate 0."""
        theta0 = np.array([nominal.d_xx, nominal.d_xy, nominal.d_yy, nominal.omega_x_sq,
                           nominal.omega_xy, nominal.omega_y_sq, 0.0])
        return PARAMETERS.pack({
            "slope": design.slope, "eta": design.eta,
            "boundary_layer": design.boundary_layer,
            "estimator_filter": design.estimator_filter, "forgetting": design.forgetting,
            "covariance_bound": design.covariance_bound, "theta0": theta0})

    def initial_state(self, design) -> np.ndarray:
        """``dtheta = 0``, ``P = covariance0 I``, filters at zero."""
        x = np.zeros(STATE.size)
        x[STATE.slice("P")] = design.covariance0 * np.eye(N_THETA).ravel()
        return x

    def linear_controller(self, design, nominal, boundary_layer):
        """The converged law: SMC's linearisation with ``theta_hat = theta`` frozen.

        About ``q = 0`` the regressor ``Y(0, 0)`` vanishes, so to first order the
        control does not depend on the estimate's states; frozen at its converged value
        (the nominal model, rate included) the law is the SMC's equivalent control
        (:mod:`gyroctl.laws.smc`).
        """
        from gyroctl.laws.smc import KIND as SMC

        return SMC.linear_controller(design, nominal, boundary_layer)


KIND = _AdaptiveSMCKind(
    "adaptive_smc", adaptive_smc_law, ("s[0]", "s[1]", "omega_z_hat"),
    linearisation="regulation about qd = 0 with the estimate frozen at its converged "
                  "value theta_hat = theta (the nominal model, rate included); eta "
                  "sat(s/phi) replaced by (eta/phi) s, phi = boundary_layer")
"""The registry entry of the adaptive SMC."""
