"""A toy controller kind, registered by the tests to show what adding a kind takes.

This file is the whole kind: its law and its registry entry. It reuses two existing
``[controller]`` keys as a PD law with nominal-model feedforward,

    u = qd'' - Gamma_n(X) - lambda1 e - c1 e',

so that with the true plant as the nominal model the error obeys
``e'' + c1 e' + lambda1 e = 0`` per axis (a closed form the tests check).
"""

import numpy as np

from gyroctl._numba import law
from gyroctl.laws.layout import Layout
from gyroctl.laws.registry import ControllerKind
from gyroctl.plant import gyroscope_acceleration

PARAMETERS = Layout((("lambda1", 1), ("c1", 1), ("model", 7)))
_L1, _C1, _M = PARAMETERS.offset("lambda1"), PARAMETERS.offset("c1"), PARAMETERS.offset("model")


@law
def toy_law(t, xc, y, r, p, dxc, u, out):
    """PD with nominal-model feedforward; states: the integrals of e; outputs: e."""
    g0, g1 = gyroscope_acceleration(y[0], y[1], y[2], y[3], 0.0, 0.0, p[_M], p[_M + 1],
                                    p[_M + 2], p[_M + 3], p[_M + 4], p[_M + 5], p[_M + 6])
    for i in range(2):
        e = y[i] - r[i]
        de = y[2 + i] - r[2 + i]
        g = g0 if i == 0 else g1
        u[i] = r[4 + i] - g - p[_L1] * e - p[_C1] * de
        dxc[i] = e
        out[i] = e


class ToyKind(ControllerKind):
    """The toy's registry entry."""

    def parameter_layout(self, design):
        return PARAMETERS

    def state_layout(self, design):
        return Layout((("int_e", 2),))

    def pack(self, design, *, nominal, x0, r0):
        return PARAMETERS.pack({"lambda1": design.lambda1, "c1": design.c1,
                                "model": nominal.as_array()})

    def linear_controller(self, design, nominal, boundary_layer):
        # u = M_n q' + K_n q - lambda1 q - c1 q' about a zero reference.
        eye = np.eye(2)
        d = np.hstack([nominal.stiffness - design.lambda1 * eye,
                       nominal.damping_coriolis() - design.c1 * eye])
        return (np.zeros((2, 2)), np.hstack([eye, np.zeros((2, 2))]), np.zeros((2, 2)), d,
                ("int_e[0]", "int_e[1]"))


KIND = ToyKind("toy", toy_law, ("e_toy[0]", "e_toy[1]"),
               linearisation="exact: the law is linear about a zero reference")
