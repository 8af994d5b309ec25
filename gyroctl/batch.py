"""Batches of closed-loop runs on the fast engine: Monte Carlo studies and gain scans.

:func:`simulate_batch` runs ``N`` closed loops that differ in plant parameters,
controller gains (or whole controllers), initial states and disturbance streams, on
all cores. Run ``i`` draws its disturbance from ``SeedSequence(seed).spawn(N)[i]``
(:func:`gyroctl.sources.seed_sequence`), in numpy, so it gives the same result alone
(``simulate(..., run=i)``) and inside any batch.

Parallelism: the engine kernel releases the GIL, so a pool of threads runs one loop
per core with no copying of inputs or results between processes. A python-control
system (a user's controller, :func:`gyroctl.systems.as_system_controller`) runs on
python-control's engine, in Python, which holds the GIL: its runs go to a pool of
forked processes instead, which inherit the systems (closures, compiled functions)
without pickling them; only the per-run results come back. Per-run metrics are
always kept; trajectories only when asked for, decimated, so that a 10,000-run
batch does not exhaust memory (the full-resolution arrays of a run live only while
its metrics are computed).
"""

from __future__ import annotations

import multiprocessing
import os
import warnings
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass

import control
import numpy as np

from gyroctl.errors import ParameterError
from gyroctl.laws.design import Controller, ControllerDesign, as_design
from gyroctl.metrics import METRIC_KEYS
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.simulation import (
    SimulationSettings,
    run_engine,
    run_metrics,
    warn_no_steady_state,
)
from gyroctl.sources import Disturbance, RateProfile, Reference
from gyroctl.systems import SystemController, as_system_controller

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


def _resolve(c):
    """A run's controller: a SystemController, a Controller or a ControllerDesign."""
    if isinstance(c, control.InputOutputSystem):
        return as_system_controller(c)
    c = as_design(c)
    if not isinstance(c, ControllerDesign | Controller):
        raise ParameterError("controller", c, "be a kind, a ControllerDesign, a Controller "
                             "or a python-control system")
    return c


# The run function of the current process pool: forked workers inherit it, so that
# neither it nor the python-control systems it closes over are pickled.
_FORKED = None


def _forked_run(i: int):
    return _FORKED(i)


def _in_processes(one, indices: list[int], workers: int) -> list:
    """``[one(i) for i in indices]``, in forked processes where the platform has fork."""
    global _FORKED
    if workers == 1 or len(indices) == 1:
        return [one(i) for i in indices]
    if "fork" not in multiprocessing.get_all_start_methods():
        warnings.warn("this platform cannot fork: the python-control systems' runs go "
                      "one after another in this process", UserWarning, stacklevel=3)
        return [one(i) for i in indices]
    _FORKED = one
    try:
        ctx = multiprocessing.get_context("fork")
        with warnings.catch_warnings():
            # Python 3.12+ warns that forking a threaded process may deadlock; the
            # children only run `one` (numpy and python-control, no locks held).
            warnings.simplefilter("ignore", DeprecationWarning)
            with ProcessPoolExecutor(max_workers=min(workers, len(indices)),
                                     mp_context=ctx) as pool:
                return list(pool.map(_forked_run, indices))
    finally:
        _FORKED = None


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
    rate: RateProfile | None = None,
    noise=None,
    sampling=None,
) -> BatchResult:
    """Run ``n_runs`` closed loops on all cores.

    Parameters
    ----------
    controller : Controller, ControllerDesign, str, python-control system, or a sequence
        The controller of every run, or one per run (a sequence of ``n_runs``: a gain
        scan); a kind takes its defaults. Kinds, designs and compiled controllers run
        on the fast engine, in threads; a python-control system (named signals, see
        :func:`gyroctl.systems.as_system_controller`) runs on python-control's engine
        with the same fixed step and held disturbance as :func:`~gyroctl.simulate`, in
        forked processes (in this process, with a warning, where ``fork`` is not
        available). A design's global offset is computed from that run's initial state,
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
        Horizon, step, method (the engine follows the controller, as above).
    workers : int, optional
        Threads (or processes, for python-control systems), >= 1; default
        ``os.cpu_count()``.
    trajectories : bool
        Keep ``q``, ``e`` and ``u`` of every run, every ``decimate`` steps.
    decimate : int
        Decimation of the kept trajectories.
    surface_tolerance : float
        Band for the reaching time [surface units].
    rate : RateProfile, optional
        The true rate ``omega_z(t)`` of every run, on each run's plant's ``omega_z``
        (default constant). The design-rate rule of :func:`~gyroctl.simulate` applies.
    noise : gyroctl.noise.NoiseModel, optional
        Noise; run ``i`` draws from its stream ``i``.
    sampling : gyroctl.sampling.Sampling, optional
        A sampled-data controller for every run.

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
    settings.steps_per_sample(disturbance)  # refuse a bad sample time before any run
    n_steps = settings.n_steps
    keep = np.arange(0, n_steps + 1, decimate)
    n_keep = keep.size

    rate = rate or RateProfile()
    controllers = [_resolve(c) for c in controllers]
    controllers = [c.for_rate(rate) if isinstance(c, ControllerDesign) else c
                   for c in controllers]

    def one(i: int):
        c = controllers[i]
        plant = plant_list[i]
        rate_vec = rate.as_array(plant.omega_z)
        if isinstance(c, ControllerDesign):
            c = c.controller(x0_arr[i], reference, plant=plant)
        # python-control systems run on python-control's engine (in forked processes);
        # compiled laws on the fast one, streamed, keeping only the trajectory asked for.
        run_settings = settings.replace(
            engine="python-control" if isinstance(c, SystemController) else "fast")
        raw = run_engine(c, plant, x0_arr[i], reference, disturbance, run_settings, i,
                         rate_vec=rate_vec, noise=noise, sampling=sampling,
                         surface_tolerance=surface_tolerance,
                         output_step=decimate if trajectories else n_steps, state_step=0)
        kept = None
        if trajectories:
            steps = np.rint(raw.t / settings.step).astype(np.int64)
            k = np.flatnonzero(steps % decimate == 0)
            q = raw.plant_states[0:2, k]
            kept = (q, q - reference.evaluate(raw.t[k])[0:2], raw.control[:, k])
        return (run_metrics(raw, c, plant, reference, settings, surface_tolerance, rate_vec),
                bool(raw.diverged), raw.divergence or "completed", kept)

    workers = workers or os.cpu_count() or 1
    python = [i for i, c in enumerate(controllers) if isinstance(c, SystemController)]
    compiled = [i for i, c in enumerate(controllers) if not isinstance(c, SystemController)]
    results: dict[int, tuple] = {}
    if workers == 1 or len(compiled) <= 1:
        results.update((i, one(i)) for i in compiled)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            # Iterating re-raises the first exception of any run.
            results.update(zip(compiled, pool.map(one, compiled), strict=True))
    if python:
        results.update(zip(python, _in_processes(one, python, workers), strict=True))

    metrics = [results[i][0] for i in range(n_runs)]
    diverged = np.array([results[i][1] for i in range(n_runs)], dtype=bool)
    messages = [results[i][2] for i in range(n_runs)]
    traj = None
    if trajectories:
        traj = {name: np.full((n_runs, 2, n_keep), np.nan) for name in ("q", "e", "u")}
        for i in range(n_runs):
            for name, part in zip(("q", "e", "u"), results[i][3], strict=True):
                traj[name][i, :, : part.shape[1]] = part
    return BatchResult(metrics=metrics, diverged=diverged, messages=messages,
                       time=keep * settings.step if trajectories else None,
                       trajectories=traj)
