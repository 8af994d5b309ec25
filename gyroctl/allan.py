"""The overlapping Allan deviation of a rate record (IEEE Std 952-1997, Annex C).

For a rate record ``y_1 .. y_M`` sampled every ``T0`` and a cluster time
``tau = m T0``, with ``Y_j`` the running sums of ``y`` (``Y_0 = 0``),

    sigma^2(tau) = 1 / (2 tau^2 (M - 2m + 1)) sum_{k=0}^{M-2m} (Y_{k+2m} - 2 Y_{k+m} + Y_k)^2 T0^2,

the overlapping estimator with ``M - 2m + 1`` terms: the same as
``allantools.oadev(y, rate=1/T0, data_type="freq", taus=...)`` (W. J. Riley, *Handbook
of Frequency Stability Analysis*, NIST SP 1065, 2008, Sec. 5.2.4; the tests hold the
two to 1e-9). The result is in the record's own units.

Reading it (IEEE Std 952, Annex C): white rate noise (angle random walk) has slope
-1/2, ``sigma(tau) = N / sqrt(tau)``, so ``N`` is ``sigma`` at ``tau = 1``; a flicker
floor (bias instability) is flat at ``0.664 B``; rate random walk has slope +1/2,
``sigma(tau) = K sqrt(tau / 3)``.
"""

from __future__ import annotations

import numpy as np

from gyroctl.errors import ParameterError

__all__ = ["allan_deviation", "octave_taus"]


def octave_taus(n_samples: int, sample_time: float) -> np.ndarray:
    """Octave-spaced cluster times ``T0, 2 T0, 4 T0, ...`` up to ``(M - 1) / 2`` samples.

    Parameters
    ----------
    n_samples : int
        Length ``M`` of the record.
    sample_time : float
        ``T0`` [s, or the record's time unit].

    Returns
    -------
    numpy.ndarray
        The cluster times, in the unit of ``sample_time``.
    """
    m_max = max((int(n_samples) - 1) // 2, 1)
    return sample_time * 2.0 ** np.arange(int(np.floor(np.log2(m_max))) + 1)


def allan_deviation(rate, sample_time: float, taus=None) -> tuple[np.ndarray, np.ndarray]:
    """The overlapping Allan deviation of a rate record.

    Parameters
    ----------
    rate : array_like
        The rate record ``y_1 .. y_M``, equally spaced (any unit: the result has it).
    sample_time : float
        Its spacing ``T0`` (> 0) [s, or any time unit: ``taus`` share it].
    taus : array_like, optional
        Cluster times, multiples of ``sample_time`` with ``2 tau <= (M - 1) T0``;
        default :func:`octave_taus`. Each is rounded to the nearest multiple.

    Returns
    -------
    taus : numpy.ndarray
        The cluster times used ``m T0`` (unit of ``sample_time``).
    adev : numpy.ndarray
        ``sigma(tau)`` (unit of ``rate``).

    Raises
    ------
    ParameterError
        For a record with fewer than 3 samples or non-finite values, a non-positive
        ``sample_time``, or a cluster time outside ``[T0, (M - 1) T0 / 2]`` or not a
        multiple of ``T0``.

    Examples
    --------
    White rate noise of standard deviation 1 per sample: ``sigma(tau) = sqrt(T0 / tau)``.

    >>> import numpy as np
    >>> from gyroctl.allan import allan_deviation
    >>> y = np.random.default_rng(0).standard_normal(100_000)
    >>> taus, adev = allan_deviation(y, 0.01, taus=[0.01, 0.1, 1.0])
    >>> np.round(adev * np.sqrt(taus / 0.01), 2).tolist()
    [1.0, 1.0, 1.0]
    """
    y = np.asarray(rate, dtype=float).ravel()
    if y.size < 3:
        raise ParameterError("rate", f"{y.size} samples", "have at least 3 samples")
    if not np.all(np.isfinite(y)):
        raise ParameterError("rate", "non-finite values", "be finite")
    if not (sample_time > 0 and np.isfinite(sample_time)):
        raise ParameterError("sample_time", sample_time, "be a finite number > 0")
    if taus is None:
        taus = octave_taus(y.size, sample_time)
    taus = np.atleast_1d(np.asarray(taus, dtype=float))
    m = np.rint(taus / sample_time).astype(np.int64)
    bad = (np.abs(m * sample_time - taus) > 1e-9 * taus) | (m < 1) | (2 * m > y.size - 1)
    if bad.any():
        tau = float(taus[np.flatnonzero(bad)[0]])
        raise ParameterError("taus", tau, f"be a multiple of sample_time ({sample_time:g}) "
                             f"between it and {(y.size - 1) // 2 * sample_time:g} "
                             "(half the record)")
    # Running sums (phase): x_j = T0 sum_{i <= j} y_i, x_0 = 0.
    x = np.concatenate([[0.0], np.cumsum(y)]) * sample_time
    adev = np.empty(m.size)
    for i, mi in enumerate(m):
        d = x[2 * mi:] - 2.0 * x[mi:-mi] + x[:-2 * mi]
        tau = mi * sample_time
        adev[i] = np.sqrt(np.mean(d * d) / (2.0 * tau * tau))
    return m * sample_time, adev
