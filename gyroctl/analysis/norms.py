"""Stability and norms of LTI systems: the checks python-control leaves to the caller.

python-control computes norms and margins of unstable systems without warning;
gyroctl reports ``None`` (JSON ``null``) for them instead, and decides stability with
the same tolerance as :func:`control.norm`. Everything here is dimensionless (see .
"""

from __future__ import annotations

import control
import numpy as np

from gyroctl.analysis.grids import frequency_response_array as _response
from gyroctl.analysis.grids import poles_of

__all__ = ["hinf_norm", "is_stable", "peak_gains"]

# A loop is asymptotically stable when every closed-loop pole has Re(p) < -1e-8.
# The margin is python-control's own test for "a pole on the imaginary axis"
# (np.isclose(Re p, 0), absolute tolerance 1e-8) in control.norm: a loop stable by
# this test never makes control.norm warn and return inf.
_STABILITY_MARGIN = 1e-8


def peak_gains(sys, omega) -> tuple[np.ndarray, np.ndarray]:
    """Peak of ``|G_ij(jw)|`` over a grid, for each input-output pair.

    Parameters
    ----------
    sys : control.LTI
        The system.
    omega : array_like
        Frequencies [rad per time unit]; use :func:`frequency_grid`.

    Returns
    -------
    peaks : numpy.ndarray
        ``peaks[i, j]`` = max over the grid of ``|G_ij|`` for input ``j`` to output
        ``i`` [-].
    frequencies : numpy.ndarray
        The grid frequency of each peak [rad per time unit].
    """
    omega = np.asarray(omega, dtype=float)
    mag = np.abs(_response(sys, omega))
    idx = np.argmax(mag, axis=2)
    return np.take_along_axis(mag, idx[..., None], axis=2)[..., 0], omega[idx]


def hinf_norm(sys) -> float | None:
    """H-infinity norm of a system, or ``None`` if it is not asymptotically stable.

    Parameters
    ----------
    sys : control.StateSpace
        The system.

    Returns
    -------
    float or None
        ``control.norm(sys, p='inf')`` (slycot's AB13DD, relative tolerance 1e-10) [-];
        ``None`` when a pole has ``Re(p) >= -1e-8``: python-control would return the
        L-infinity norm of an unstable system without a word.
    """
    if not is_stable(sys):
        return None
    # tol is the relative accuracy of the bisection: 1e-10 is far below the 0.1 dB
    # (1 %) any comparison here needs, and costs nothing with slycot.
    return float(control.norm(sys, p="inf", tol=1e-10))


def is_stable(sys) -> bool:
    """Whether every pole of ``sys`` has ``Re(p) < -1e-8`` (asymptotic stability).

    Parameters
    ----------
    sys : control.LTI or array_like of complex
        A system or its poles [rad per time unit].

    Returns
    -------
    bool
    """
    poles = poles_of([sys])
    return bool(poles.size == 0 or np.max(poles.real) < -_STABILITY_MARGIN)
