"""Sampled-data controllers: the sample time, the hold, the delay, the converters.

The ``[sampling]`` table (its presence switches sampling on). A sampled controller
runs every ``N = T / h`` simulation steps: it reads the state at the sample instant
(positions through an ADC of ``adc_bits`` over ``[-adc_full_scale, adc_full_scale]``),
computes ``u`` and its state derivative, advances its state by forward Euler at the
sample time ``T`` (its integrals and adaptive laws), and holds ``u`` until the next
sample (zero-order hold), after ``delay`` samples (0 or 1) and a DAC of ``dac_bits``.
The plant runs at the simulation step by RK4 with the held ``u``: a multi-rate loop
on both engines (python-control's documented pattern for sampled-data loops:
blocks stepped at the fine step, the controller updated every ``N`` steps).

A sign-type sliding-mode law under sample-and-hold has a quasi-sliding band of order
``T`` (V. I. Utkin, J. Guldner and J. Shi, *Sliding Mode Control in
Electro-Mechanical Systems*, 1999, Ch. 9; a design that accounts for the sampling
reaches ``O(T^2)``: W.-C. Su, S. V. Drakunov and U. Ozguner, *IEEE TAC* 45 (2000)
482); ``surface_band`` measures it.
"""

from __future__ import annotations

from gyroctl.errors import ParameterError
from gyroctl.spec import SPEC, record

__all__ = ["Observer", "Sampling", "observer_design"]


@record(SPEC, "sampling")
class Sampling:
    """A sampled-data controller's timing and converters (the ``[sampling]`` table).

    {parameters}

    Raises
    ------
    ParameterError
        For both ``sample_time`` and ``sample_rate_hz`` given.
    """

    def _check(self):
        given = self.given()
        if "sample_time" in given and "sample_rate_hz" in given and self.sample_rate_hz:
            raise ParameterError("sample_rate_hz", self.sample_rate_hz,
                                 "not be given with sample_time (give one of them)")

    def period(self, plant) -> float:
        """The sample time ``T`` [time units]: ``sample_time``, or ``omega0 / rate``.

        Parameters
        ----------
        plant : DimensionlessParameters
            The gyroscope (its scales, for ``sample_rate_hz``).

        Returns
        -------
        float

        Raises
        ------
        ParameterError
            For ``sample_rate_hz`` without physical scales.
        """
        if not self.sample_rate_hz:
            return self.sample_time
        scales = getattr(plant, "scales", None)
        if scales is None:
            raise ParameterError("sample_rate_hz", self.sample_rate_hz, "come with the "
                                 "physical scales ([gyroscope]); give sample_time instead")
        return scales.omega0 / self.sample_rate_hz

    def steps(self, plant, step: float) -> int:
        """Simulation steps per sample, ``N = T / h``.

        Parameters
        ----------
        plant : DimensionlessParameters
            The gyroscope.
        step : float
            The simulation step ``h`` [time units].

        Returns
        -------
        int

        Raises
        ------
        ParameterError
            When ``T`` is not a whole multiple of the step.
        """
        period = self.period(plant)
        ratio = period / step
        if abs(ratio - round(ratio)) > 1e-9 * max(ratio, 1.0) or round(ratio) < 1:
            key = "sample_rate_hz" if self.sample_rate_hz else "sample_time"
            raise ParameterError(key, getattr(self, key), f"give a sample time that is a "
                                 f"whole multiple of the step ({step!r}); it gives "
                                 f"{period:.6g}")
        return round(ratio)

    def quantisation(self) -> tuple[float, float, float, float]:
        """``(adc_bits, adc_full_scale, dac_bits, dac_full_scale)`` for the engine."""
        return (float(self.adc_bits), self.adc_full_scale, float(self.dac_bits),
                self.dac_full_scale)


