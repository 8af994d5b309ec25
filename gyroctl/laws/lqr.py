"""LQR: an LQ servo with integral action on the nominal model, a baseline.

With the reference fed forward through the nominal model,
``u_ff = qd'' + M_n qd' + K_n qd``, the error of the nominal plant obeys
``e'' + M_n e' + K_n e = u_fb + d``. Augmented with the integral of the error, the
state ``x = [int(e), e, e']`` (six entries) has

    A = [[0, I, 0], [0, 0, I], [0, -K_n, -M_n]],  B = [0; 0; I],

and ``u_fb = -K x``, ``K = R^-1 B' P`` with ``P`` the stabilising solution of the
algebraic Riccati equation for ``Q = diag(q_weights)`` on each axis and
``R = r_weight I`` (B. D. O. Anderson and J. B. Moore, *Optimal Control: Linear
Quadratic Methods*, Prentice Hall, 1990, Ch. 3). ``P`` comes from
:func:`scipy.linalg.solve_continuous_are`: on this model, whose weights span eight
decades, :func:`control.lqr` (slycot's SB02MD) leaves a relative Riccati residual of
8e-3 and a gain 2 % off, scipy's solver 2e-14. The default weights put the
closed-loop poles between -8.5 and -19.4 for the paper's device. Controller state:
``int_e[0:2]``. Outputs: ``u_fb[0:2]``.
"""

from __future__ import annotations

import numpy as np

from gyroctl._numba import law
from gyroctl.laws.layout import Layout
from gyroctl.laws.registry import ControllerKind

__all__ = ["KIND", "PARAMETERS", "lqr_gain", "lqr_law"]

PARAMETERS = Layout((("gain", 12), ("model", 7)))
"""The packed parameters: the LQR gain row-major (2 x 6, over ``[int(e), e, e']``),
then the nominal model (``DIMENSIONLESS_FIELDS``)."""
_K, _M = PARAMETERS.offset("gain"), PARAMETERS.offset("model")


def lqr_gain(design, nominal) -> np.ndarray:
    """The LQ servo gain ``K`` (2 x 6) of a design on a nominal model.

    Parameters
    ----------
    design : ControllerDesign
        Gives ``q_weights`` and ``r_weight``.
    nominal : DimensionlessParameters
        The nominal model.

    Returns
    -------
    numpy.ndarray
        ``u_fb = -K [int(e), e, e']``.
    """
    from scipy.linalg import solve_continuous_are

    eye, zero = np.eye(2), np.zeros((2, 2))
    a = np.block([[zero, eye, zero], [zero, zero, eye],
                  [zero, -nominal.stiffness, -nominal.damping_coriolis()]])
    b = np.vstack([zero, zero, eye])
    q = np.diag(np.repeat(np.asarray(design.q_weights, dtype=float), 2))
    riccati = solve_continuous_are(a, b, q, design.r_weight * eye)
    return b.T @ riccati / design.r_weight


@law
def lqr_law(t, xc, y, r, p, dxc, u, out):
    """LQ servo: reference feedforward through the nominal model, ``-K [int(e), e, e']``."""
    m = _M
    wx2, wy2, wxy, dxx, dyy, dxy, wz = (p[m], p[m + 1], p[m + 2], p[m + 3], p[m + 4],
                                        p[m + 5], p[m + 6])
    # u_ff = qd'' + (D + 2 Omega) qd' + K qd, Omega = [[0, -wz], [wz, 0]] (Eq. (4)).
    ff0 = r[4] + dxx * r[2] + (dxy - 2.0 * wz) * r[3] + wx2 * r[0] + wxy * r[1]
    ff1 = r[5] + (dxy + 2.0 * wz) * r[2] + dyy * r[3] + wxy * r[0] + wy2 * r[1]
    x0, x1 = xc[0], xc[1]
    x2, x3 = y[0] - r[0], y[1] - r[1]
    x4, x5 = y[2] - r[2], y[3] - r[3]
    for i in range(2):
        k = _K + 6 * i
        fb = -(p[k] * x0 + p[k + 1] * x1 + p[k + 2] * x2 + p[k + 3] * x3 + p[k + 4] * x4
               + p[k + 5] * x5)
        u[i] = (ff0 if i == 0 else ff1) + fb
        out[i] = fb
    dxc[0] = x2
    dxc[1] = x3


class _LQRKind(ControllerKind):
    """The registry entry of LQR."""

    def parameter_layout(self, design) -> Layout:
        """:data:`PARAMETERS`."""
        return PARAMETERS

    def state_layout(self, design) -> Layout:
        """``int_e[0:2]``."""
        return Layout((("int_e", 2),))

    def pack(self, design, *, nominal, x0, r0) -> np.ndarray:
        """The gain of :func:`lqr_gain` and the nominal model."""
        return PARAMETERS.pack({"gain": lqr_gain(design, nominal).ravel(),
                                "model": nominal.as_array()})

    def linear_controller(self, design, nominal, boundary_layer):
        """``u = -K [int(q), q, q']`` about a zero reference (the feedforward is 0)."""
        gain = lqr_gain(design, nominal)
        eye = np.eye(2)
        return (np.zeros((2, 2)), np.hstack([eye, np.zeros((2, 2))]), -gain[:, 0:2],
                -gain[:, 2:6], ("int_e[0]", "int_e[1]"))


KIND = _LQRKind("lqr", lqr_law, ("u_fb[0]", "u_fb[1]"),
               linearisation="exact: the law is linear about a zero reference")
"""The registry entry of LQR."""
