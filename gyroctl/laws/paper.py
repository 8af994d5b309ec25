"""The building blocks of the paper's three controllers (Chu, Fei and Hou, 2019).

BPIDGSMC, NBPIDGSMC and NBPIDGSMFC share the sliding surface, the control law with
its algebraic loop solved, and the layouts of their vectors; they differ in the
estimate of ``Gamma(X)`` (nominal model or RBF network) and in the switching term
(fixed or adaptive fuzzy). This module writes each block once, compiled by numba;
the three law modules (:mod:`gyroctl.laws.bpidgsmc`, :mod:`gyroctl.laws.nbpidgsmc`,
:mod:`gyroctl.laws.nbpidgsmfc`) assemble them.

Equations (see the docs page "Theory and departures from the paper"), with
``e1 = q - qd``, ``e2 = e1' + c1 e1`` (Eq. (11)-(12)) and ``f = f0 exp(-k t)``:

* surface, Eq. (17): ``S = e2 + e1' + lambda1 e1 + lambda2 int(e1) - f
  = 2 e1' + (c1 + lambda1) e1 + lambda2 int(e1) - f``;
* control, Eq. (21)/(28)/(39) with the algebraic loop in ``e1''`` solved in closed
  form (the measured ``e1''`` replaced by its model ``Gamma_hat + u - qd''``)::

      u = -Gamma_hat + qd'' - [(c1 + lambda1) e1' + lambda2 e1 - f'
                               + S e1'e2 / (|S|^2 + delta^2) + u_sw] / 2

  so that ``S' = 2 (Gamma - Gamma_hat + d) - S e1'e2 / (|S|^2 + delta^2) - u_sw``;
* switching: ``u_sw = rho S / max(|S|, phi)`` (``phi = 0``: the paper's hard
  ``rho S / |S|``), or the adaptive fuzzy ``h_hat(S)`` of Eq. (37)-(38);
* ``Gamma_hat``: the model ``-M q' - K q`` (BPIDGSMC, Eq. (21)) or the RBF network
  ``W_hat' phi(z)`` of Eq. (26);
* adaptive laws: ``W_hat' = F phi(z) S'`` (Eq. (34)), ``theta_hat_i' = gamma psi_i(S_i)
  S_i`` (Eq. (46)), and ``int(e1)' = e1``.

Vector layouts (:class:`~gyroctl.laws.layout.Layout`, offsets derived, never typed):

* parameters :data:`PARAMETERS`, then the ``g`` grid values of the RBF axis;
* controller state: ``int_e`` (2), the RBF weights ``w_hat`` (``2 L``: feature ``j``
  for axis ``i`` at ``2 j + i``, nodes in the order of
  ``itertools.product(grid, repeat=4)``, then the linear features), the fuzzy
  parameters ``theta_hat`` (6: axis ``i``, membership ``m`` of NM, ZO, PM at
  ``3 i + m``). The offsets of ``w_hat`` and ``theta_hat`` are packed into ``p``.

Outputs: ``s[0:2]`` the surface ``S``, ``gamma_hat[0:2]`` the estimate,
``u_sw[0:2]`` the switching term.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from gyroctl._numba import helper
from gyroctl.errors import ParameterError
from gyroctl.laws.layout import Layout
from gyroctl.laws.registry import ControllerKind
from gyroctl.plant import gyroscope_acceleration

__all__ = [
    "OUTPUT_NAMES",
    "PARAMETERS",
    "PaperKind",
    "fuzzy_reach",
    "global_offset",
    "rbf_centres",
    "switching_slope",
]

PARAMETERS = Layout((
    ("c1", 1), ("lambda1", 1), ("lambda2", 1), ("k", 1), ("f0", 2), ("rho", 1),
    ("delta", 1), ("boundary_layer", 1), ("F", 1), ("gamma", 1), ("model", 7),
    ("rbf_input", 1), ("rbf_grid", 1), ("rbf_linear", 1), ("rbf_width", 1),
    ("rbf_scale", 4), ("fuzzy_normalised", 1), ("fuzzy_width", 1), ("fuzzy_centres", 3),
    ("xc_w_hat", 1), ("xc_theta_hat", 1),
))
"""The fixed part of the packed parameter vector; the RBF axis (``rbf_grid`` values)
follows it. ``model`` is the nominal model in ``DIMENSIONLESS_FIELDS`` order,
``rbf_grid`` is 0 for a kind without a network, ``xc_*`` are state offsets."""

# Offsets for the compiled code (numba freezes module globals as constants).
P_C1 = PARAMETERS.offset("c1")
P_LAMBDA1 = PARAMETERS.offset("lambda1")
P_LAMBDA2 = PARAMETERS.offset("lambda2")
P_K = PARAMETERS.offset("k")
P_F0 = PARAMETERS.offset("f0")
P_RHO = PARAMETERS.offset("rho")
P_DELTA = PARAMETERS.offset("delta")
P_PHI = PARAMETERS.offset("boundary_layer")
P_F = PARAMETERS.offset("F")
P_GAMMA = PARAMETERS.offset("gamma")
P_MODEL = PARAMETERS.offset("model")
P_RBF_INPUT = PARAMETERS.offset("rbf_input")
P_RBF_GRID = PARAMETERS.offset("rbf_grid")
P_RBF_LINEAR = PARAMETERS.offset("rbf_linear")
P_RBF_WIDTH = PARAMETERS.offset("rbf_width")
P_RBF_SCALE = PARAMETERS.offset("rbf_scale")
P_FUZZY_NORMALISED = PARAMETERS.offset("fuzzy_normalised")
P_FUZZY_WIDTH = PARAMETERS.offset("fuzzy_width")
P_FUZZY_CENTRES = PARAMETERS.offset("fuzzy_centres")
P_XC_W_HAT = PARAMETERS.offset("xc_w_hat")
P_XC_THETA_HAT = PARAMETERS.offset("xc_theta_hat")
P_RBF_AXIS = PARAMETERS.size

OUTPUT_NAMES = ("s[0]", "s[1]", "gamma_hat[0]", "gamma_hat[1]", "u_sw[0]", "u_sw[1]")
"""Outputs of the paper's laws besides ``u``: the surface, the estimate, the switching."""

