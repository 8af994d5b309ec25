"""Gain, phase and disk margins of loop transfers, from their responses on a grid.

Everything here is dimensionless (see :mod:`gyroctl.parameters`): frequencies are in
rad per dimensionless time unit, gains are ratios of dimensionless quantities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control
import numpy as np

from gyroctl.analysis.grids import frequency_response_array as _response

__all__ = ["DiskMargin", "disk_margin", "siso_margins"]

def siso_margins(loop, omega) -> dict:
    """Gain and phase margins of a SISO loop, from its response on a grid.

    :func:`control.stability_margins` is given the loop's frequency response on
    ``omega`` (an FRD, spline-interpolated between the points): its polynomial
    method finds a spurious phase crossover at ``w = 0`` for a loop with an
    integrator and fails on sharp resonances.

    Parameters
    ----------
    loop : control.LTI
        SISO loop transfer, negative-feedback convention.
    omega : array_like
        Frequencies [rad per time unit]; use :func:`frequency_grid` (the crossovers
        must lie inside).

    Returns
    -------
    dict
        ``gain_margin_db`` [dB] (``None`` without a phase crossover: infinite) and
        ``phase_margin_deg`` [deg] (``None`` without a gain crossover), the worst over
        the crossings; ``stability_margin`` [-], the least distance of ``L(jw)`` to -1
        over all frequencies: the grid's minimum or ``|1 + L(j inf)|`` (1 for a
        strictly proper loop), whichever is smaller, since ``L`` tends to its direct
        term (python-control's own figure looks only at interior local minima);
        ``phase_crossover_frequency`` and ``gain_crossover_frequency`` [rad per time
        unit], every crossing, ascending (empty when there is none).
    """
    omega = np.asarray(omega, dtype=float)
    h = _response(loop, omega)[0, 0]
    frd = control.frd(h, omega, smooth=True)
    gm, pm, _, _, _, _ = control.stability_margins(frd)
    _, _, _, wpc_all, wgc_all, _ = control.stability_margins(frd, returnall=True)
    d_inf = complex(np.asarray(control.ss(loop).D).ravel()[0])
    sm = min(float(np.min(np.abs(1.0 + h))), abs(1.0 + d_inf))

    def finite(v):
        v = float(v)
        return v if math.isfinite(v) else None

    def crossings(ws):
        return sorted(float(w) for w in np.atleast_1d(ws) if math.isfinite(float(w)))

    gm = finite(gm)
    return {
        "gain_margin_db": None if gm is None or gm <= 0 else 20.0 * math.log10(gm),
        "phase_margin_deg": finite(pm),
        "stability_margin": sm,
        "phase_crossover_frequency": crossings(wpc_all),
        "gain_crossover_frequency": crossings(wgc_all),
    }


@dataclass(frozen=True)
class DiskMargin:
    """Balanced (skew 0) disk margin of a loop, with its frequency dependence.

    Parameters
    ----------
    alpha : float
        Disk margin ``alpha`` = least ``1 / mu(S - I/2)`` over frequency [-].
    gain_margin_db : float or None
        Disk-based gain margin ``20 log10((1 + alpha/2) / (1 - alpha/2))`` [dB]
        (``None``: infinite, ``alpha >= 2``).
    phase_margin_deg : float or None
        Disk-based phase margin ``2 atan(alpha / 2)`` [deg].
    frequency : float
        Where the least margin is [rad per time unit].
    omega : numpy.ndarray
        Frequencies evaluated [rad per time unit].
    alphas : numpy.ndarray
        Disk margin at each of ``omega`` [-].
    """

    alpha: float
    gain_margin_db: float | None
    phase_margin_deg: float | None
    frequency: float
    omega: np.ndarray = field(repr=False)
    alphas: np.ndarray = field(repr=False)


def disk_margin(loop, omega, *, refine_points: int = 11, refine_levels: int = 3) -> DiskMargin:
    """MIMO disk margin by :func:`control.disk_margins`, refined around its minimum.

    Only meaningful for a loop whose closed loop is stable (python-control does not
    check it): :func:`analyze_loop` calls it only then.

    Parameters
    ----------
    loop : control.StateSpace
        Loop transfer ``L`` (square), negative-feedback convention.
    omega : array_like
        Frequencies [rad per time unit]; include the closed loop's lightly damped
        poles (:func:`frequency_grid`).
    refine_points : int, optional
        Points placed, evenly in log frequency, between the two neighbours of the
        current minimum at each refinement level [-].
    refine_levels : int, optional
        Number of refinement levels [-]. Each divides the spacing around the minimum
        by ``(refine_points - 1) / 2 = 5``: three levels take a grid of 8 points per
        decade (spacing 33 %) to 0.27 %, where the smooth (quadratic) minimum is
        resolved to better than 1e-5 relative.

    Returns
    -------
    DiskMargin
    """
    omega = np.asarray(omega, dtype=float)
    alphas, _, _ = control.disk_margins(loop, omega, returnall=True)
    for _ in range(refine_levels if refine_points > 0 else 0):
        i = int(np.argmin(alphas))
        lo, hi = omega[max(i - 1, 0)], omega[min(i + 1, omega.size - 1)]
        if not hi > lo:
            break
        extra = np.geomspace(lo, hi, refine_points)[1:-1]
        a_extra, _, _ = control.disk_margins(loop, extra, returnall=True)
        omega = np.concatenate([omega, extra])
        alphas = np.concatenate([alphas, a_extra])
        order = np.argsort(omega, kind="stable")
        omega, alphas = omega[order], alphas[order]
    i = int(np.argmin(alphas))
    alpha = float(alphas[i])
    half = alpha / 2.0
    gm = None if half >= 1.0 else 20.0 * math.log10((1.0 + half) / (1.0 - half))
    pm = math.degrees(2.0 * math.atan(half))
    return DiskMargin(alpha, gm, pm, float(omega[i]), omega, alphas)
