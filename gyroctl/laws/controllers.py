"""The three controllers of Chu, Fei and Hou (2019), written once.

Each law has the signature of :data:`gyroctl._numba.LAW_SIGNATURE`::

    law(t, xc, y, r, p, dxc, u, out)

and is compiled by numba, so that the python-control wrappers
(:mod:`gyroctl.systems`) and the fast engine (:mod:`gyroctl.engine`) run the same
code. ``p`` is the vector packed by :meth:`gyroctl.laws.design.ControllerDesign.pack`;
its layout is the ``P_*`` offsets below.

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

Controller state layout: ``xc[0:2]`` the integrals of ``e1``; ``xc[2 + 2 j + i]`` the
RBF weight of feature ``j`` for axis ``i`` (nodes in the order of
``itertools.product(grid, repeat=4)``, then the linear features); after the ``2 L``
weights, ``theta_hat`` as
``xc[2 + 2 L + 3 i + m]`` for axis ``i`` and membership ``m`` (NM, ZO, PM).
Outputs: ``out[0:2]`` the surface ``S``, ``out[2:4]`` the estimate ``Gamma_hat``,
``out[4:6]`` the switching term ``u_sw``.
"""

from __future__ import annotations

import math

import numpy as np

from gyroctl._numba import helper, law
from gyroctl.plant import gyroscope_acceleration

__all__ = [
    "N_OUTPUTS",
    "bpidgsmc_law",
    "nbpidgsmc_law",
    "nbpidgsmfc_law",
]

# Offsets into the packed parameter vector p.
P_C1 = 0  # backstepping gain c1
P_LAMBDA1 = 1  # proportional surface gain lambda1
P_LAMBDA2 = 2  # integral surface gain lambda2
P_K = 3  # decay rate k of the global term
P_F0 = 4  # global offset f0, two entries (x, y)
P_RHO = 6  # switching gain rho
P_DELTA = 7  # regularisation delta of the singular term
P_PHI = 8  # boundary layer phi of the switching term (0: hard switching)
P_F = 9  # RBF learning rate F
P_GAMMA = 10  # fuzzy learning rate gamma
P_MODEL = 11  # nominal model, seven entries in DIMENSIONLESS_FIELDS order
P_RBF_INPUT = 18  # 0: the state X = [q, dq]; 1: the error [e1, e1']
P_RBF_GRID = 19  # nodes per input dimension g (g^4 nodes; 0: no network)
P_RBF_LINEAR = 20  # 1: append the scaled input itself as four linear features
P_RBF_WIDTH = 21  # width sigma of the Gaussians (scaled units)
P_RBF_SCALE = 22  # four input scales
P_FUZZY_NORMALISED = 26  # 1: normalised basis (centre-average defuzzifier)
P_FUZZY_WIDTH = 27  # membership width
P_FUZZY_CENTRES = 28  # three membership centres (NM, ZO, PM)
P_RBF_AXIS = 31  # the g grid values of every input dimension, in scaled units
P_HEADER = 31

N_OUTPUTS = 6
"""Outputs of every built-in law: ``s[0:2]``, ``gamma_hat[0:2]``, ``u_sw[0:2]``."""


@helper
def _surface(t, xc, y, r, p):
    """Tracking errors, the global term and the sliding surface (17)."""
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
def _switching(s0, s1, p):
    """rho S / max(|S|, phi): the hard switching of (21) when phi = 0."""
    norm = math.sqrt(s0 * s0 + s1 * s1)
    den = max(norm, p[P_PHI])
    if den == 0.0:
        return 0.0, 0.0
    return p[P_RHO] * s0 / den, p[P_RHO] * s1 / den


@helper
def _model_gamma(y, p):
    """Gamma(X) = -M q' - K q with the nominal model (Eq. (8))."""
    m = P_MODEL
    return gyroscope_acceleration(
        y[0], y[1], y[2], y[3], 0.0, 0.0,
        p[m], p[m + 1], p[m + 2], p[m + 3], p[m + 4], p[m + 5], p[m + 6],
    )


@helper
def _rbf(xc, y, r, p, s0, s1, dxc, offset):
    """RBF estimate W_hat' phi(z) (26) and the weight law W_hat' = F phi S' (34).

    The Gaussian nodes sit on a tensor grid, so each
    ``phi_j = exp(-|z - c_j|^2 / sigma^2)`` is the product of four one-dimensional
    factors: ``4 g`` exponentials per call instead of ``g^4``.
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
    w = offset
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
def _fuzzy(xc, p, s, offset, dxc):
    """Fuzzy switching h_hat_i = theta_hat_i' psi_i(S_i) (37)-(38), and the law (46).

    The normalised basis is computed with the largest exponent subtracted, so that it
    tends to (1, 0, 0) or (0, 0, 1) far from the centres instead of 0 / 0 when all
    three Gaussians underflow (|S| > about 146 for the paper's memberships).
    """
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
def _finish(p, r, e0, e1, de0, de1, f0, f1, s0, s1, e1e2, g0, g1, sw0, sw1, dxc, u, out):
    """The control law with the algebraic loop solved; integrals; outputs."""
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


@law
def bpidgsmc_law(t, xc, y, r, p, dxc, u, out):
    """BPIDGSMC: backstepping PID global sliding mode control, Eq. (21).

    Uses the nominal model for ``Gamma(X)`` and the switching ``rho S / max(|S|, phi)``.
    Controller state: the two integrals of ``e1``.
    """
    e0, e1, de0, de1, f0, f1, s0, s1, e1e2 = _surface(t, xc, y, r, p)
    g0, g1 = _model_gamma(y, p)
    sw0, sw1 = _switching(s0, s1, p)
    _finish(p, r, e0, e1, de0, de1, f0, f1, s0, s1, e1e2, g0, g1, sw0, sw1, dxc, u, out)


@law
def nbpidgsmc_law(t, xc, y, r, p, dxc, u, out):
    """NBPIDGSMC: with the RBF estimate of ``Gamma(X)``, Eq. (28) and (34).

    Controller state: the two integrals of ``e1``, then the ``2 L`` RBF weights.
    """
    e0, e1, de0, de1, f0, f1, s0, s1, e1e2 = _surface(t, xc, y, r, p)
    g0, g1 = _rbf(xc, y, r, p, s0, s1, dxc, 2)
    sw0, sw1 = _switching(s0, s1, p)
    _finish(p, r, e0, e1, de0, de1, f0, f1, s0, s1, e1e2, g0, g1, sw0, sw1, dxc, u, out)


@law
def nbpidgsmfc_law(t, xc, y, r, p, dxc, u, out):
    """NBPIDGSMFC: RBF estimate and adaptive fuzzy switching, Eq. (39), (34), (46).

    Controller state: the two integrals of ``e1``, the ``2 L`` RBF weights, then the
    six fuzzy parameters ``theta_hat``.
    """
    e0, e1, de0, de1, f0, f1, s0, s1, e1e2 = _surface(t, xc, y, r, p)
    g0, g1 = _rbf(xc, y, r, p, s0, s1, dxc, 2)
    offset = xc.size - 6
    sw0 = _fuzzy(xc, p, s0, offset, dxc)
    sw1 = _fuzzy(xc, p, s1, offset + 3, dxc)
    _finish(p, r, e0, e1, de0, de1, f0, f1, s0, s1, e1e2, g0, g1, sw0, sw1, dxc, u, out)