_LINEAR_COMMON = ("regulation about qd = 0 (e = q); global term f = 0 (exogenous, "
                  "decaying); singular term S e1'e2/(|S|^2+delta^2) dropped (cubic); ")
_LINEAR_FIXED = ("switching rho S/max(|S|,phi) replaced by rho S/phi, "
                 "phi = boundary_layer; ")
_LINEAR_FUZZY = ("fuzzy term theta'psi(S) linearised at S = 0 with theta_hat frozen at "
                 "theta0 (slope d(theta0'psi)/dS at 0); ")
_LINEAR_MODEL = "Gamma_hat = -M_n q' - K_n q with the nominal model"
_LINEAR_RBF = "RBF weights frozen at W_hat(0) = 0, so Gamma_hat = 0"


# -- compiled blocks ---------------------------------------------------------------------

@helper
def surface(t, xc, y, r, p):
    """Tracking errors, the global term and the sliding surface (17).

    Parameters
    ----------
    t : float
        Time [-].
    xc : numpy.ndarray
        Controller state; ``xc[0:2]`` are the integrals of ``e1`` [-].
    y : numpy.ndarray
        Plant state ``[q0, q1, dq0, dq1]`` [-].
    r : numpy.ndarray
        Reference ``[qd0, qd1, dqd0, dqd1, ddqd0, ddqd1]`` [-].
    p : numpy.ndarray
        Packed parameters (:data:`PARAMETERS`).

    Returns
    -------
    tuple of float
        ``(e0, e1, de0, de1, f0, f1, s0, s1, e1e2)``: the errors ``e1`` and ``e1'`` per
        axis, the global term ``f``, the surface ``S`` and the product ``e1' e2``.
    """
    c1 = p[P_C1]
    gain = c1 + p[P_LAMBDA1]
    decay = math.exp(-p[P_K] * t)
    e0 = y[0] - r[0]
    e1 = y[1] - r[1]
    de0 = y[2] - r[2]
    de1 = y[3] - r[3]
    f0 = p[P_F0] * decay
    f1 = p[P_F0 + 1] * decay
    s0 = 2.0 * de0 + gain * e0 + p[P_LAMBDA2] * xc[0] - f0
    s1 = 2.0 * de1 + gain * e1 + p[P_LAMBDA2] * xc[1] - f1
    e1e2 = e0 * (de0 + c1 * e0) + e1 * (de1 + c1 * e1)
    return e0, e1, de0, de1, f0, f1, s0, s1, e1e2


