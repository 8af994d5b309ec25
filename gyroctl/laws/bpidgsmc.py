"""BPIDGSMC: backstepping PID global sliding mode control, Eq. (21) of Chu, Fei and Hou.

The nominal model gives ``Gamma_hat = -M q' - K q``; the switching is
``rho S / max(|S|, phi)``. Controller state: the two integrals of ``e1``.
"""

from __future__ import annotations

from gyroctl._numba import law
from gyroctl.laws.paper import PaperKind, finish, fixed_switching, model_gamma, surface

__all__ = ["KIND", "bpidgsmc_law"]


@law
def bpidgsmc_law(t, xc, y, r, p, dxc, u, out):
    """BPIDGSMC, Eq. (21): the nominal model for ``Gamma(X)``, fixed switching."""
    e0, e1, de0, de1, f0, f1, s0, s1, e1e2 = surface(t, xc, y, r, p)
    g0, g1 = model_gamma(y, p)
    sw0, sw1 = fixed_switching(s0, s1, p)
    finish(p, r, e0, e1, de0, de1, f0, f1, s0, s1, e1e2, g0, g1, sw0, sw1, dxc, u, out)


KIND = PaperKind("bpidgsmc", bpidgsmc_law, estimate="model", switching="fixed")
"""The registry entry of BPIDGSMC."""
