"""Reference and disturbance signals: specifications, validated, and their samples.

* :class:`Reference`: ``qd_i = A_i sin(w_i t)`` with analytic derivatives; the paper's
  default is ``x_d = sin(6.17 t)``, ``y_d = sin(5.11 t)`` (Sec. IV).
* :class:`Disturbance`: ``none``, ``constant`` (``value`` per axis), ``sinusoid``
  (``amplitude``, ``frequency``, ``phase`` per axis) or ``gaussian`` (``std`` per axis,
  10 in the paper), each sampled every ``sample_time`` and held between samples.
* :class:`RateProfile`: the true rate ``omega_z(t)`` (the ``[rate]`` table): constant
  (the plant's own ``omega_z``), a step, a sinusoid, a ramp, or a table read from a
  CSV file; evaluated at every stage of the integrator, not held.

Random disturbances are drawn in numpy from ``SeedSequence(seed).spawn(N)[i]`` for
run ``i`` of a batch; a single run is run 0. So a run gives the same disturbance
alone and inside any batch.
"""

from __future__ import annotations

import numpy as np

from gyroctl.errors import ParameterError
from gyroctl.spec import SPEC, record

__all__ = ["DISTURBANCE_KINDS", "RATE_KINDS", "Disturbance", "RateProfile", "Reference",
           "SampleStream", "seed_sequence"]

DISTURBANCE_KINDS = SPEC.selectors["disturbance.kind"].names
"""The disturbance kinds (from the spec)."""
RATE_KINDS = SPEC.selectors["rate.kind"].names
"""The rate profiles (from the spec)."""


@record(SPEC, "reference")
class Reference:
    """Sinusoidal reference ``qd_i(t) = A_i sin(w_i t)`` (the ``[reference]`` table).

    The paper's is ``x_d = sin(6.17 t)``, ``y_d = sin(5.11 t)`` (Sec. IV); positions in
    units of ``q0``, frequencies in rad per dimensionless time unit.

    {parameters}
    """

    def as_array(self) -> np.ndarray:
        """``[A_x, A_y, w_x, w_y]``, the engine's reference vector."""
        return np.array([*self.amplitude, *self.frequency], dtype=float)

    def evaluate(self, t) -> np.ndarray:
        """``qd, qd', qd''`` at times ``t``.

        Parameters
        ----------
        t : float or array_like
            Dimensionless times [-].

        Returns
        -------
        numpy.ndarray
            Shape ``(6,) + shape(t)``: ``qd[0], qd[1], dqd[0], dqd[1], ddqd[0], ddqd[1]``.
        """
        from gyroctl.laws.reference import sinusoid_reference_grid

        t = np.asarray(t, dtype=float)
        flat = np.ascontiguousarray(t.reshape(-1))
        out = np.empty((6, flat.size))
        sinusoid_reference_grid(flat, self.as_array(), out)
        return out.reshape((6, *t.shape))


def seed_sequence(seed: int, run: int = 0) -> np.random.SeedSequence:
    """The seed sequence of run ``run`` of a batch seeded with ``seed``.

    Equal to ``numpy.random.SeedSequence(seed).spawn(N)[run]`` for any ``N > run``.

    Parameters
    ----------
    seed : int
        Batch seed (>= 0).
    run : int
        Index of the run in the batch (0 for a single run).

    Returns
    -------
    numpy.random.SeedSequence
    """
    return np.random.SeedSequence(seed, spawn_key=(run,))