@helper
def fixed_switching(s0, s1, p):
    """rho S / max(|S|, phi): the hard switching of (21) when phi = 0.

    Parameters
    ----------
    s0, s1 : float
        The surface ``S`` per axis [surface units].
    p : numpy.ndarray
        Packed parameters (``rho``, ``boundary_layer``).

    Returns
    -------
    tuple of float
        ``u_sw`` per axis [force units]; zero at ``S = 0`` with ``phi = 0``.
    """
    norm = math.sqrt(s0 * s0 + s1 * s1)
    den = max(norm, p[P_PHI])
    if den == 0.0:
        return 0.0, 0.0
    return p[P_RHO] * s0 / den, p[P_RHO] * s1 / den


@helper
def model_gamma(y, p):
    """Gamma(X) = -M q' - K q with the nominal model (Eq. (8)).

    Parameters
    ----------
    y : numpy.ndarray
        Plant state ``[q0, q1, dq0, dq1]`` [-].
    p : numpy.ndarray
        Packed parameters (the nominal ``model``).

    Returns
    -------
    tuple of float
        ``Gamma_hat`` per axis [force units].
    """
    m = P_MODEL
    return gyroscope_acceleration(
        y[0], y[1], y[2], y[3], 0.0, 0.0,
        p[m], p[m + 1], p[m + 2], p[m + 3], p[m + 4], p[m + 5], p[m + 6],
    )


@helper
def rbf_estimate(xc, y, r, p, s0, s1, dxc):
    """RBF estimate W_hat' phi(z) (26) and the weight law W_hat' = F phi S' (34).

    The Gaussian nodes sit on a tensor grid, so each
    ``phi_j = exp(-|z - c_j|^2 / sigma^2)`` is the product of four one-dimensional
    factors: ``4 g`` exponentials per call instead of ``g^4``.

    Parameters
    ----------
    xc : numpy.ndarray
        Controller state (the weights ``w_hat`` at ``p``'s ``xc_w_hat`` offset).
    y : numpy.ndarray
        Plant state ``[q0, q1, dq0, dq1]`` [-].
    r : numpy.ndarray
        Reference ``[qd0, qd1, dqd0, dqd1, ddqd0, ddqd1]`` [-].
    p : numpy.ndarray
        Packed parameters (the RBF block and the RBF axis).
    s0, s1 : float
        The surface ``S`` per axis [surface units].
    dxc : numpy.ndarray
        State derivative; the weights' derivatives are written into it.

    Returns
    -------
    tuple of float
        ``Gamma_hat`` per axis [force units]; ``(0, 0)`` without a network.
    """
    g = int(p[P_RBF_GRID])
    if g == 0:
        return 0.0, 0.0
    if p[P_RBF_INPUT] < 0.5:
        z0, z1, z2, z3 = y[0], y[1], y[2], y[3]
    else:
        z0, z1, z2, z3 = y[0] - r[0], y[1] - r[1], y[2] - r[2], y[3] - r[3]
    z0 /= p[P_RBF_SCALE]
    z1 /= p[P_RBF_SCALE + 1]
    z2 /= p[P_RBF_SCALE + 2]
    z3 /= p[P_RBF_SCALE + 3]
    inv_w2 = 1.0 / (p[P_RBF_WIDTH] * p[P_RBF_WIDTH])
    fac = np.empty(4 * g)
    for a in range(g):
        c = p[P_RBF_AXIS + a]
        fac[a] = math.exp(-((z0 - c) ** 2) * inv_w2)
        fac[g + a] = math.exp(-((z1 - c) ** 2) * inv_w2)
        fac[2 * g + a] = math.exp(-((z2 - c) ** 2) * inv_w2)
        fac[3 * g + a] = math.exp(-((z3 - c) ** 2) * inv_w2)
    rate = p[P_F]
    g0 = 0.0
    g1 = 0.0
    w = int(p[P_XC_W_HAT])
    for i0 in range(g):
        f0 = fac[i0]
        for i1 in range(g):
            f01 = f0 * fac[g + i1]
            for i2 in range(g):
                f012 = f01 * fac[2 * g + i2]
                for i3 in range(g):
                    phi = f012 * fac[3 * g + i3]
                    g0 += xc[w] * phi
                    g1 += xc[w + 1] * phi
                    dxc[w] = rate * phi * s0
                    dxc[w + 1] = rate * phi * s1
                    w += 2
    if p[P_RBF_LINEAR] > 0.5:
        for phi in (z0, z1, z2, z3):
            g0 += xc[w] * phi
            g1 += xc[w + 1] * phi
            dxc[w] = rate * phi * s0
            dxc[w + 1] = rate * phi * s1
            w += 2
    return g0, g1


