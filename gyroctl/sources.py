"""Reference and disturbance signals: specifications, validated, and their samples.

* :class:`Reference`: ``qd_i = A_i sin(w_i t)`` with analytic derivatives; the paper's
  default is ``x_d = sin(6.17 t)``, ``y_d = sin(5.11 t)`` (Sec. IV).
* :class:`Disturbance`: ``none``, ``constant`` (``value`` per axis), ``sinusoid``
  (``amplitude``, ``frequency``, ``phase`` per axis) or ``gaussian`` (``std`` per axis,
  10 in the paper), each sampled every ``sample_time`` and held between samples.

Random disturbances are drawn in numpy from ``SeedSequence(seed).spawn(N)[i]`` for
run ``i`` of a batch; a single run is run 0. So a run gives the same disturbance
alone and inside any batch.
"""

from __future__ import annotations

import numpy as np

from gyroctl.spec import SPEC, record

__all__ = ["DISTURBANCE_KINDS", "Disturbance", "Reference", "seed_sequence"]

DISTURBANCE_KINDS = SPEC.selectors["disturbance.kind"].names
"""The disturbance kinds (from the spec)."""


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
