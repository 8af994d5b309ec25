"""SMC: conventional sliding-mode control, after Slotine and Li, a baseline.

Per axis ``s_i = e_i' + slope e_i``; the equivalent control from the nominal model
cancels ``Gamma_n(X) = -M_n q' - K_n q`` and the reference acceleration, and the
switching term ``eta sat(s_i / phi)`` (``phi = boundary_layer``; 0 is the sign
function) rejects the rest:

    u_i = qd_i'' - Gamma_n,i(X) - slope e_i' - eta sat(s_i / phi),

so that ``s_i' = (Gamma - Gamma_n + d)_i - eta sat(s_i / phi)``: ``s`` slides when
``eta`` exceeds the disturbance and the model error, and then ``e`` decays as
``exp(-slope t)``. J.-J. E. Slotine and W. Li, *Applied Nonlinear Control*,
Prentice Hall, 1991, Ch. 7. No controller state. Outputs: ``s[0:2]`` and the
switching term ``u_sw[0:2]``.
"""

from __future__ import annotations

import math

import numpy as np

from gyroctl._numba import helper, law
from gyroctl.errors import ParameterError
from gyroctl.laws.layout import Layout
from gyroctl.laws.registry import ControllerKind
from gyroctl.plant import gyroscope_acceleration

__all__ = ["KIND", "PARAMETERS", "saturation", "smc_law"]

PARAMETERS = Layout((("slope", 1), ("eta", 1), ("boundary_layer", 1), ("model", 7)))
"""The packed parameters: the gains, then the nominal model (``DIMENSIONLESS_FIELDS``)."""
_SLOPE, _ETA = PARAMETERS.offset("slope"), PARAMETERS.offset("eta")
_PHI, _M = PARAMETERS.offset("boundary_layer"), PARAMETERS.offset("model")


@helper
def saturation(s, phi):
    """``sat(s / phi)``, the sign function for ``phi = 0`` (with ``sign(0) = 0``).

    Parameters
    ----------
    s : float
        The surface [surface units].
    phi : float
        The boundary layer (>= 0) [surface units].

    Returns
    -------
    float
        In ``[-1, 1]``.
    """
    if phi > 0.0:
        return max(-1.0, min(1.0, s / phi))
    return 0.0 if s == 0.0 else math.copysign(1.0, s)


@law
def smc_law(t, xc, y, r, p, dxc, u, out):
    """SMC (Slotine and Li): equivalent control from the nominal model, ``eta sat(s/phi)``."""
    g0, g1 = gyroscope_acceleration(y[0], y[1], y[2], y[3], 0.0, 0.0, p[_M], p[_M + 1],
                                    p[_M + 2], p[_M + 3], p[_M + 4], p[_M + 5], p[_M + 6])
    slope, eta, phi = p[_SLOPE], p[_ETA], p[_PHI]
    for i in range(2):
        e = y[i] - r[i]
        de = y[2 + i] - r[2 + i]
        s = de + slope * e
        sat = saturation(s, phi)
        g = g0 if i == 0 else g1
        u[i] = r[4 + i] - g - slope * de - eta * sat
        out[i] = s
        out[2 + i] = eta * sat


class _SlidingModeKind(ControllerKind):
    """The registry entry of SMC."""

    def parameter_layout(self, design) -> Layout:
        """:data:`PARAMETERS`."""
        return PARAMETERS

    def state_layout(self, design) -> Layout:
        """No state."""
        return Layout(())

    def pack(self, design, *, nominal, x0, r0) -> np.ndarray:
        """The gains and the nominal model."""
        return PARAMETERS.pack({"slope": design.slope, "eta": design.eta,
                                "boundary_layer": design.boundary_layer,
                                "model": nominal.as_array()})

    def linear_controller(self, design, nominal, boundary_layer):
        """``u = M_n q' + K_n q - slope q' - (eta / phi)(q' + slope q)``, no state."""
        phi = design.boundary_layer if boundary_layer is None else boundary_layer
        if not phi > 0:
            raise ParameterError("boundary_layer", phi, "be > 0 to linearise eta sat(s / "
                                 "phi) (the sign function has no linearisation)")
        kappa = design.eta / float(phi)
        eye = np.eye(2)
        d = np.hstack([nominal.stiffness - kappa * design.slope * eye,
                       nominal.damping_coriolis() - (design.slope + kappa) * eye])
        return np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((2, 0)), d, ()


KIND = _SlidingModeKind(
    "smc", smc_law, ("s[0]", "s[1]", "u_sw[0]", "u_sw[1]"),
    linearisation="regulation about qd = 0; eta sat(s/phi) replaced by (eta/phi) s, "
                  "phi = boundary_layer; nominal model cancelled")
"""The registry entry of SMC."""