@helper
def fuzzy_switching(xc, p, s, axis, dxc):
    """Fuzzy switching h_hat_i = theta_hat_i' psi_i(S_i) (37)-(38), and the law (46).

    The normalised basis is computed with the largest exponent subtracted, so that it
    tends to (1, 0, 0) or (0, 0, 1) far from the centres instead of 0 / 0 when all
    three Gaussians underflow (|S| > about 146 for the paper's memberships).

    Parameters
    ----------
    xc : numpy.ndarray
        Controller state (``theta_hat`` at ``p``'s ``xc_theta_hat`` offset).
    p : numpy.ndarray
        Packed parameters (the fuzzy block, ``gamma``).
    s : float
        The surface ``S_i`` of this axis [surface units].
    axis : int
        The axis ``i`` (0 or 1).
    dxc : numpy.ndarray
        State derivative; this axis' ``theta_hat_i'`` is written into it.

    Returns
    -------
    float
        ``h_hat_i(S_i)`` [force units].
    """
    offset = int(p[P_XC_THETA_HAT]) + 3 * axis
    width = p[P_FUZZY_WIDTH]
    c = P_FUZZY_CENTRES
    a0 = -(((s - p[c]) / width) ** 2)
    a1 = -(((s - p[c + 1]) / width) ** 2)
    a2 = -(((s - p[c + 2]) / width) ** 2)
    if p[P_FUZZY_NORMALISED] > 0.5:
        top = max(a0, a1, a2)
        mu0 = math.exp(a0 - top)
        mu1 = math.exp(a1 - top)
        mu2 = math.exp(a2 - top)
        total = mu0 + mu1 + mu2  # >= 1: the largest term is exp(0)
    else:
        mu0 = math.exp(a0)
        mu1 = math.exp(a1)
        mu2 = math.exp(a2)
        total = 1.0
    psi0 = mu0 / total
    psi1 = mu1 / total
    psi2 = mu2 / total
    rate = p[P_GAMMA] * s
    dxc[offset] = rate * psi0
    dxc[offset + 1] = rate * psi1
    dxc[offset + 2] = rate * psi2
    return xc[offset] * psi0 + xc[offset + 1] * psi1 + xc[offset + 2] * psi2


