"""The ``compare`` study: several controllers on the same scenario, side by side.

Every controller sees the same reference and the same disturbance realisations:
run ``i`` draws its disturbance from ``SeedSequence(seed).spawn(N)[i]``
(common random numbers), so differences between rows are the controllers', not the
draws'. With ``uncertain = M``, ``M`` more runs close each loop around plants
sampled from the ``[uncertainty]`` box, the controllers keeping the nominal model.

Each row gives, over the runs, the mean of each metric with a 95 % Student-t interval
(``mean +- t(0.975, n - 1) s / sqrt(n)``, ``s`` the sample standard deviation), the
worst peak error after the transient, and, once per controller, the disk margin and
the H-infinity norm ``d -> e`` of its linearised loop and the ``check-gains`` verdict
where the checks apply.

The built-in kinds run on the fast engine in batches; a user's python-control
system runs on the python-control engine, one run at a time.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import control
import numpy as np

from gyroctl.config import Config, load_config
from gyroctl.errors import ParameterError
from gyroctl.scenario import Scenario

__all__ = ["Comparison", "compare", "interval"]

STATISTICS = ("rms_error", "control_rms_steady", "control_peak_steady",
              "chattering_index", "reaching_time", "surface_band")
"""Metrics summarised as a mean with a 95 % interval over the runs."""


def interval(values, level: float = 0.95) -> tuple[float | None, float | None, float | None]:
    """The mean of some values and its Student-t confidence interval.

    Parameters
    ----------
    values : array_like
        The samples (NaN entries are left out).
    level : float, optional
        Confidence level [-].

    Returns
    -------
    tuple
        ``(mean, low, high)``; ``None`` where undefined (no samples; one sample has
        a mean and no interval).
    """
    from scipy import stats

    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None, None, None
    mean = float(v.mean())
    if v.size < 2:
        return mean, None, None
    half = float(stats.t.ppf(0.5 + level / 2, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return mean, mean - half, mean + half


@dataclass(frozen=True)
class Comparison:
    """What ``gyroctl compare`` computes.

    Parameters
    ----------
    names : list of str
        The controllers, in order (a kind, or a user system's name).
    rows : list of dict
        One per controller: ``controller``, ``engine``, ``runs``, ``diverged``, for
        each metric of :data:`STATISTICS` and axis ``<metric>_<x|y>_mean``, ``_low``,
        ``_high``, ``max_error_<x|y>`` (the worst over the runs), ``disk_margin``,
        ``hinf_d_to_e`` and ``check_gains`` (a verdict, or ``None``).
    examples : dict
        Controller name -> the :class:`~gyroctl.simulation.ClosedLoopResponse` of
        run 0, for the figures.
    runs : int
        Disturbance realisations on the nominal plant.
    uncertain : int
        Runs on sampled plants.
    seconds : float
        Wall time [s].
    """

    names: list
    rows: list
    examples: dict
    runs: int
    uncertain: int
    seconds: float

    def as_dict(self) -> dict:
        """The JSON of ``gyroctl compare --json`` and ``comparison.json``."""
        return {"runs": self.runs, "uncertain": self.uncertain, "controllers": self.rows}


def _summarise(name, engine, metrics: list[dict], diverged, loop_figures, verdict) -> dict:
    row = {"controller": name, "engine": engine, "runs": len(metrics),
           "diverged": int(np.sum(diverged))}
    for key in STATISTICS:
        for axis, label in enumerate("xy"):
            vals = [m[key][axis] if m[key] is not None and m[key][axis] is not None
                    else np.nan for m in metrics]
            mean, low, high = interval(vals)
            row[f"{key}_{label}_mean"] = mean
            row[f"{key}_{label}_low"] = low
            row[f"{key}_{label}_high"] = high
    for axis, label in enumerate("xy"):
        peaks = [m["max_error"][axis] for m in metrics if m["max_error"] is not None]
        row[f"max_error_{label}"] = float(max(peaks)) if peaks else None
    row.update(loop_figures)
    row["check_gains"] = verdict
    return row


def _rate_figures(resp, scenario) -> dict:
    """Rms errors of run 0's rate readout and, where the controller has one, of its
    online estimate ``omega_z_hat``, after the transient and the readout's window."""
    start = max(scenario.settings.transient, scenario.readout.window)
    late = resp.time >= start
    true = resp.signal("omega_z")[late]
    out = {}
    for key, name in (("rate_readout_rms_error", "omega_z_readout"),
                      ("rate_estimate_rms_error", "omega_z_hat")):
        if name in resp.output_labels and late.any() and not resp.diverged:
            err = resp.signal(name)[late] - true
            out[key] = float(np.sqrt(np.mean(err**2)))
        else:
            out[key] = None
    return out


def _loop_figures(design, plant, boundary_layer) -> dict:
    """Disk margin and H-inf d -> e of the linearised loop (None where undefined)."""
    from gyroctl.analysis import linear_loop

    try:
        loop = linear_loop(design, plant, boundary_layer=boundary_layer)
    except ParameterError:
        return {"disk_margin": None, "hinf_d_to_e": None}
    return _loop_of(loop)


def _loop_of(loop) -> dict:
    from gyroctl.analysis import analyze_loop

    a = analyze_loop(loop, channels=False)
    return {"disk_margin": a.disk.alpha if a.stable else None, "hinf_d_to_e": a.hinf_d_to_e}


def compare(config: Config | None = None, kinds=None, *, controllers=(), runs: int = 10,
            uncertain: int = 0, checks: bool = True) -> Comparison:
    """Run several controllers on the configured scenario.

    Parameters
    ----------
    config : Config, optional
        The scenario (``[gyroscope]``, ``[controller]`` gains, ``[reference]``,
        ``[disturbance]``, ``[simulation]``, ``[uncertainty]``, ``[lmi]``); default the
        built-in one.
    kinds : sequence of str, optional
        Registered kinds, with the ``[controller]`` gains each uses (default: the
        paper's three).
    controllers : sequence, optional
        User controllers: python-control systems (named signals) or compiled
        :class:`~gyroctl.laws.Controller` objects; each row is named by its ``name``.
    runs : int, optional
        Disturbance realisations, the same for every controller (default 10).
    uncertain : int, optional
        Further runs on plants sampled from ``[uncertainty]`` (default 0).
    checks : bool, optional
        Give each built-in kind's ``check-gains`` verdict (default true).

    Returns
    -------
    Comparison
    """
    from gyroctl.analysis import CheckContext, evaluate_checks, system_loop, verdict
    from gyroctl.analysis.uncertainty import UncertainBox
    from gyroctl.batch import simulate_batch
    from gyroctl.spec import PAPER_KINDS

    for name, value, low in (("runs", runs, 1), ("uncertain", uncertain, 0)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise ParameterError(name, value, f"be an integer >= {low}")
    start = time.perf_counter()
    config = config or load_config(kinds=kinds)
    kinds = tuple(kinds or PAPER_KINDS)
    scenario = Scenario.from_config(config)
    plant = scenario.plant
    plants = [plant] * runs
    if uncertain:
        unc = {k: v for k, v in config.given_values("uncertainty").items()
               if k in UncertainBox.spec_fields}
        box = UncertainBox(nominal=plant, **unc)
        seed = config.table("uncertainty")["seed"]
        plants += [box.parameters(pt) for pt in box.sample(uncertain, seed)]
    n = len(plants)
    phi = config.table("analysis")["boundary_layer"]
    context = CheckContext.from_config(config) if checks else None
    rows, examples, names = [], {}, []
    # The readout is on in compare: every controller's rate readout on run 0.
    from gyroctl.readout import Readout

    scenario = scenario.replace(readout=scenario.readout or Readout())
    for kind in kinds:
        # The controllers keep the nominal model whatever plant a run closes them around.
        design = scenario.design.for_kind(kind).replace(model=plant)
        batch = simulate_batch(design, n, plants=plants, reference=scenario.reference,
                               disturbance=scenario.disturbance, settings=scenario.settings,
                               rate=scenario.rate, noise=scenario.noise,
                               sampling=scenario.sampling)
        examples[kind] = scenario.simulate(design)
        verdict_ = (verdict(evaluate_checks(design, context, values=False))
                    if checks else None)
        rows.append(_summarise(kind, "fast", batch.metrics, batch.diverged,
                               _loop_figures(design, plant, phi), verdict_))
        rows[-1].update(_rate_figures(examples[kind], scenario))
        names.append(kind)
    for user in controllers:
        # A python-control system's runs go to forked processes, a compiled
        # Controller's to the fast engine's threads (simulate_batch).
        batch = simulate_batch(user, n, plants=plants, reference=scenario.reference,
                               disturbance=scenario.disturbance, settings=scenario.settings,
                               rate=scenario.rate, noise=scenario.noise,
                               sampling=scenario.sampling)
        metrics, diverged = batch.metrics, batch.diverged
        resp0 = scenario.simulate(user)
        name = getattr(user, "name", "user")
        examples[name] = resp0
        engine = resp0.settings.engine
        # A python-control system is linearised (system_loop); a compiled Controller
        # of the user's has no linearisation here. The checks are the kinds': no
        # verdict for a user's controller.
        figures = {"disk_margin": None, "hinf_d_to_e": None}
        if isinstance(user, control.InputOutputSystem):
            figures = _loop_of(system_loop(user, plant))
        rows.append(_summarise(name, engine, metrics, diverged, figures, None))
        rows[-1].update(_rate_figures(resp0, scenario))
        names.append(name)
    return Comparison(names, rows, examples, runs, uncertain, time.perf_counter() - start)

