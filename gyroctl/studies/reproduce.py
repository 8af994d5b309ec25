"""The reproduction of Sec. IV of Chu, Fei and Hou (2019): all three controllers on the
paper's scenario, the paper's Fig. 4-11, the metrics and a report that checks each of
the paper's claims (Sec. IV; the docs page "Theory and departures from the paper").

Where a claim does not hold with the paper's values, a second, clearly labelled run
(``adjusted``) shows what makes it hold, and says what was changed
(:data:`ADJUSTMENTS`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from gyroctl.config import Config, load_config
from gyroctl.laws.paper import fuzzy_reach
from gyroctl.scenario import Scenario
from gyroctl.simulation import ClosedLoopResponse
from gyroctl.spec import PAPER_KINDS

__all__ = ["ADJUSTMENTS", "CLAIMS", "Reproduction", "reproduce"]

ADJUSTMENTS = {
    "nbpidgsmc": {"rbf_linear": True, "F": 2000.0},
    "nbpidgsmfc": {"rbf_linear": True, "F": 2000.0,
                   "fuzzy_centres": (-1.0, 0.0, 1.0), "fuzzy_width": 0.5,
                   "theta0": (-200.0, 0.0, 200.0)},
}
"""What the ``adjusted`` run changes, per controller, and why:

* ``rbf_linear = True``: four linear features (the scaled state) beside the Gaussians.
  ``Gamma(X) = -M q' - K q`` is linear in the state, so the network can then represent
  it exactly (approximation error ``eps = 0``); the 81 Gaussians alone cannot on the
  range of the reference.
* ``F = 2000`` (paper: 50): with ``F = 50`` the weights learn only
  while ``|S|`` is large; once the loop slides, ``S ~ 0`` and ``W_hat' = F phi S`` stops.
* fuzzy memberships at ``-1, 0, 1`` with width 0.5 (paper: ``-10, 0, 10``, width 5):
  the surface under the fuzzy term stays within a few units, where the paper's
  memberships are all nearly equal and give the term little slope;
* ``theta0 = (-200, 0, 200)``: the fuzzy term starts as a switching of amplitude 200,
  above the corrected sliding condition ``rho > 2 (E + eps_b)`` with the 3-sigma bound
  ``E = 30`` per axis and the estimate error of the first time units.
"""

# Each claim: (key, text, figure, criterion text, test on the metrics).
CLAIMS = (
    ("tracking", "Fig. 5-6: position tracking of both axes is accurate; the error is small",
     "fig05_tracking.png, fig06_tracking_errors.png",
     "NBPIDGSMFC rms tracking error after the transient <= 1 % of the reference "
     "amplitude on both axes"),
    ("chattering", "Fig. 7 vs Fig. 8: with the fuzzy term the control is smooth; with the "
     "fixed switching gain rho = 100 it chatters",
     "fig07_control_nbpidgsmfc.png, fig08_control_nbpidgsmc.png",
     "NBPIDGSMFC chattering index (total variation of u per unit time) <= half of "
     "NBPIDGSMC's on both axes"),
    ("surface", "Fig. 9: the sliding surface reaches zero fast and stays there",
     "fig09_surfaces.png",
     "NBPIDGSMFC abs(S) within the reaching band (1.0) for good by t = 1 on both axes"),
    ("estimate", "Fig. 10: the RBF output almost overlaps the true Gamma(X)",
     "fig10_rbf_estimate.png",
     "NBPIDGSMFC rms(Gamma - Gamma_hat) after the transient <= 10 % of rms(Gamma)"),
    ("theta", "Fig. 11: the fuzzy parameters theta_hat converge to constants",
     "fig11_theta.png",
     "NBPIDGSMFC theta_hat changes by <= 1 % of the fuzzy term's initial reach "
     "(max abs(theta0) for the normalised basis) over the last quarter of the run"),
)
"""The paper's claims checked by the report."""


