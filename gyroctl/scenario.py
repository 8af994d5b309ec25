"""A simulation scenario built from a validated config: plant, controller, signals.

:meth:`Scenario.from_config` turns the ``[gyroscope]``, ``[controller]``,
``[reference]``, ``[disturbance]``, ``[rate]`` and ``[simulation]`` tables into the objects the
simulation takes, and reports a value that the objects reject as a config error
naming the table, the key and the value.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from gyroctl.config import Config
from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign
from gyroctl.noise import NoiseModel
from gyroctl.parameters import DimensionlessParameters, as_dimensionless
from gyroctl.readout import Readout
from gyroctl.sampling import Sampling
from gyroctl.simulation import ClosedLoopResponse, SimulationSettings, simulate
from gyroctl.sources import Disturbance, RateProfile, Reference

__all__ = ["Scenario"]

@dataclass(frozen=True)
class Scenario:
    """Everything one closed-loop simulation needs.

    Parameters
    ----------
    plant : DimensionlessParameters
        The gyroscope: the true plant, and the controller's nominal model (the design's
        ``model`` is ``None``, so it follows the plant: one rule in Python and in the
        command line).
    design : ControllerDesign
        The controller.
    reference : Reference
        The reference trajectory.
    disturbance : Disturbance
        The disturbance.
    settings : SimulationSettings
        Horizon, step, method, engine, initial state ``x0``.
    rate : RateProfile
        The true rate profile (constant: the plant's ``omega_z``).
    readout : Readout or None
        The rate readout, when ``[readout]`` is given.
    noise : NoiseModel or None
        The noise, when ``[noise]`` is given.
    sampling : Sampling or None
        The sampled-data controller, when ``[sampling]`` is given.
    """

    plant: DimensionlessParameters
    design: ControllerDesign
    reference: Reference
    disturbance: Disturbance
    settings: SimulationSettings
    rate: RateProfile = dataclasses.field(default_factory=RateProfile)
    readout: Readout | None = None
    noise: NoiseModel | None = None
    sampling: Sampling | None = None

    @classmethod
    def from_config(cls, config: Config) -> Scenario:
        """Build from a validated :class:`~gyroctl.config.Config`.

        Parameters
        ----------
        config : Config
            A configuration from :func:`~gyroctl.config.load_config`.

        Returns
        -------
        Scenario

        Raises
        ------
        ConfigError
            If a value is rejected, naming ``table.key`` and the value.
        """
        plant = as_dimensionless(config.gyroscope)

        def build(table, factory):
            try:
                return factory(**config.given_values(table))
            except ParameterError as exc:
                raise config.error(table, exc) from None

        design = build("controller", lambda **values: ControllerDesign.from_config(values))
        reference = build("reference", Reference)
        disturbance = build("disturbance", Disturbance)
        settings = build("simulation", SimulationSettings)
        folder = config.path.parent if config.path is not None else "."
        rate = build("rate", lambda **values: RateProfile(**_resolve_file(values, folder)))
        try:
            settings.steps_per_sample(disturbance)
        except ParameterError as exc:
            raise config.error("disturbance", exc, "sample_time") from None
        readout = build("readout", Readout) if config.has("readout") else None
        noise = build("noise", NoiseModel) if config.has("noise") else None
        if noise is not None and noise.thermomechanical_on(plant) \
                and getattr(plant, "scales", None) is None:
            raise config.error("noise", ParameterError(
                "thermomechanical", True, "be false for a dimensionless gyroscope (the "
                "Brownian force needs the physical scales)")) from None
        sampling = build("sampling", Sampling) if config.has("sampling") else None
        if sampling is not None:
            try:
                sampling.steps(plant, settings.step)
            except ParameterError as exc:
                raise config.error("sampling", exc) from None
        return cls(plant, design, reference, disturbance, settings, rate, readout, noise,
                   sampling)

    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            New values of fields, by name (``plant``, ``design``, ...).

        Returns
        -------
        Scenario
        """
        return dataclasses.replace(self, **changes)

    def simulate(self, design: ControllerDesign | None = None, *, run: int = 0,
                 **setting_changes) -> ClosedLoopResponse:
        """Simulate this scenario (optionally with another design).

        Parameters
        ----------
        design : ControllerDesign, optional
            Replaces :attr:`design`.
        run : int
            Run index (random disturbance stream).
        **setting_changes
            Fields of :class:`~gyroctl.simulation.SimulationSettings` to change.

        Returns
        -------
        ClosedLoopResponse
        """
        return simulate(
            design or self.design, plant=self.plant, reference=self.reference,
            disturbance=self.disturbance, settings=self.settings, run=run, rate=self.rate,
            readout=self.readout, noise=self.noise, sampling=self.sampling,
            **setting_changes,
        )


def _resolve_file(values: dict, folder) -> dict:
    """``[rate] file`` relative to the config file's folder."""
    import os

    file = values.get("file")
    if file and not os.path.isabs(file):
        values = {**values, "file": os.path.join(os.fspath(folder), file)}
    return values