@helper
def finish(p, r, e0, e1, de0, de1, f0, f1, s0, s1, e1e2, g0, g1, sw0, sw1, dxc, u, out):
    """The control law with the algebraic loop solved; integrals; outputs.

    Parameters
    ----------
    p : numpy.ndarray
        Packed parameters.
    r : numpy.ndarray
        Reference ``[qd0, qd1, dqd0, dqd1, ddqd0, ddqd1]`` [-].
    e0, e1, de0, de1, f0, f1, s0, s1, e1e2 : float
        From :func:`surface`.
    g0, g1 : float
        The estimate ``Gamma_hat`` per axis [force units].
    sw0, sw1 : float
        The switching term ``u_sw`` per axis [force units].
    dxc : numpy.ndarray
        State derivative; the integrals' derivatives ``e1`` are written into it.
    u : numpy.ndarray
        The control force (2) [force units], written.
    out : numpy.ndarray
        The outputs :data:`OUTPUT_NAMES`, written.
    """
    gain = p[P_C1] + p[P_LAMBDA1]
    l2 = p[P_LAMBDA2]
    k = p[P_K]
    delta = p[P_DELTA]
    sing = e1e2 / (s0 * s0 + s1 * s1 + delta * delta)
    # -f' = +k f for f = f0 exp(-k t).
    u[0] = -g0 + r[4] - 0.5 * (gain * de0 + l2 * e0 + k * f0 + s0 * sing + sw0)
    u[1] = -g1 + r[5] - 0.5 * (gain * de1 + l2 * e1 + k * f1 + s1 * sing + sw1)
    dxc[0] = e0
    dxc[1] = e1
    out[0] = s0
    out[1] = s1
    out[2] = g0
    out[3] = g1
    out[4] = sw0
    out[5] = sw1


# -- design-side helpers (numpy) -----------------------------------------------------------

def global_offset(design, x0, r0) -> tuple[float, float]:
    """The offset ``f0`` of the global term that puts the initial state on the surface.

    ``f0 = e2(0) + e1'(0) + lambda1 e1(0) = 2 e1'(0) + (c1 + lambda1) e1(0)`` (the
    integral is zero at ``t = 0``), so that ``S(0) = 0`` (docs, "Theory", the global
    term).

    Parameters
    ----------
    design : ControllerDesign
        Gives ``c1`` and ``lambda1``.
    x0 : array_like
        Initial plant state ``[q0, q1, dq0, dq1]`` [-].
    r0 : array_like
        Reference at ``t = 0``, ``[qd0, qd1, dqd0, dqd1, ...]`` [-].

    Returns
    -------
    tuple of 2 floats
        ``(f0_x, f0_y)`` [surface units].
    """
    x0 = np.asarray(x0, dtype=float)
    r0 = np.asarray(r0, dtype=float)
    gain = design.c1 + design.lambda1
    e = x0[0:2] - r0[0:2]
    de = x0[2:4] - r0[2:4]
    f0 = 2.0 * de + gain * e
    return float(f0[0]), float(f0[1])


def _rbf_axis(grid: int) -> np.ndarray:
    return np.linspace(-1.0, 1.0, grid) if grid > 1 else np.zeros(1)


def rbf_centres(design) -> np.ndarray:
    """The ``(rbf_grid**4, 4)`` Gaussian centres [scaled units], a grid over ``[-1, 1]^4``.

    Parameters
    ----------
    design : ControllerDesign
        Gives ``rbf_grid``.

    Returns
    -------
    numpy.ndarray
    """
    return np.array(list(itertools.product(_rbf_axis(design.rbf_grid), repeat=4)),
                    dtype=float)


def fuzzy_reach(design) -> float:
    """The largest ``|h_hat(S)|`` the fuzzy term can produce with ``theta0`` [force units].

    A normalised basis gives a convex combination of ``theta0``, so the reach is
    ``max |theta0_m|``; an unnormalised one can add them, up to ``sum |theta0_m|``.

    Parameters
    ----------
    design : ControllerDesign
        Gives ``theta0`` and ``fuzzy_normalised``.

    Returns
    -------
    float
    """
    theta = np.abs(np.asarray(design.theta0))
    return float(theta.max() if design.fuzzy_normalised else theta.sum())