@record(SPEC, "disturbance", selector="kind")
class Disturbance:
    """A disturbance force per axis, sampled every ``sample_time`` and held.

    The ``[disturbance]`` table. Kinds: ``none``; ``constant`` (``value`` per axis);
    ``sinusoid`` (``d_i = amplitude_i sin(frequency_i t + phase_i)``, evaluated at the
    sample times); ``gaussian`` (``std`` per axis, 10 in the paper; run ``i`` of a batch
    draws from :func:`seed_sequence` ``(seed, i)``). A key the kind does not use is an
    error. Forces in units of ``m omega0^2 q0``; the default ``sample_time`` 1e-3 is
    1 us for ``omega0 = 1000 rad/s`` (the paper gives none).

    {parameters}
    """

    @property
    def held(self) -> bool:
        """Whether the kind uses ``sample_time`` (the others are the same at any hold)."""
        return "disturbance.sample_time" in SPEC.variant("disturbance.kind", self.kind).uses

    @property
    def is_random(self) -> bool:
        """Whether the disturbance depends on the seed."""
        return self.kind == "gaussian"

    def bound(self) -> tuple[float, float]:
        """A per-axis magnitude bound [-]: exact for the deterministic kinds, 3 ``std``
        (a 3-sigma bound, exceeded by 0.27 % of samples) for ``gaussian``."""
        if self.kind == "none":
            return (0.0, 0.0)
        if self.kind == "constant":
            return tuple(abs(v) for v in self.value)
        if self.kind == "sinusoid":
            return tuple(abs(v) for v in self.amplitude)
        return tuple(3.0 * s for s in self.std)

    def samples(self, n_samples: int, run: int = 0) -> np.ndarray:
        """The held samples ``d(k Ts)``, ``k = 0 .. n_samples - 1``.

        Parameters
        ----------
        n_samples : int
            Number of samples.
        run : int
            Index of the run in a batch (selects the random stream).

        Returns
        -------
        numpy.ndarray
            ``(n_samples, 2)`` [-].
        """
        if self.kind == "none":
            return np.zeros((n_samples, 2))
        if self.kind == "constant":
            return np.tile(np.asarray(self.value), (n_samples, 1))
        if self.kind == "sinusoid":
            t = np.arange(n_samples)[:, None] * self.sample_time
            return np.asarray(self.amplitude) * np.sin(
                np.asarray(self.frequency) * t + np.asarray(self.phase))
        rng = np.random.default_rng(seed_sequence(self.seed, run))
        return rng.standard_normal((n_samples, 2)) * np.asarray(self.std)

    def stream(self, run: int = 0) -> SampleStream:
        """The samples of :meth:`samples`, drawn in order, chunk by chunk.

        A long run needs its samples one stretch at a time, never all at once; the
        chunks join into exactly ``samples(n, run)`` (numpy's generators draw the same
        numbers in chunks as in one call).

        Parameters
        ----------
        run : int
            Index of the run in a batch (selects the random stream).

        Returns
        -------
        SampleStream
        """
        return SampleStream(self, run)

    def at(self, t, samples: np.ndarray) -> np.ndarray:
        """The held value at times ``t`` from ``samples``: ``samples[floor(t / Ts)]``.

        Parameters
        ----------
        t : float or array_like
            Times [-].
        samples : numpy.ndarray
            ``(n_samples, 2)`` from :meth:`samples`.

        Returns
        -------
        numpy.ndarray
            ``(2,) + shape(t)``.
        """
        # The nudge (1e-12 relative, 1e-9 of a sample absolute) keeps t = k Ts, computed
        # in floating point as k h, inside sample k rather than at the end of sample k - 1.
        k = np.floor(np.asarray(t, dtype=float) / self.sample_time * (1 + 1e-12) + 1e-9)
        k = np.clip(k.astype(np.int64), 0, samples.shape[0] - 1)
        return np.moveaxis(samples[k], -1, 0)


class SampleStream:
    """Disturbance samples by index ranges, drawn in order (see :meth:`Disturbance.stream`).

    Parameters
    ----------
    source : Disturbance or numpy.ndarray
        The disturbance, or an ``(n, 2)`` array of its samples.
    run : int
        Index of the run in a batch (for a random disturbance).
    """

    def __init__(self, source, run: int = 0):
        self._array = None
        self._source = None
        if isinstance(source, np.ndarray):
            self._array = np.ascontiguousarray(source, dtype=float)
            if self._array.ndim != 2 or self._array.shape[1] != 2:
                raise ValueError(f"samples have shape {self._array.shape}; need (n, 2)")
        else:
            self._source = source
            if source.is_random:
                self._rng = np.random.default_rng(seed_sequence(source.seed, run))
        self._pos = 0
        self._tail = np.zeros((0, 2))

    def get(self, start: int, stop: int) -> np.ndarray:
        """Samples ``start .. stop - 1``.

        For a random disturbance the ranges must come in order: ``start`` at most the
        previous ``stop``, and not before the previous range's start.

        Parameters
        ----------
        start, stop : int
            Sample indices, ``0 <= start < stop``.

        Returns
        -------
        numpy.ndarray
            ``(stop - start, 2)`` [-].
        """
        if self._array is not None:
            if stop > self._array.shape[0]:
                raise ValueError(f"disturbance has {self._array.shape[0]} samples; "
                                 f"needs {stop}")
            return self._array[start:stop]
        d = self._source
        n = stop - start
        if d.kind == "none":
            return np.zeros((n, 2))
        if d.kind == "constant":
            return np.tile(np.asarray(d.value), (n, 1))
        if d.kind == "sinusoid":
            t = np.arange(start, stop)[:, None] * d.sample_time
            return np.asarray(d.amplitude) * np.sin(np.asarray(d.frequency) * t
                                                    + np.asarray(d.phase))
        first = self._pos - self._tail.shape[0]
        if start < first or start > self._pos:
            raise ValueError(f"samples {start}..{stop} out of order (drawn up to {self._pos})")
        fresh = np.zeros((0, 2))
        if stop > self._pos:
            fresh = self._rng.standard_normal((stop - self._pos, 2)) * np.asarray(d.std)
        chunk = np.concatenate([self._tail[start - first:], fresh])[: stop - start]
        if stop > self._pos:
            self._tail = np.concatenate([self._tail, fresh])[-max(stop - start, 1):]
            self._pos = stop
        return np.ascontiguousarray(chunk)


