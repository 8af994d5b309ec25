"""Noise: the thermomechanical force of the damping, measurement noise, a flicker drift.

The ``[noise]`` table (its presence switches it on). Densities are one-sided power
spectral densities, and a white sample held for a step ``h`` has variance
``S / (2 h)``: its two-sided density ``sigma^2 h`` is flat below ``1 / (2 h)``.

* **Thermomechanical (Brownian) force** of the damping, by the fluctuation-dissipation
  theorem one-sided ``S_F = 4 k_B T D`` [N^2/Hz] on the two axes (a 2x2 matrix, with
  the coupling damping; H. B. Callen and T. A. Welton, *Phys. Rev.* 83 (1951) 34;
  T. B. Gabrielson, *IEEE Trans. Electron Devices* 40 (1993) 903). Dimensionless,
  ``S_F* = 4 k_B T D* / (m omega0^2 q0^2)`` with ``D* = D / (m omega0)``: it needs the
  physical scales.
* **Measurement noise** on the positions and velocities the controller sees (white,
  each axis), on the fast engine.
* **Flicker drift** ``b(t)`` of the rate the Coriolis coupling sees (a rate-equivalent
  bias drift, as anisodamping or electronics drift produce it), one-sided
  ``S_b(f) = h_-1 / f``. Its Allan deviation is flat at ``sqrt(2 ln 2 h_-1)``, so the
  bias instability is ``sqrt(2 ln 2 h_-1) / 0.664`` (IEEE Std 952, Annex C). It is the
  sum of first-order Gauss-Markov processes with corners two per decade from below the
  record's lowest frequency to the step's Nyquist frequency, each of variance
  ``h_-1 ln r`` (``r`` the corner ratio): the sum of such Lorentzians is ``h_-1 / f``
  between them (J. A. Barnes and D. W. Allan; N. J. Kasdin, *Proc. IEEE* 83 (1995)
  802).

Run ``i`` draws from ``SeedSequence(seed, spawn_key=(i, 1))``, a stream apart from the
disturbance's (``spawn_key=(i,)``), with one child generator per component, chunk by
chunk: the chunks join into one draw.
"""

from __future__ import annotations

import math

import numpy as np

from gyroctl.errors import ParameterError
from gyroctl.spec import SPEC, record

__all__ = ["BOLTZMANN", "NoiseModel", "NoiseStream", "thermomechanical_psd"]

BOLTZMANN = 1.380649e-23
"""The Boltzmann constant k_B [J/K] (SI, exact since 2019)."""


def thermomechanical_psd(plant, temperature: float = 300.0) -> np.ndarray:
    """The dimensionless one-sided PSD matrix ``4 k_B T D* / (m omega0^2 q0^2)``.

    Parameters
    ----------
    plant : DimensionlessParameters
        The gyroscope, with its physical scales.
    temperature : float
        ``T`` [K].

    Returns
    -------
    numpy.ndarray
        2x2 [force units^2 per (1 / time unit)].

    Raises
    ------
    ParameterError
        When the plant's physical scales are unknown.
    """
    scales = getattr(plant, "scales", None)
    if scales is None:
        raise ParameterError("noise.thermomechanical", True, "be false for a dimensionless "
                             "gyroscope (the Brownian force needs the physical scales: "
                             "give [gyroscope], not [gyroscope.dimensionless])")
    m, w0, q0 = scales.mass, scales.omega0, scales.q0
    return 4.0 * BOLTZMANN * temperature * plant.damping / (m * w0**2 * q0**2)


@record(SPEC, "noise")
class NoiseModel:
    """The noise of a run (the ``[noise]`` table; see the module docstring).

    {parameters}
    """

    def force_psd(self, plant) -> np.ndarray:
        """The one-sided PSD matrix of the force noise [force units^2 per 1/time unit].

        Parameters
        ----------
        plant : DimensionlessParameters
            The gyroscope.

        Returns
        -------
        numpy.ndarray
            2x2; zero without the thermomechanical noise.
        """
        if not self.thermomechanical_on(plant):
            return np.zeros((2, 2))
        return thermomechanical_psd(plant, self.temperature)

    def thermomechanical_on(self, plant) -> bool:
        """Whether the Brownian force is on: as given, else for a physical device.

        Parameters
        ----------
        plant : DimensionlessParameters
            The gyroscope.

        Returns
        -------
        bool
        """
        if "thermomechanical" in self.given():
            return bool(self.thermomechanical)
        return getattr(plant, "scales", None) is not None

    @property
    def measures(self) -> bool:
        """Whether the controller's measurements are noisy."""
        return self.position_psd > 0 or self.velocity_psd > 0

    def stream(self, plant, step: float, n_steps: int, run: int = 0) -> NoiseStream:
        """The noise of run ``run``, drawn step by step in chunks.

        Parameters
        ----------
        plant : DimensionlessParameters
            The gyroscope (the damping and scales of the Brownian force).
        step : float
            The simulation step ``h``: every sample is held for one step [-].
        n_steps : int
            The run's length, for the flicker's lowest corner.
        run : int
            Index of the run in a batch.

        Returns
        -------
        NoiseStream
        """
        return NoiseStream(self, plant, step, n_steps, run)