class Observer:
    """The observer of a position-only sampled controller, ready for the engines.

    Made by :func:`observer_design`. ``mode`` 0: full-state measurement (no observer);
    1: a current estimator ``x_hat = x_bar + M (y - C x_bar)``, ``x_bar+ = Ad x_hat +
    Bd u`` (Kalman or Luenberger); 2: a filtered differentiator
    ``v <- v + alpha ((y - y_prev) / T - v)``.

    Parameters
    ----------
    mode : int
        0, 1 or 2, as above.
    ad, bd, gain : numpy.ndarray
        ``Ad`` (4x4), ``Bd`` (4x2) of the zoh-discretised nominal model and the
        current-form gain ``M`` (4x2) (zeros unless ``mode == 1``).
    alpha : float
        The differentiator's filter coefficient ``1 - exp(-w_f T)``.
    """

    def __init__(self, mode, ad, bd, gain, alpha):
        import numpy as np

        self.mode = int(mode)
        self.ad, self.bd, self.gain = (np.asarray(a, dtype=float) for a in (ad, bd, gain))
        self.alpha = float(alpha)

    def as_array(self):
        """``[Ad (16), Bd (8), M (8), alpha]``, row-major: the engine's vector."""
        import numpy as np

        return np.concatenate([self.ad.ravel(), self.bd.ravel(), self.gain.ravel(),
                               [self.alpha]])


def observer_design(sampling: Sampling, nominal, period: float) -> Observer:
    """The observer that ``sampling`` asks for, on the nominal model at sample time T.

    The continuous nominal model ``x = [q, q']``, ``x' = A x + B (u + d)``, ``y = C x =
    q`` is discretised with a zero-order hold (``control.sample_system``). A Kalman
    filter takes the steady-state covariance ``P`` of ``control.dlqe(Ad, Bd, C, Q, R)``
    (the force disturbance entering like ``u``) and the current-form gain
    ``M = P C^T (C P C^T + R)^-1``; a Luenberger observer places the poles of the
    predictor ``Ad - L C`` at ``exp(s T)`` (``control.place``) and takes ``M = Ad^-1 L``.

    Parameters
    ----------
    sampling : Sampling
        The measurement, the observer and its keys.
    nominal : DimensionlessParameters
        The controller's nominal model.
    period : float
        The sample time ``T`` [time units].

    Returns
    -------
    Observer

    Raises
    ------
    ParameterError
        When the Luenberger poles cannot be placed (``control.place`` refuses them).
    """
    import math

    import numpy as np

    zeros = (np.zeros((4, 4)), np.zeros((4, 2)), np.zeros((4, 2)))
    if sampling.measurement == "full":
        return Observer(0, *zeros, 0.0)
    if sampling.observer == "differentiator":
        return Observer(2, *zeros, 1.0 - math.exp(-sampling.differentiator_bandwidth
                                                  * period))
    import control

    a = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-nominal.stiffness, -nominal.damping_coriolis()]])
    b = np.vstack([np.zeros((2, 2)), np.eye(2)])
    c = np.hstack([np.eye(2), np.zeros((2, 2))])
    disc = control.sample_system(control.ss(a, b, c, np.zeros((2, 2))), period,
                                 method="zoh")
    ad, bd = np.asarray(disc.A), np.asarray(disc.B)
    if sampling.observer == "kalman":
        q_force, r_pos = sampling.kalman_weights
        _, p, _ = control.dlqe(ad, bd, c, q_force * np.eye(2), r_pos * np.eye(2))
        p = np.asarray(p)
        gain = p @ c.T @ np.linalg.inv(c @ p @ c.T + r_pos * np.eye(2))
    else:
        poles = np.exp(np.asarray(sampling.observer_poles) * period)
        try:
            predictor = np.asarray(control.place(ad.T, c.T, poles)).T
        except Exception as exc:  # control.place's own refusal, named
            raise ParameterError("observer_poles", sampling.observer_poles,
                                 f"be placeable ({exc})") from None
        gain = np.linalg.solve(ad, predictor)
    return Observer(1, ad, bd, gain, 0.0)
