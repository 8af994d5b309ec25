"""The reference trajectory of Sec. IV, ``qd_i = A_i sin(w_i t)`` with its derivatives,
and the true rate profile ``omega_z(t)``.

Written once, compiled by numba, and called by the fast engine, and through
:func:`sinusoid_reference_grid` and :func:`rate_profile_grid` by
:meth:`gyroctl.sources.Reference.evaluate` and :meth:`gyroctl.sources.RateProfile.evaluate`
(hence by the python-control engine, the source systems and the metrics).
"""

from __future__ import annotations

import math

import numpy as np

from gyroctl._numba import helper

__all__ = ["RATE_CODES", "rate_at", "rate_profile_grid", "sinusoid_reference",
           "sinusoid_reference_grid"]

RATE_CODES = {"constant": 0.0, "step": 1.0, "sinusoid": 2.0, "ramp": 3.0, "table": 4.0}
"""The code of each rate profile kind in the engine's rate vector."""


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


@helper
def rate_at(t, spec):
    """The true rate ``omega_z(t)`` of a rate profile.

    Parameters
    ----------
    t : float
        Dimensionless time [-].
    spec : numpy.ndarray
        The rate vector of :meth:`gyroctl.sources.RateProfile.as_array`: ``[code, base,
        amplitude, frequency, phase, start, slope, n, t_0 .. t_{n-1}, w_0 .. w_{n-1}]``
        (codes in :data:`RATE_CODES`; ``n = 0`` but for a table).

    Returns
    -------
    float
        ``omega_z(t)`` [-].
    """
    code = spec[0]
    base = spec[1]
    if code == 0.0:
        return base
    if code == 1.0:
        return base + spec[2] if t >= spec[5] else base
    if code == 2.0:
        return base + spec[2] * math.sin(spec[3] * t + spec[4])
    if code == 3.0:
        return base + spec[6] * (t - spec[5]) if t > spec[5] else base
    # A table: linear interpolation, held beyond its ends.
    n = int(spec[7])
    times = spec[8:8 + n]
    values = spec[8 + n:8 + 2 * n]
    if t <= times[0]:
        return values[0]
    if t >= times[n - 1]:
        return values[n - 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # times[lo] <= t < times[hi]
        mid = (lo + hi) // 2
        if times[mid] <= t:
            lo = mid
        else:
            hi = mid
    w = (t - times[lo]) / (times[hi] - times[lo])
    return values[lo] + w * (values[hi] - values[lo])


@helper
def rate_profile_grid(times, spec, out):
    """Evaluate :func:`rate_at` at many times.

    Parameters
    ----------
    times : numpy.ndarray
        Dimensionless times [-], 1-D.
    spec : numpy.ndarray
        The rate vector (see :func:`rate_at`).
    out : numpy.ndarray
        Output, ``(len(times),)`` [-].
    """
    for k in range(times.size):
        out[k] = rate_at(times[k], spec)
