"""NBPIDGSMC: with the RBF estimate of ``Gamma(X)``, Eq. (28) and (34) of Chu, Fei and Hou.

Controller state: the two integrals of ``e1``, then the ``2 L`` RBF weights.
"""

from __future__ import annotations

from gyroctl._numba import law
from gyroctl.laws.paper import PaperKind, finish, fixed_switching, rbf_estimate, surface

__all__ = ["KIND", "nbpidgsmc_law"]


@law
def nbpidgsmc_law(t, xc, y, r, p, dxc, u, out):
    """NBPIDGSMC, Eq. (28) and (34): the RBF estimate, fixed switching."""
    e0, e1, de0, de1, f0, f1, s0, s1, e1e2 = surface(t, xc, y, r, p)
    g0, g1 = rbf_estimate(xc, y, r, p, s0, s1, dxc)
    sw0, sw1 = fixed_switching(s0, s1, p)
    finish(p, r, e0, e1, de0, de1, f0, f1, s0, s1, e1e2, g0, g1, sw0, sw1, dxc, u, out)


KIND = PaperKind("nbpidgsmc", nbpidgsmc_law, estimate="rbf", switching="fixed")
"""The registry entry of NBPIDGSMC."""
