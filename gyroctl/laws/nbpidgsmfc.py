"""NBPIDGSMFC: RBF estimate and adaptive fuzzy switching, Eq. (39), (34), (46) of Chu,
Fei and Hou.

Controller state: the two integrals of ``e1``, the ``2 L`` RBF weights, then the six
fuzzy parameters ``theta_hat``.
"""

from __future__ import annotations

from gyroctl._numba import law
from gyroctl.laws.paper import PaperKind, finish, fuzzy_switching, rbf_estimate, surface

__all__ = ["KIND", "nbpidgsmfc_law"]


@law
def nbpidgsmfc_law(t, xc, y, r, p, dxc, u, out):
    """NBPIDGSMFC, Eq. (39), (34), (46): the RBF estimate, adaptive fuzzy switching."""
    e0, e1, de0, de1, f0, f1, s0, s1, e1e2 = surface(t, xc, y, r, p)
    g0, g1 = rbf_estimate(xc, y, r, p, s0, s1, dxc)
    sw0 = fuzzy_switching(xc, p, s0, 0, dxc)
    sw1 = fuzzy_switching(xc, p, s1, 1, dxc)
    finish(p, r, e0, e1, de0, de1, f0, f1, s0, s1, e1e2, g0, g1, sw0, sw1, dxc, u, out)


KIND = PaperKind("nbpidgsmfc", nbpidgsmfc_law, estimate="rbf", switching="fuzzy")
"""The registry entry of NBPIDGSMFC."""