def _fuzzy_slope(design) -> float:
    """d/dS of theta0' psi(S) at S = 0, in closed form (normalised or raw memberships)."""
    c = np.asarray(design.fuzzy_centres, dtype=float)
    w = design.fuzzy_width
    theta = np.asarray(design.theta0, dtype=float)
    mu = np.exp(-((0.0 - c) / w) ** 2)
    dmu = -2.0 * (0.0 - c) / w**2 * mu
    if design.fuzzy_normalised:
        total, dtotal = mu.sum(), dmu.sum()
        dpsi = (dmu * total - mu * dtotal) / total**2
    else:
        dpsi = dmu
    return float(theta @ dpsi)


def switching_slope(design, boundary_layer: float | None = None) -> float:
    """Slope ``kappa = d u_sw / d S`` of the switching term at ``S = 0``.

    Parameters
    ----------
    design : ControllerDesign
        The controller (one of the paper's kinds).
    boundary_layer : float, optional
        Boundary-layer width ``phi`` [surface units] for the fixed switching of
        BPIDGSMC and NBPIDGSMC; default ``design.boundary_layer``. Not used by
        NBPIDGSMFC.

    Returns
    -------
    float
        ``rho / phi`` (BPIDGSMC, NBPIDGSMC) or ``d(theta0' psi(S))/dS`` at 0
        (NBPIDGSMFC) [force units per surface unit].

    Raises
    ------
    ParameterError
        If ``phi`` is not > 0 for a fixed-switching kind: hard switching has no
        linearisation.
    """
    from gyroctl.laws.registry import get

    if get(design.kind).switching == "fuzzy":
        return _fuzzy_slope(design)
    phi = design.boundary_layer if boundary_layer is None else boundary_layer
    if isinstance(phi, bool) or not isinstance(phi, int | float) or not (
            math.isfinite(phi) and phi > 0):
        raise ParameterError("boundary_layer", phi, "be > 0 to linearise the switching "
                             "term rho S / max(|S|, phi) (hard switching, phi = 0, has "
                             "no linearisation)")
    return design.rho / float(phi)


