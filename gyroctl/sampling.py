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

__all__ = ["Sampling"]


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
