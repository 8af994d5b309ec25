"""A simulation scenario built from a validated config: plant, controller, signals.

:meth:`Scenario.from_config` turns the ``[gyroscope]``, ``[controller]``,
``[reference]``, ``[disturbance]`` and ``[simulation]`` tables into the objects the
simulation takes, and reports a value that the objects reject as a config error
naming the table, the key and the value.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from gyroctl.config import Config
from gyroctl.errors import ParameterError
from gyroctl.laws.design import CONFIG_KEYS, ControllerDesign
from gyroctl.parameters import DimensionlessParameters, as_dimensionless
from gyroctl.simulation import ClosedLoopResponse, SimulationSettings, simulate
from gyroctl.sources import Disturbance, Reference

__all__ = ["Scenario"]

_FIELD_TO_KEY = {field: key for key, field in CONFIG_KEYS.items()}


@dataclass(frozen=True)
class Scenario:
    """Everything one closed-loop simulation needs.

    Parameters
    ----------
    plant : DimensionlessParameters
        The gyroscope (true plant, and the nominal model of the design).
    design : ControllerDesign
        The controller.
    reference : Reference
        The reference trajectory.
    disturbance : Disturbance
        The disturbance.
    settings : SimulationSettings
        Horizon, step, method, engine.
    x0 : tuple of 4 floats
        Initial plant state [-].
    """

    plant: DimensionlessParameters
    design: ControllerDesign
    reference: Reference
    disturbance: Disturbance
    settings: SimulationSettings
    x0: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)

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

        def build(table, factory, rename=lambda f: f):
            try:
                return factory()
            except ParameterError as exc:
                raise config.error(table, exc, rename(exc.field)) from None

        ctrl = config.table("controller")
        design = build("controller", lambda: ControllerDesign.from_config(ctrl, plant),
                       lambda f: _FIELD_TO_KEY.get(f, f))
        ref = config.table("reference")
        reference = build("reference", lambda: Reference(**ref))
        dist = config.table("disturbance")
        disturbance = build("disturbance", lambda: Disturbance(**dist))
        sim = config.table("simulation")
        x0 = tuple(sim.pop("initial_state"))
        settings = build("simulation", lambda: SimulationSettings(**sim))
        build("disturbance", lambda: settings.steps_per_sample(disturbance.sample_time),
              lambda f: "sample_time")
        return cls(plant, design, reference, disturbance, settings, x0)

    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed."""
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
            disturbance=self.disturbance, x0=self.x0, settings=self.settings, run=run,
            **setting_changes,
        )