@dataclass
class Reproduction:
    """The runs of a reproduction and the verdicts on the paper's claims.

    Parameters
    ----------
    scenario : Scenario
        The scenario (the paper's by default).
    runs : dict
        ``kind -> ClosedLoopResponse`` with the paper's values.
    adjusted : dict
        ``kind -> ClosedLoopResponse`` of the adjusted runs.
    verdicts : list of dict
        One per claim: ``claim``, ``figure``, ``criterion``, ``holds`` (paper's values),
        ``holds_adjusted``, ``measured``, ``measured_adjusted``.
    seconds : float
        Wall time of the simulations [s].
    """

    @property
    def diverged(self) -> list[str]:
        """Names of the runs that diverged (``"adjusted nbpidgsmc"`` for an adjusted one)."""
        return [("adjusted " if adj else "") + kind
                for adj, group in ((False, self.runs), (True, self.adjusted))
                for kind, resp in group.items() if resp.diverged]

    scenario: Scenario
    runs: dict[str, ClosedLoopResponse]
    adjusted: dict[str, ClosedLoopResponse]
    verdicts: list[dict] = field(default_factory=list)
    seconds: float = 0.0


def _rms_gamma(resp: ClosedLoopResponse) -> np.ndarray:
    mask = resp.time >= resp.settings.transient
    return np.array([math.sqrt(float(np.mean(resp.signal(f"gamma[{i}]")[mask] ** 2)))
                     for i in range(2)])


def _judge(key: str, fc: ClosedLoopResponse, fixed: ClosedLoopResponse, scenario: Scenario):
    m = fc.metrics
    amp = np.abs(np.asarray(scenario.reference.amplitude))
    if key == "tracking":
        value = m["rms_error"]
        holds = value is not None and bool(np.all(np.asarray(value) <= 0.01 * amp))
        return holds, {"rms_error": value}
    if key == "chattering":
        a, b = m["chattering_index"], fixed.metrics["chattering_index"]
        ratio = None if a is None or b is None or 0.0 in b else [
            x / y for x, y in zip(a, b, strict=True)]
        holds = ratio is not None and all(r <= 0.5 for r in ratio)
        return holds, {"chattering_index_nbpidgsmfc": a, "chattering_index_nbpidgsmc": b,
                       "ratio": ratio}
    if key == "surface":
        reach = m["reaching_time"]
        holds = reach is not None and all(r is not None and r <= 1.0 for r in reach)
        return holds, {"reaching_time": reach, "surface_peak": m["surface_peak"]}
    if key == "estimate":
        err = m["dynamics_estimate_rms_error"]
        rel = None if err is None else (np.asarray(err) / _rms_gamma(fc)).tolist()
        holds = rel is not None and all(r <= 0.10 for r in rel)
        return holds, {"dynamics_estimate_rms_error": err, "relative": rel}
    drift = m["theta_drift"]
    reach = fuzzy_reach(scenario.design)
    holds = drift is not None and all(d <= 0.01 * reach for d in drift)
    return holds, {"theta_drift": drift}


def reproduce(config: Config | None = None, *, scenario: Scenario | None = None) -> Reproduction:
    """Run the paper's scenario with all three controllers, and the adjusted runs.

    Parameters
    ----------
    config : Config, optional
        Default: the built-in defaults (the paper's scenario). The ``[controller]``
        gains apply to all three kinds; ``kind`` is ignored.
    scenario : Scenario, optional
        Use this scenario instead of the one built from ``config``.

    Returns
    -------
    Reproduction
    """
    scenario = scenario or Scenario.from_config(config or load_config())
    start = time.perf_counter()
    runs = {kind: scenario.simulate(scenario.design.for_kind(kind)) for kind in PAPER_KINDS}
    adjusted = {
        kind: scenario.simulate(scenario.design.for_kind(kind).replace(**changes))
        for kind, changes in ADJUSTMENTS.items()
    }
    seconds = time.perf_counter() - start
    verdicts = []
    for key, text, figure, criterion in CLAIMS:
        holds, measured = _judge(key, runs["nbpidgsmfc"], runs["nbpidgsmc"], scenario)
        holds_adj, measured_adj = _judge(key, adjusted["nbpidgsmfc"], adjusted["nbpidgsmc"],
                                         scenario)
        verdicts.append({"key": key, "claim": text, "figure": figure, "criterion": criterion,
                         "holds": holds, "measured": measured,
                         "holds_adjusted": holds_adj, "measured_adjusted": measured_adj})
    return Reproduction(scenario, runs, adjusted, verdicts, seconds)
