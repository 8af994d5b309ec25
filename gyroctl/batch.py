"""Batches of closed-loop runs on the fast engine: Monte Carlo studies and gain scans.

:func:`simulate_batch` runs ``N`` closed loops that differ in plant parameters,
controller gains (or whole controllers), initial states and disturbance streams, on
all cores. Run ``i`` draws its disturbance from ``SeedSequence(seed).spawn(N)[i]``
(:func:`gyroctl.sources.seed_sequence`), in numpy, so it gives the same result alone
(``simulate(..., run=i)``) and inside any batch.

Parallelism: the engine kernel releases the GIL, so a pool of threads runs one loop
per core with no copying of inputs or results between processes. Per-run metrics are
always kept; trajectories only when asked for, decimated, so that a 10,000-run
batch does not exhaust memory (the full-resolution arrays of a run live only while
its metrics are computed).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import control
import numpy as np

from gyroctl.engine import run_loop
from gyroctl.errors import ParameterError
from gyroctl.laws.design import Controller, ControllerDesign, as_design
from gyroctl.metrics import METRIC_KEYS
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.simulation import SimulationSettings, run_metrics, warn_no_steady_state
from gyroctl.sources import Disturbance, Reference

__all__ = ["BatchResult", "simulate_batch"]


@dataclass
class BatchResult:
    """Per-run metrics (always) and decimated trajectories (when asked for).

    Parameters
    ----------
    metrics : list of dict
        One dict per run, keys :data:`gyroctl.metrics.METRIC_KEYS`.
    diverged : numpy.ndarray
        ``(N,)`` bool: which runs stopped early.
    messages : list of str
        Per run: ``"completed"`` or where and why it diverged.
    time : numpy.ndarray or None
        Times of the decimated trajectories [-].
    trajectories : dict or None
        ``{"q": (N, 2, n), "e": (N, 2, n), "u": (N, 2, n)}`` at :attr:`time`
        (NaN after a divergence).
    """

    metrics: list[dict]
    diverged: np.ndarray
    messages: list[str]
    time: np.ndarray | None = None
    trajectories: dict[str, np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.metrics)

    def metric(self, key: str) -> np.ndarray:
        """One metric for all runs as an ``(N, 2)`` array (NaN where not applicable).

        Parameters
        ----------
        key : str
            One of :data:`gyroctl.metrics.METRIC_KEYS`.

        Returns
        -------
        numpy.ndarray
        """
        if key not in METRIC_KEYS:
            raise KeyError(f"no metric {key!r}; metrics: {', '.join(METRIC_KEYS)}")
        out = np.full((len(self.metrics), 2), np.nan)
        for i, m in enumerate(self.metrics):
            if m[key] is not None:
                out[i] = [np.nan if v is None else v for v in m[key]]
        return out


def _per_run(value, n: int, name: str):
    """Broadcast a single value, or check a sequence of ``n`` values."""
    if value is None or not isinstance(value, list | tuple | np.ndarray) \
            or (isinstance(value, tuple) and len(value) != n):
        return [value] * n
    if len(value) != n:
        raise ParameterError(name, f"{len(value)} entries", f"have one entry per run ({n})")
    return list(value)


def simulate_batch(
    controller: Controller | ControllerDesign | str | Sequence,
    n_runs: int,
    *,
    plants: PhysicalParameters | DimensionlessParameters | Sequence | None = None,
    x0s: Sequence | np.ndarray | None = None,
    reference: Reference | None = None,
    disturbance: Disturbance | None = None,
    settings: SimulationSettings | None = None,
    workers: int | None = None,
    trajectories: bool = False,
    decimate: int = 100,
    surface_tolerance: float = 1.0,
) -> BatchResult:
    """Run ``n_runs`` closed loops on the fast engine, on all cores.

    Parameters
    ----------
    controller : Controller, ControllerDesign, str, or a sequence of ``n_runs`` of them
        The controller of every run, or one per run (a gain scan); a kind takes its
        defaults. A design's global offset is computed from that run's initial state,
        and a design whose ``model`` is ``None`` takes that run's plant as its nominal
        model: in a Monte Carlo over plants, pin the nominal with
        ``design.replace(model=nominal)``.
    n_runs : int
        Number of runs ``N``.
    plants : parameters, or a sequence of ``n_runs`` of them, optional
        True plant of every run or of each (a parameter Monte Carlo); default the
        paper's.
    x0s : array_like, optional
        Initial plant state, ``(4,)`` for all or ``(N, 4)`` per run; default
        ``settings.x0`` (zero).
    reference : Reference, optional
        Default: the paper's.
    disturbance : Disturbance, optional
        Run ``i`` uses stream ``i`` of its seed. Default: the paper's gaussian.
    settings : SimulationSettings, optional
        Horizon, step, method (the engine is always the fast one).
    workers : int, optional
        Threads, >= 1; default ``os.cpu_count()``.
    trajectories : bool
        Keep ``q``, ``e`` and ``u`` of every run, every ``decimate`` steps.
    decimate : int
        Decimation of the kept trajectories.
    surface_tolerance : float
        Band for the reaching time [surface units].

    Returns
    -------
    BatchResult

    Warns
    -----
    UserWarning
        If ``t_final <= transient``: the steady-state metrics are ``None``.

    Examples
    --------
    Four runs of BPIDGSMC, each with its own stream of the gaussian disturbance:

    >>> from gyroctl.batch import simulate_batch
    >>> from gyroctl.simulation import SimulationSettings
    >>> result = simulate_batch("bpidgsmc", 4, settings=SimulationSettings(t_final=2.0))
    >>> len(result), bool(result.diverged.any())
    (4, False)
    >>> rms = result.metric("rms_error")  # one row per run, one column per axis
    >>> rms.shape, bool(rms[0, 0] != rms[1, 0])
    ((4, 2), True)
    """
    if isinstance(n_runs, bool) or not isinstance(n_runs, int | np.integer) or n_runs < 1:
        raise ParameterError("n_runs", n_runs, "be an integer >= 1")
    if isinstance(decimate, bool) or not isinstance(decimate, int | np.integer) \
            or decimate < 1:
        raise ParameterError("decimate", decimate, "be an integer >= 1")
    if workers is not None and (isinstance(workers, bool)
                                or not isinstance(workers, int | np.integer) or workers < 1):
        raise ParameterError("workers", workers, "be an integer >= 1 (or None: all cores)")
    settings = settings or SimulationSettings()
    warn_no_steady_state(settings)
    reference = reference or Reference()
    disturbance = disturbance or Disturbance()
    controllers = _per_run(controller, n_runs, "controller")
    plant_list = [as_dimensionless(p) for p in _per_run(plants or PAPER_DIMENSIONLESS,
                                                         n_runs, "plants")]
    x0_arr = np.asarray(settings.x0 if x0s is None else x0s, dtype=float)
    if x0_arr.shape == (4,):
        x0_arr = np.tile(x0_arr, (n_runs, 1))
    if x0_arr.shape != (n_runs, 4) or not np.all(np.isfinite(x0_arr)):
        raise ParameterError("x0s", f"shape {x0_arr.shape}", f"be (4,) or ({n_runs}, 4), finite")
    sps = settings.steps_per_sample(disturbance)
    n_steps = settings.n_steps
    n_samples = -(-n_steps // sps) + 1
    ref_vec = reference.as_array()
    # Controller states at step floor(0.75 N) and at the end: all theta_drift needs.
    state_decimate = max(int(np.floor(0.75 * n_steps)), 1)
    keep = np.arange(0, n_steps + 1, decimate)
    n_keep = keep.size

    metrics: list[dict | None] = [None] * n_runs
    diverged = np.zeros(n_runs, dtype=bool)
    messages = [""] * n_runs
    traj = None
    if trajectories:
        traj = {name: np.full((n_runs, 2, n_keep), np.nan) for name in ("q", "e", "u")}

    def one(i: int) -> None:
        c = controllers[i]
        if isinstance(c, control.InputOutputSystem):
            raise ParameterError("controller", c.name, "be a kind, a ControllerDesign or "
                                 "a compiled Controller: simulate_batch runs the fast "
                                 "engine (run a python-control system with simulate)")
        c = as_design(c)
        plant = plant_list[i]
        if isinstance(c, ControllerDesign):
            c = c.controller(x0_arr[i], reference, plant=plant)
        elif not isinstance(c, Controller):
            raise ParameterError("controller", c,
                                 "be a kind, a Controller or a ControllerDesign")
        samples = disturbance.samples(n_samples, i)
        raw = run_loop(c, plant.as_array(), x0_arr[i], ref_vec, samples, steps_per_sample=sps,
                       step=settings.step, n_steps=n_steps, method=settings.method,
                       bound=settings.state_bound, decimate=state_decimate)
        metrics[i] = run_metrics(raw, c, plant, reference, settings, surface_tolerance)
        diverged[i] = raw.diverged
        messages[i] = raw.divergence or "completed"
        if traj is not None:
            k = keep[keep < raw.t.size]
            q = raw.plant_states[0:2, k]
            traj["q"][i, :, : k.size] = q
            traj["e"][i, :, : k.size] = q - reference.evaluate(raw.t[k])[0:2]
            traj["u"][i, :, : k.size] = raw.control[:, k]

    workers = workers or os.cpu_count() or 1
    if workers == 1:
        for i in range(n_runs):
            one(i)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            # list() re-raises the first exception of any run.
            list(pool.map(one, range(n_runs)))
    return BatchResult(metrics=metrics, diverged=diverged, messages=messages,
                       time=keep * settings.step if trajectories else None,
                       trajectories=traj)
