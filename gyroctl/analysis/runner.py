"""Running the gain checks: for one design (:func:`evaluate_checks`), for a config
(:func:`run_checks`), with one verdict (:func:`verdict`) that ``check-gains`` and the
gain map share.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

from gyroctl.analysis.checks import (
    GainCheckSettings,
    check_names,
    fuzzy_band_check,
    hinf_bound_check,
    robust_stability_check,
    surface_decay_check,
    switching_gain_check,
)
from gyroctl.analysis.lmi import SOLVERS, CheckResult
from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign
from gyroctl.parameters import DimensionlessParameters, as_dimensionless
from gyroctl.sources import Disturbance

__all__ = ["CheckContext", "GainReport", "evaluate_checks", "run_checks", "verdict"]


@dataclass(frozen=True)
class CheckContext:
    """Everything the checks need besides the gains.

    Parameters
    ----------
    settings : GainCheckSettings
        The ``[lmi]`` settings; a negative ``disturbance_bound`` entry is taken from
        ``disturbance``.
    disturbance : Disturbance
        The scenario's disturbance (for the bound).
    plant : DimensionlessParameters or PhysicalParameters, optional
        The nominal plant of the linearised loops (default: the paper's gyroscope).
    box : gyroctl.analysis.uncertainty.UncertainBox, optional
        The uncertain plant (default: the ``[uncertainty]`` defaults around ``plant``).
    boundary_layer : float
        ``phi`` of the linearised fixed switching [surface units] (``[analysis]
        boundary_layer``).
    """

    settings: GainCheckSettings = field(default_factory=GainCheckSettings)
    disturbance: Disturbance = field(default_factory=Disturbance)
    plant: DimensionlessParameters | None = None
    box: object = None
    boundary_layer: float = 1.0

    def __post_init__(self):
        from gyroctl.analysis.uncertainty import UncertainBox
        from gyroctl.parameters import PAPER_DIMENSIONLESS

        plant = PAPER_DIMENSIONLESS if self.plant is None else as_dimensionless(self.plant)
        object.__setattr__(self, "plant", plant)
        if self.box is None:
            object.__setattr__(self, "box", UncertainBox(nominal=plant))
        object.__setattr__(self, "settings", self.settings.resolved(self.disturbance))

    @classmethod
    def from_config(cls, config) -> CheckContext:
        """The context of a validated config (``[lmi]``, ``[disturbance]``,
        ``[gyroscope]``, ``[uncertainty]``, ``[analysis] boundary_layer``).

        Parameters
        ----------
        config : gyroctl.config.Config
            The configuration.

        Returns
        -------
        CheckContext
        """
        from gyroctl.analysis.uncertainty import UncertainBox
        from gyroctl.scenario import Scenario

        scenario = Scenario.from_config(config)

        try:
            settings = GainCheckSettings(**config.given_values("lmi"))
        except ParameterError as exc:
            raise config.error("lmi", exc) from None
        unc = {k: v for k, v in config.given_values("uncertainty").items()
               if k in UncertainBox.spec_fields}
        try:
            box = UncertainBox(nominal=scenario.plant, **unc)
        except ParameterError as exc:
            raise config.error("uncertainty", exc) from None
        return cls(settings, scenario.disturbance, scenario.plant, box,
                   config.table("analysis")["boundary_layer"])


def evaluate_checks(design: ControllerDesign, context: CheckContext | None = None, *,
                    values: bool = True, solvers: Sequence[str] = SOLVERS
                    ) -> list[CheckResult]:
    """Run every check that applies to a design (:func:`check_names`).

    Parameters
    ----------
    design : ControllerDesign
        The gains.
    context : CheckContext, optional
        Plant, box, disturbance bound and settings (default: the defaults).
    values : bool, optional
        Compute every value; ``False`` skips the bisection of ``robust_stability``
        (its status is the same), as the gain map does.
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    list of CheckResult
        In :func:`check_names` order.
    """
    ctx = context or CheckContext()
    st = ctx.settings
    phi = ctx.boundary_layer
    out = []
    for name in check_names(design):
        if name == "surface_decay":
            out.append(surface_decay_check(design, st.decay_rate, solvers=solvers))
        elif name == "robust_stability":
            out.append(robust_stability_check(design, ctx.box, boundary_layer=phi,
                                              value=values, solvers=solvers))
        elif name == "hinf_bound":
            out.append(hinf_bound_check(design, ctx.plant, boundary_layer=phi,
                                        solvers=solvers))
        elif name == "switching_gain":
            out.append(switching_gain_check(design, st.disturbance_bound,
                                            approximation_bound=st.approximation_bound))
        else:
            out.append(fuzzy_band_check(design, st.disturbance_bound,
                                        approximation_bound=st.approximation_bound,
                                        surface_tolerance=st.surface_tolerance))
    return out


def verdict(checks: Sequence[CheckResult]) -> str:
    """The verdict of a set of checks: ``feasible`` when every applicable one is.

    Parameters
    ----------
    checks : sequence of CheckResult
        The checks (``not_applicable`` ones are left out).

    Returns
    -------
    str
        ``"feasible"``; else ``"solver_error"`` if any failed to solve, ``"infeasible"``
        if any is infeasible, ``"unverified"`` otherwise.
    """
    statuses = [c.status for c in checks if c.status != "not_applicable"]
    for status in ("solver_error", "infeasible", "unverified"):
        if status in statuses:
            return status
    return "feasible"


@dataclass(frozen=True)
class GainReport:
    """The checks for one configuration.

    Parameters
    ----------
    checks : list of CheckResult
        In :func:`check_names` order.
    seconds : float
        Wall time [s].
    """

    checks: list[CheckResult]
    seconds: float

    @property
    def verdict(self) -> str:
        """See :func:`verdict`."""
        return verdict(self.checks)

    @property
    def feasible(self) -> bool:
        """Whether every applicable check is feasible."""
        return self.verdict == "feasible"

    def as_dict(self) -> dict:
        """The JSON of ``gyroctl check-gains --json``."""
        return {"feasible": self.feasible, "verdict": self.verdict,
                "checks": [c.as_dict() for c in self.checks]}


def run_checks(config, *, solvers: Sequence[str] = SOLVERS) -> GainReport:
    """Run the checks for a validated config.

    Parameters
    ----------
    config : gyroctl.config.Config
        The configuration (``[controller]``, ``[uncertainty]``, ``[analysis]``
        ``boundary_layer``, ``[disturbance]``, ``[lmi]``).
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    GainReport
    """
    from gyroctl.scenario import Scenario

    start = time.perf_counter()
    design = Scenario.from_config(config).design
    checks = evaluate_checks(design, CheckContext.from_config(config), solvers=solvers)
    return GainReport(checks, time.perf_counter() - start)
