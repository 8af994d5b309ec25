"""PID: computed-torque PID per axis with a filtered derivative, a baseline.

The nominal model's terms and the reference acceleration are fed forward, and a PID
acts on the tracking error ``e = q - qd``:

    u_i = qd_i'' - Gamma_n,i(X) - (kp e_i + ki int(e_i) + kd D_i),
    D_i = (e_i - z_i) / Tf,  z_i' = (e_i - z_i) / Tf,

with ``Gamma_n(X) = -M_n q' - K_n q``, ``Tf = derivative_filter`` and ``D_i`` the
derivative of ``e_i`` through the first-order filter ``s / (Tf s + 1)``. With the
nominal model equal to the plant, ``e'' + kd e' + kp e + ki int(e) = d`` (``Tf -> 0``):
the default gains put its three poles at ``-a``, ``a = 20``: ``kd = 3 a``,
``kp = 3 a^2``, ``ki = a^3`` (K. J. Astrom and R. M. Murray, *Feedback Systems*,
2nd ed., Princeton, 2021, Ch. 11). Controller state: ``int_e[0:2]``, then the
filter states ``z[0:2]``. Outputs: the feedback ``u_fb[0:2]``.
"""

from __future__ import annotations

import numpy as np

from gyroctl._numba import law
from gyroctl.laws.layout import Layout
from gyroctl.laws.registry import ControllerKind
from gyroctl.plant import gyroscope_acceleration

__all__ = ["KIND", "PARAMETERS", "pid_law"]

PARAMETERS = Layout((("kp", 1), ("ki", 1), ("kd", 1), ("derivative_filter", 1),
                     ("model", 7)))
"""The packed parameters: the gains, then the nominal model (``DIMENSIONLESS_FIELDS``)."""
_KP, _KI, _KD = PARAMETERS.offset("kp"), PARAMETERS.offset("ki"), PARAMETERS.offset("kd")
_TF, _M = PARAMETERS.offset("derivative_filter"), PARAMETERS.offset("model")
STATES = Layout((("int_e", 2), ("z", 2)))
"""The controller state: the integrals of ``e``, then the derivative filter's states."""
_Z = STATES.offset("z")


@law
def pid_law(t, xc, y, r, p, dxc, u, out):
    """Computed-torque PID with a filtered derivative."""
    g0, g1 = gyroscope_acceleration(y[0], y[1], y[2], y[3], 0.0, 0.0, p[_M], p[_M + 1],
                                    p[_M + 2], p[_M + 3], p[_M + 4], p[_M + 5], p[_M + 6])
    tf = p[_TF]
    for i in range(2):
        e = y[i] - r[i]
        deriv = (e - xc[_Z + i]) / tf
        fb = -(p[_KP] * e + p[_KI] * xc[i] + p[_KD] * deriv)
        g = g0 if i == 0 else g1
        u[i] = r[4 + i] - g + fb
        dxc[i] = e
        dxc[_Z + i] = deriv
        out[i] = fb


class _PIDKind(ControllerKind):
    """The registry entry of PID."""

    def parameter_layout(self, design) -> Layout:
        """:data:`PARAMETERS`."""
        return PARAMETERS

    def state_layout(self, design) -> Layout:
        """:data:`STATES`."""
        return STATES

    def pack(self, design, *, nominal, x0, r0) -> np.ndarray:
        """The gains and the nominal model."""
        return PARAMETERS.pack({"kp": design.kp, "ki": design.ki, "kd": design.kd,
                                "derivative_filter": design.derivative_filter,
                                "model": nominal.as_array()})

    def initial_state(self, design) -> np.ndarray:
        """Zero integrals; the filter starts at ``e(0)``, zero from rest on the paper's
        reference (``qd(0) = 0``), so that the derivative starts at 0."""
        return np.zeros(STATES.size)

    def linear_controller(self, design, nominal, boundary_layer):
        """The law is linear about a zero reference: states ``int_e``, ``z``."""
        eye, zero = np.eye(2), np.zeros((2, 2))
        tf = design.derivative_filter
        a = np.block([[zero, zero], [zero, -eye / tf]])
        b = np.block([[eye, zero], [eye / tf, zero]])
        c = np.hstack([-design.ki * eye, design.kd / tf * eye])
        d = np.hstack([nominal.stiffness - (design.kp + design.kd / tf) * eye,
                       nominal.damping_coriolis()])
        return a, b, c, d, STATES.signal_names()


KIND = _PIDKind("pid", pid_law, ("u_fb[0]", "u_fb[1]"),
               linearisation="exact: the law is linear about a zero reference")
"""The registry entry of PID."""