class PaperKind(ControllerKind):
    """One of the paper's three kinds: the shared layouts, packing and linearisation.

    Parameters
    ----------
    name : str
        The kind.
    law : callable
        Its compiled law.
    estimate : {"model", "rbf"}
        Nominal model (BPIDGSMC) or RBF network.
    switching : {"fixed", "fuzzy"}
        Fixed ``rho S / max(|S|, phi)`` or the adaptive fuzzy term.
    """

    def __init__(self, name: str, law, *, estimate: str, switching: str):
        text = (_LINEAR_COMMON + (_LINEAR_FIXED if switching == "fixed" else _LINEAR_FUZZY)
                + (_LINEAR_MODEL if estimate == "model" else _LINEAR_RBF))
        super().__init__(name, law, OUTPUT_NAMES, estimate=estimate, switching=switching,
                         linearisation=text, surface=True)

    def n_features(self, design) -> int:
        """Number of RBF features ``L`` (nodes, plus 4 linear features if enabled).

        Parameters
        ----------
        design : ControllerDesign
            The gains.

        Returns
        -------
        int
            ``rbf_grid**4`` (plus 4), 0 for a kind without RBF.
        """
        if self.estimate != "rbf":
            return 0
        return design.rbf_grid**4 + (4 if design.rbf_linear else 0)

    def state_layout(self, design) -> Layout:
        """``int_e`` (2), ``w_hat`` (``2 L``), ``theta_hat`` (6), as the kind has them.

        Parameters
        ----------
        design : ControllerDesign
            The gains.

        Returns
        -------
        Layout
        """
        return Layout((("int_e", 2), ("w_hat", 2 * self.n_features(design)),
                       ("theta_hat", 6 if self.switching == "fuzzy" else 0)))

    def parameter_layout(self, design) -> Layout:
        """:data:`PARAMETERS` and the RBF axis (``rbf_grid`` values, none without RBF).

        Parameters
        ----------
        design : ControllerDesign
            The gains.

        Returns
        -------
        Layout
        """
        grid = _rbf_axis(design.rbf_grid).size if self.estimate == "rbf" else 0
        return PARAMETERS.extended(("rbf_axis", grid))

    def pack(self, design, *, nominal, x0, r0) -> np.ndarray:
        """The packed ``p``; ``f0`` puts ``x0`` on the surface (:func:`global_offset`).

        Parameters
        ----------
        design : ControllerDesign
            The gains.
        nominal : DimensionlessParameters
            The nominal model the controller uses.
        x0 : numpy.ndarray
            Initial plant state [-].
        r0 : numpy.ndarray
            Reference at ``t = 0`` (``qd, dqd, ddqd``) [-].

        Returns
        -------
        numpy.ndarray
            Of length ``parameter_layout(design).size``.
        """
        state = self.state_layout(design)
        rbf = self.estimate == "rbf"
        values = {
            "c1": design.c1, "lambda1": design.lambda1, "lambda2": design.lambda2,
            "k": design.k, "f0": global_offset(design, x0, r0), "rho": design.rho,
            "delta": design.delta, "boundary_layer": design.boundary_layer,
            "F": design.F, "gamma": design.gamma, "model": nominal.as_array(),
            "rbf_input": 0.0 if design.rbf_input == "state" else 1.0,
            "rbf_grid": design.rbf_grid if rbf else 0,
            "rbf_linear": 1.0 if design.rbf_linear else 0.0,
            "rbf_width": design.rbf_width, "rbf_scale": design.rbf_scale,
            "fuzzy_normalised": 1.0 if design.fuzzy_normalised else 0.0,
            "fuzzy_width": design.fuzzy_width, "fuzzy_centres": design.fuzzy_centres,
            "xc_w_hat": state.offset("w_hat"), "xc_theta_hat": state.offset("theta_hat"),
        }
        if rbf:
            values["rbf_axis"] = _rbf_axis(design.rbf_grid)
        return self.parameter_layout(design).pack(values)

    def initial_state(self, design) -> np.ndarray:
        """Zero integrals, ``W_hat(0) = 0``, ``theta_hat(0) = theta0`` on each axis.

        Parameters
        ----------
        design : ControllerDesign
            The gains.

        Returns
        -------
        numpy.ndarray
            ``xc(0)`` [-].
        """
        state = self.state_layout(design)
        xc = np.zeros(state.size)
        if self.switching == "fuzzy":
            xc[state.slice("theta_hat")] = np.tile(np.asarray(design.theta0), 2)
        return xc

    def linear_controller(self, design, nominal, boundary_layer):
        """The law linearised about a zero reference (see :mod:`gyroctl.analysis`).

        Parameters
        ----------
        design : ControllerDesign
            The gains.
        nominal : DimensionlessParameters
            The nominal model (BPIDGSMC's feedforward; the RBF kinds start at
            ``W_hat(0) = 0`` and do not use it).
        boundary_layer : float
            Width ``phi`` of the linearised switching term ``rho S / phi``
            [surface units].

        Returns
        -------
        tuple
            ``(A, B, C, D, state_names)``: inputs ``q[0], q[1], dq[0], dq[1]``, outputs
            ``u[0], u[1]``, states the two integrals of ``e1``.
        """
        kappa = switching_slope(design, boundary_layer)
        g = design.c1 + design.lambda1
        l2 = design.lambda2
        eye = np.eye(2)
        if self.estimate == "rbf":
            k_n = np.zeros((2, 2))  # W_hat(0) = 0: Gamma_hat = 0
            m_n = np.zeros((2, 2))
        else:
            k_n = nominal.stiffness  # -Gamma_hat = M_n q' + K_n q
            m_n = nominal.damping_coriolis()
        a = np.zeros((2, 2))
        b = np.hstack([eye, np.zeros((2, 2))])  # int_e' = e = q
        c = -0.5 * kappa * l2 * eye
        d = np.hstack([k_n - 0.5 * (l2 + kappa * g) * eye,
                       m_n - 0.5 * (g + 2.0 * kappa) * eye])
        return a, b, c, d, ("int_e[0]", "int_e[1]")
