"""The ``analyze`` study: the plant, the controllers' linearised loops, uncertainty.

:func:`analyze` reads the ``[gyroscope]``, ``[controller]``, ``[analysis]`` and
``[uncertainty]`` tables and computes

* the plant's frequency figures (:func:`gyroctl.analysis.analyze_plant`): Bode data of
  the 2x2 ``u -> q``, singular values, H-infinity norm, coupling, pole migration
  with ``omega_z``;
* for each chosen kind (by default BPIDGSMC, NBPIDGSMC and NBPIDGSMFC; the baselines
  on request) with the configured gains, the linearised loop's poles, margins and
  norms (:func:`gyroctl.analysis.analyze_loop`);
* the loops over the uncertain box (:func:`gyroctl.analysis.uncertainty.evaluate_uncertainty`);
* with ``[sampling]``, each loop as a sampled-data loop (:mod:`gyroctl.analysis.sampled`):
  its stability and disk margin beside the continuous ones.

:func:`write_analysis` writes the figures, ``analysis.json`` and ``samples.csv``.
An unstable loop is a finding (``stable: false``, ``null`` margins), not an error.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gyroctl.analysis import (
    GridSettings,
    LoopAnalysis,
    PlantAnalysis,
    analyze_loop,
    analyze_plant,
    linear_loop,
)
from gyroctl.analysis.uncertainty import RELATIVE_ENTRIES, UncertainBox, UncertaintyResult
from gyroctl.analysis.uncertainty import evaluate_uncertainty as _evaluate
from gyroctl.config import Config, load_config
from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign
from gyroctl.spec import PAPER_KINDS

__all__ = ["Analysis", "AnalysisSettings", "analyze"]

_GRID_KEYS = ("omega_min", "omega_max", "points_per_decade", "resonance_points",
              "resonance_span", "damping_threshold")


@dataclass(frozen=True)
class AnalysisSettings:
    """What ``[analysis]`` and ``[uncertainty]`` ask for, validated.

    Parameters
    ----------
    design : ControllerDesign
        The ``[controller]`` gains, applied to each of the three kinds, with the
        configured gyroscope as its nominal model.
    boundary_layer : float
        ``phi`` of the linearised switching term [surface units].
    grid : GridSettings
        The frequency grid.
    omega_z_sweep : numpy.ndarray
        Rates of the pole migration [-].
    box : UncertainBox
        The uncertain plant.
    samples, seed, points_per_decade : int
        Random points, their seed, the sample grid density [-].
    """

    design: ControllerDesign
    boundary_layer: float | None
    grid: GridSettings
    omega_z_sweep: np.ndarray
    box: UncertainBox
    samples: int
    seed: int
    points_per_decade: int

    @classmethod
    def from_config(cls, config: Config) -> AnalysisSettings:
        """Build from a validated config, reporting rejected values as config errors.

        Parameters
        ----------
        config : Config
            From :func:`~gyroctl.config.load_config`.

        Returns
        -------
        AnalysisSettings

        Raises
        ------
        ConfigError
            Naming ``table.key`` and the value.
        """
        from gyroctl.scenario import Scenario

        scenario = Scenario.from_config(config)  # validates [controller] et al.
        design = scenario.design.replace(model=scenario.plant)
        an = config.table("analysis")
        unc = config.table("uncertainty")
        try:
            grid = GridSettings(**{k: an[k] for k in _GRID_KEYS})
        except ParameterError as exc:
            raise config.error("analysis", exc) from None
        lo, hi, count = an["omega_z_sweep"]
        sweep = an["omega_z_sweep"]
        if not (count == int(count) and 2 <= count <= 10_001):
            raise config.error("analysis", ParameterError(
                "omega_z_sweep", sweep,
                "be [min, max, count] with count an integer from 2 to 10001")) from None
        if lo > hi:
            raise config.error("analysis", ParameterError(
                "omega_z_sweep", sweep, "be [min, max, count] with min <= max")) from None
        try:
            box = UncertainBox(nominal=design.model, omega_z=tuple(unc["omega_z"]),
                               **{k: unc[k] for k in RELATIVE_ENTRIES})
        except ParameterError as exc:
            raise config.error("uncertainty", exc) from None
        return cls(design, an["boundary_layer"], grid, np.linspace(lo, hi, int(count)),
                   box, unc["samples"], unc["seed"], unc["points_per_decade"])


@dataclass(frozen=True)
class Analysis:
    """Everything ``gyroctl analyze`` computes.

    Parameters
    ----------
    settings : AnalysisSettings
        What was asked.
    plant : PlantAnalysis
        The plant's figures.
    loops : dict
        Kind -> :class:`~gyroctl.analysis.LoopAnalysis` of the nominal loop.
    uncertainty : UncertaintyResult
        The loops over the box.
    seconds : float
        Wall time of the computation [s].
    sampled : dict or None
        Kind -> :func:`gyroctl.analysis.sampled.analyze_sampled_loop` of the sampled
        loop, when ``[sampling]`` is given (beside the continuous ``loops``).
    """

    settings: AnalysisSettings
    plant: PlantAnalysis
    loops: dict[str, LoopAnalysis]
    uncertainty: UncertaintyResult
    seconds: float
    sampled: dict | None = None

    def as_dict(self) -> dict:
        """The content of ``analysis.json`` (strict JSON after :mod:`gyroctl.app.formats`)."""
        st = self.settings
        return {
            "units": "dimensionless: time t* = omega0 t, frequencies in rad per time unit "
                     "(keys ending in _hz, _s are SI)",
            "plant": self.plant.as_dict(),
            "loops": {k: a.as_dict() for k, a in self.loops.items()},
            "uncertainty": self.uncertainty.as_dict(),
            "sampled": self.sampled,
            "settings": {
                "boundary_layer": st.boundary_layer,
                "grid": st.grid.as_kwargs(),
                "omega_z_sweep": st.omega_z_sweep.tolist(),
                "uncertainty_points_per_decade": st.points_per_decade,
            },
            "analysis_wall_seconds": self.seconds,
        }


def analyze(config: Config | None = None, kinds: Sequence[str] = PAPER_KINDS) -> Analysis:
    """Run the whole analysis for a configuration.

    Parameters
    ----------
    config : Config, optional
        Default: the built-in defaults.
    kinds : sequence of str, optional
        The controller kinds whose linearised loops are analysed, nominal and over the
        uncertain box: any registered kinds, the baselines (``pid``, ``smc``, ``lqr``)
        included. Default: the paper's three.

    Returns
    -------
    Analysis

    Raises
    ------
    ParameterError
        For an unknown kind, or none.
    """
    from gyroctl.laws.registry import kinds as registered

    kinds = tuple(kinds)
    if not kinds:
        raise ParameterError("kinds", "()", "name at least one controller kind")
    for kind in kinds:
        if kind not in registered():
            raise ParameterError("kinds", kind, "be one of " + ", ".join(registered()))
    start = time.perf_counter()
    config = config or load_config(kinds=kinds)
    st = AnalysisSettings.from_config(config)
    plant = analyze_plant(st.design.model, grid=st.grid, omega_z_sweep=st.omega_z_sweep)
    loops = {}
    for kind in kinds:
        loop = linear_loop(st.design.for_kind(kind), boundary_layer=st.boundary_layer)
        loops[kind] = analyze_loop(loop, grid=st.grid)
    unc = _evaluate(st.design, st.box, samples=st.samples, seed=st.seed,
                    boundary_layer=st.boundary_layer, grid=st.grid,
                    points_per_decade=st.points_per_decade, kinds=kinds)
    sampled = None
    if config.has("sampling"):
        from gyroctl.analysis.sampled import analyze_sampled_loop, sampled_loop
        from gyroctl.scenario import Scenario

        sampling = Scenario.from_config(config).sampling
        sampled = {kind: analyze_sampled_loop(sampled_loop(
            st.design.for_kind(kind), sampling, boundary_layer=st.boundary_layer))
            for kind in kinds}
    return Analysis(st, plant, loops, unc, time.perf_counter() - start, sampled)
