"""The ``sample-sweep`` study: which sample rate, word length and delay a design needs.

:func:`sample_sweep` runs each controller kind on the configured scenario as a
sampled-data controller (:mod:`gyroctl.sampling`) over a list of sample times, and,
at the configured sample time, over ADC word lengths and computation delays. Per run:
the rms tracking error, the chattering index and ``surface_band`` (worst axis). Per
kind: the order of ``surface_band`` in ``T`` (a least-squares slope in log-log; about
1 for hard switching, Utkin, Guldner and Shi 1999, Ch. 9), and the largest sample
time whose rms error meets ``[sampling] tracking_target``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gyroctl.config import Config, load_config
from gyroctl.errors import ParameterError
from gyroctl.sampling import Sampling

__all__ = ["SampleSweep", "sample_sweep"]

DEFAULT_TIMES = (1e-3, 2e-3, 4e-3, 8e-3)
"""Default sample times [time units]: 1, 2, 4 and 8 steps of the default step."""


@dataclass(frozen=True)
class SampleSweep:
    """Everything ``gyroctl sample-sweep`` computes.

    Parameters
    ----------
    rows : list of dict
        One per run: ``controller``, ``sweep`` (``"sample_time"``, ``"adc_bits"`` or
        ``"delay"``), ``sample_time`` [time units], ``sample_rate_hz`` (or ``None``),
        ``adc_bits``, ``delay``, ``rms_error``, ``chattering_index``, ``surface_band``
        (worst axis, ``None`` where the kind has no surface), ``diverged``.
    summary : dict
        Per kind: ``surface_band_order`` (``None`` without a surface),
        ``hard_switching``, ``largest_sample_time`` meeting the target (or ``None``)
        and its ``largest_sample_time_hz`` counterpart, the lowest sample rate.
    target : float
        The tracking target [q0].
    seconds : float
        Wall time [s].
    """

    rows: list
    summary: dict
    target: float
    seconds: float

    def as_dict(self) -> dict:
        """The content of ``sweep.json``."""
        return {"tracking_target": self.target, "summary": self.summary,
                "runs": self.rows, "sample_sweep_wall_seconds": self.seconds}


def _worst(metric):
    if metric is None or any(v is None for v in metric):
        return None
    return float(max(metric))


def sample_sweep(config: Config | None = None, kinds: Sequence[str] | None = None, *,
                 sample_times: Sequence[float] = DEFAULT_TIMES,
                 adc_bits: Sequence[int] = (), delays: Sequence[int] = (),
                 progress=None) -> SampleSweep:
    """Run the kinds as sampled-data controllers over sample times, bits and delays.

    Parameters
    ----------
    config : Config, optional
        The scenario, and ``[sampling]`` for the converters, the delay and the
        tracking target (its sample time is the one the bits and delays are swept at).
    kinds : sequence of str, optional
        Registered kinds; default the config's ``[controller] kind``.
    sample_times : sequence of float, optional
        Sample times, whole multiples of the step [time units].
    adc_bits : sequence of int, optional
        ADC word lengths swept at the configured sample time.
    delays : sequence of int, optional
        Computation delays (0 or 1) swept at the configured sample time.
    progress : gyroctl.progress.Progress, optional
        Counts the runs.

    Returns
    -------
    SampleSweep

    Raises
    ------
    ParameterError
        For an empty list of sample times or a value a :class:`Sampling` refuses,
        naming it.
    """
    from gyroctl.scenario import Scenario
    from gyroctl.simulation import simulate

    start = time.perf_counter()
    config = config or load_config()
    scenario = Scenario.from_config(config)
    kinds = tuple(kinds or (scenario.design.kind,))
    if not len(sample_times):
        raise ParameterError("sample_times", "()", "list at least one sample time")
    base = scenario.sampling or Sampling()
    plant = scenario.plant
    scales = getattr(plant, "scales", None)
    plan = []
    for kind in kinds:
        plan += [(kind, "sample_time", base.replace(sample_time=float(t)))
                 for t in sample_times]
        plan += [(kind, "adc_bits", base.replace(adc_bits=int(b))) for b in adc_bits]
        plan += [(kind, "delay", base.replace(delay=int(d))) for d in delays]
    for _, _, sampling in plan:
        sampling.steps(plant, scenario.settings.step)  # refuse before running anything
    if progress is not None:
        progress.start(len(plan))
    rows = []
    for kind, sweep, sampling in plan:
        design = scenario.design.for_kind(kind)
        resp = simulate(design, plant=plant, reference=scenario.reference,
                        disturbance=scenario.disturbance, settings=scenario.settings,
                        rate=scenario.rate, noise=scenario.noise, sampling=sampling)
        period = sampling.period(plant)
        m = resp.metrics
        rows.append({
            "controller": kind, "sweep": sweep, "sample_time": period,
            "sample_rate_hz": scales.omega0 / period if scales is not None else None,
            "adc_bits": sampling.adc_bits, "delay": sampling.delay,
            "rms_error": _worst(m["rms_error"]),
            "chattering_index": _worst(m["chattering_index"]),
            "surface_band": _worst(m["surface_band"]), "diverged": bool(resp.diverged),
        })
        if progress is not None:
            progress.step(f"{kind} {sweep}")
    summary = {}
    target = base.tracking_target
    for kind in kinds:
        design = scenario.design.for_kind(kind)
        own = [r for r in rows if r["controller"] == kind and r["sweep"] == "sample_time"]
        bands = [(r["sample_time"], r["surface_band"]) for r in own
                 if r["surface_band"] is not None and r["surface_band"] > 0
                 and not r["diverged"]]
        order = None
        if len(bands) >= 2:
            t, b = np.array(bands).T
            order = float(np.polyfit(np.log(t), np.log(b), 1)[0])
        ok = [r["sample_time"] for r in own if not r["diverged"]
              and r["rms_error"] is not None and r["rms_error"] <= target]
        largest = max(ok) if ok else None
        summary[kind] = {
            "surface_band_order": order,
            "hard_switching": bool(design.uses("boundary_layer")
                                   and design.boundary_layer == 0.0),
            "largest_sample_time": largest,
            "lowest_sample_rate_hz": (scales.omega0 / largest
                                      if largest is not None and scales is not None
                                      else None),
        }
    return SampleSweep(rows, summary, target, time.perf_counter() - start)