@record(SPEC, "rate", selector="kind")
class RateProfile:
    """The true angular rate ``omega_z(t)`` fed to the plant (the ``[rate]`` table).

    With ``Omega0`` the plant's own dimensionless rate (``[gyroscope] omega_z``, the
    ``base`` of :meth:`evaluate`): ``constant`` is ``Omega0``; ``step`` is ``Omega0``,
    then ``Omega0 + amplitude`` from ``t = start``; ``sinusoid`` is ``Omega0 +
    amplitude sin(frequency t + phase)``; ``ramp`` is ``Omega0 + slope (t - start)``
    from ``t = start``; ``table`` is the rate of a CSV file of rows ``t, omega_z``
    itself (``Omega0`` unused), interpolated linearly and held beyond its ends. Rates
    per dimensionless time unit (``Omega_z / omega0``). Both engines evaluate it at
    every stage of the integrator.

    {parameters}

    Raises
    ------
    ParameterError
        For a table that cannot be read, has fewer than 2 rows, non-finite values or
        times that do not increase, naming the file and the row.

    Examples
    --------
    >>> from gyroctl.sources import RateProfile
    >>> step = RateProfile(kind="step", amplitude=0.05, start=10.0)
    >>> step.evaluate([0.0, 10.0], base=0.1).round(12).tolist()
    [0.1, 0.15]
    """

    def _check(self):
        table = None
        if self.kind == "table":
            table = _read_rate_table(self.file)
        object.__setattr__(self, "_table", table)

    @property
    def is_constant(self) -> bool:
        """Whether the rate is the plant's constant ``omega_z`` (the ``constant`` kind)."""
        return self.kind == "constant"

    def as_array(self, base: float) -> np.ndarray:
        """The engine's rate vector (see :func:`gyroctl.laws.reference.rate_at`).

        Parameters
        ----------
        base : float
            ``Omega0``, the plant's dimensionless rate [-].

        Returns
        -------
        numpy.ndarray
        """
        from gyroctl.laws.reference import RATE_CODES

        table = self._table
        n = 0 if table is None else table.shape[1]
        head = [RATE_CODES[self.kind], float(base)]
        for name in ("amplitude", "frequency", "phase", "start", "slope"):
            head.append(float(getattr(self, name)))
        head.append(float(n))
        parts = [np.array(head)]
        if table is not None:
            parts += [table[0], table[1]]
        return np.ascontiguousarray(np.concatenate(parts))

    def evaluate(self, t, base: float) -> np.ndarray:
        """``omega_z`` at times ``t``.

        Parameters
        ----------
        t : float or array_like
            Dimensionless times [-].
        base : float
            ``Omega0``, the plant's dimensionless rate [-].

        Returns
        -------
        numpy.ndarray
            Shape of ``t`` [-].
        """
        from gyroctl.laws.reference import rate_profile_grid

        t = np.asarray(t, dtype=float)
        flat = np.ascontiguousarray(t.reshape(-1))
        out = np.empty(flat.size)
        rate_profile_grid(flat, self.as_array(base), out)
        return out.reshape(t.shape)


def _read_rate_table(path: str) -> np.ndarray:
    """Rows ``t, omega_z`` of a CSV file as a ``(2, n)`` array, checked."""
    import csv

    if not path:
        raise ParameterError("file", path, "name a CSV file of rows t, omega_z for the "
                             "table rate profile")
    try:
        with open(path, newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    except OSError as exc:
        raise ParameterError("file", path, f"be a readable CSV file ({exc.strerror})") \
            from None
    values = []
    for number, row in enumerate(rows, start=1):
        try:
            values.append((float(row[0]), float(row[1])))
        except (ValueError, IndexError):
            if number == 1 and not values:
                continue  # a header row
            raise ParameterError("file", path, f"have two numbers t, omega_z on every row "
                                 f"(row {number}: {','.join(row)})") from None
    table = np.array(values, dtype=float).T.reshape(2, -1)
    if table.shape[1] < 2:
        raise ParameterError("file", path, "have at least 2 rows t, omega_z")
    if not np.all(np.isfinite(table)):
        raise ParameterError("file", path, "hold finite numbers only")
    steps = np.diff(table[0])
    if np.any(steps <= 0):
        row = int(np.flatnonzero(steps <= 0)[0]) + 2
        raise ParameterError("file", path, f"have increasing times t (row {row} of the "
                             "data does not)")
    return np.ascontiguousarray(table)
