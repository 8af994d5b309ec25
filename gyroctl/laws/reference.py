"""The reference trajectory of Sec. IV: ``qd_i = A_i sin(w_i t)``, with its derivatives.

Written once, compiled by numba, and called by the fast engine, and through
:func:`sinusoid_reference_grid` by :meth:`gyroctl.sources.Reference.evaluate` (hence by
the reference source system and the metrics).
"""

from __future__ import annotations

import math

import numpy as np

from gyroctl._numba import helper

__all__ = ["sinusoid_reference", "sinusoid_reference_grid"]


@helper
def sinusoid_reference(t, spec, r):
    """Evaluate ``qd``, ``qd'`` and ``qd''`` of a sinusoidal reference at time ``t``.

    Parameters
    ----------
    t : float
        Dimensionless time [-].
    spec : numpy.ndarray
        ``[A_x, A_y, w_x, w_y]``: amplitudes [-] and angular frequencies [rad per
        time unit] of ``qd_i = A_i sin(w_i t)``.
    r : numpy.ndarray
        Output, length 6: ``[qd0, qd1, dqd0, dqd1, ddqd0, ddqd1]``.
    """
    for i in range(2):
        a = spec[i]
        w = spec[2 + i]
        s = math.sin(w * t)
        c = math.cos(w * t)
        r[i] = a * s
        r[2 + i] = a * w * c
        r[4 + i] = -a * w * w * s


@helper
def sinusoid_reference_grid(times, spec, out):
    """Evaluate :func:`sinusoid_reference` at many times.

    Parameters
    ----------
    times : numpy.ndarray
        Dimensionless times [-], 1-D.
    spec : numpy.ndarray
        ``[A_x, A_y, w_x, w_y]``.
    out : numpy.ndarray
        Output, ``(6, len(times))``.
    """
    r = np.empty(6)
    for k in range(times.size):
        sinusoid_reference(times[k], spec, r)
        for i in range(6):
            out[i, k] = r[i]