class NoiseStream:
    """Per-step noise samples ``[f0, f1, b, nq0, nq1, ndq0, ndq1]``, drawn in order.

    ``f`` the force [force units], ``b`` the flicker drift of the rate [-], ``n`` the
    measurement noise of ``q`` and ``q'`` [-]; made by :meth:`NoiseModel.stream`.

    Parameters
    ----------
    model : NoiseModel
        The noise.
    plant : DimensionlessParameters
        The gyroscope.
    step : float
        The step ``h`` [-].
    n_steps : int
        The run's length.
    run : int
        Index of the run in a batch.
    """

    def __init__(self, model: NoiseModel, plant, step: float, n_steps: int, run: int = 0):
        self.model = model
        # One generator per component, so that the chunks join into one draw.
        seeds = np.random.SeedSequence(model.seed, spawn_key=(int(run), 1)).spawn(3)
        self._rng_force, self._rng_flicker, self._rng_meas = (
            np.random.default_rng(q) for q in seeds)
        psd = model.force_psd(plant)
        self._force = np.linalg.cholesky(psd / (2.0 * step)) if psd.any() else None
        self._meas = np.sqrt(np.array([model.position_psd] * 2 + [model.velocity_psd] * 2)
                             / (2.0 * step))
        self._pos = 0
        self._tail = np.zeros((0, 7))
        self._flicker = None
        if model.flicker_psd > 0:
            # Corners two per decade, from a decade below the record's lowest
            # frequency to the Nyquist frequency of the step.
            f_lo = 0.1 / (max(n_steps, 1) * step)
            f_hi = 0.5 / step
            n = max(math.ceil(2.0 * math.log10(f_hi / f_lo)) + 1, 2)
            corners = f_lo * (f_hi / f_lo) ** (np.arange(n) / (n - 1))
            ratio = corners[1] / corners[0]
            variance = model.flicker_psd * math.log(ratio)
            self._a = np.exp(-2.0 * math.pi * corners * step)
            self._b = np.sqrt(variance * (1.0 - self._a**2))
            # Each process starts in its stationary distribution.
            self._flicker = self._rng_flicker.standard_normal(n) * math.sqrt(variance)

    def get(self, start: int, stop: int) -> np.ndarray:
        """Samples of steps ``start .. stop - 1``, in order (a range may begin within
        the previous one, from its last step on).

        Parameters
        ----------
        start, stop : int
            Step indices.

        Returns
        -------
        numpy.ndarray
            ``(stop - start, 7)``.
        """
        if stop > self._pos:
            if start > self._pos:
                raise ValueError(f"noise steps {start}..{stop} skip steps from {self._pos}")
            fresh = self._draw(stop - self._pos)
            self._tail = np.concatenate([self._tail, fresh])
            self._pos = stop
        base = self._pos - self._tail.shape[0]
        if start < base:
            raise ValueError(f"noise steps {start}..{stop} out of order")
        # A copy: the caller may add to it, and the tail is read again by the next call.
        out = self._tail[start - base: stop - base].copy()
        self._tail = self._tail[max(stop - 1 - base, 0):]  # what an overlap may reread
        return out

    def _draw(self, n: int) -> np.ndarray:
        out = np.zeros((n, 7))
        if self._force is not None:
            out[:, 0:2] = self._rng_force.standard_normal((n, 2)) @ self._force.T
        if self._flicker is not None:
            from scipy.signal import lfilter

            w = self._rng_flicker.standard_normal((n, self._a.size)) * self._b
            total = np.zeros(n)
            for j, (a, state) in enumerate(zip(self._a, self._flicker, strict=True)):
                y, _ = lfilter([1.0], [1.0, -a], w[:, j], zi=[a * state])
                total += y
                self._flicker[j] = y[-1]
            out[:, 2] = total
        if self.model.measures:
            out[:, 3:7] = self._rng_meas.standard_normal((n, 4)) * self._meas
        return out
