"""Closed-loop metrics: their definitions, computed from a run's arrays.

The fast engine takes the same definitions on every step while it runs (streamed, in
:mod:`gyroctl.engine`), so that its metrics do not depend on what it keeps
(``[simulation] output_step``); :func:`compute_metrics` takes them on full arrays,
for the python-control engine and as the reference the streamed figures are tested
against.

Every metric is a two-element list ``[x axis, y axis]``, or ``None`` where it does not
apply (no surface output, no RBF estimate, no fuzzy parameters, or a run that ended
before the transient). Definitions (``e = q - qd``, ``T0`` = ``transient``, ``T`` the
final time):

* ``rms_error``: ``sqrt(mean(e_i^2))`` over ``t >= T0``;
* ``max_error``: ``max |e_i|`` over ``t >= T0``;
* ``iae``: ``integral |e_i| dt`` over the whole run (trapezoid);
* ``control_rms``: ``sqrt(mean(u_i^2))`` over the whole run;
* ``control_peak``: ``max |u_i|`` over the whole run (for the paper's laws, the kick at
  ``t = 0``);
* ``control_rms_steady``, ``control_peak_steady``: the same over ``t >= T0``;
* ``chattering_index``: the total variation of ``u_i`` per unit time over ``t >= T0``,
  ``sum |u_i[k+1] - u_i[k]| / (T - T0)``; it depends on the step, which every report
  states;
* ``reaching_time``: the first time after which ``|S_i| <= surface_tolerance`` for the
  rest of the run (0 if always; ``None`` if never);
* ``surface_peak``: ``max |S_i|`` over the whole run;
* ``surface_band``: ``max |S_i|`` over ``t >= T0``, the quasi-sliding band (the
  largest over both axes is ``max(surface_band)``);
* ``dynamics_estimate_rms_error``: ``sqrt(mean((Gamma_i - Gamma_hat_i)^2))`` over
  ``t >= T0``, where ``Gamma_hat`` is an RBF estimate;
* ``theta_drift``: ``max_m |theta_hat_im(T) - theta_hat_im(0.75 T)|`` (the quarter
  mark at step ``floor(0.75 N)``), the change of
  the fuzzy parameters over the last quarter of the run (``None`` from the fast
  engine for a run that diverged: its quarter mark is not known while it runs).
"""

from __future__ import annotations

import numpy as np

__all__ = ["METRIC_KEYS", "compute_metrics"]

METRIC_KEYS = (
    "rms_error", "max_error", "iae", "control_rms", "control_peak", "control_rms_steady",
    "control_peak_steady", "chattering_index",
    "reaching_time", "surface_peak", "surface_band", "dynamics_estimate_rms_error",
    "theta_drift",
)


def _pair(values) -> list[float] | None:
    if values is None:
        return None
    return [float(v) for v in values]


def compute_metrics(
    t: np.ndarray,
    error: np.ndarray,
    control: np.ndarray,
    *,
    surface: np.ndarray | None = None,
    gamma: np.ndarray | None = None,
    gamma_hat: np.ndarray | None = None,
    theta_times: np.ndarray | None = None,
    theta: np.ndarray | None = None,
    transient: float = 1.0,
    surface_tolerance: float = 1.0,
) -> dict[str, list[float] | None]:
    """The metrics of one run (see the module docstring for the definitions).

    Parameters
    ----------
    t : numpy.ndarray
        Times [-], increasing.
    error : numpy.ndarray
        ``(2, len(t))`` tracking error ``e = q - qd`` [-].
    control : numpy.ndarray
        ``(2, len(t))`` control force ``u`` [-].
    surface : numpy.ndarray, optional
        ``(2, len(t))`` sliding surface ``S``.
    gamma, gamma_hat : numpy.ndarray, optional
        ``(2, len(t))`` true ``Gamma(X)`` and its RBF estimate.
    theta_times : numpy.ndarray, optional
        Times of the recorded fuzzy parameters.
    theta : numpy.ndarray, optional
        ``(6, len(theta_times))`` fuzzy parameters, axis-major (``3 i + m``).
    transient : float, optional
        Start ``T0`` of the steady-state window [-]. The default, 1 time unit, is
        about 55 time constants of the fast surface pole (-54.9 for the paper's
        gains) but not of its slow pole (-0.091), whose tail the errors include.
    surface_tolerance : float, optional
        Band for ``reaching_time`` [surface units]. The default 1.0 is about 1/12 of
        the surface's natural scale on the paper's reference, ``2 qd'(0) = 12.3``.

    Returns
    -------
    dict
        :data:`METRIC_KEYS` to ``[x, y]`` or ``None``.
    """
    t = np.asarray(t, dtype=float)
    steady = t >= transient
    out: dict[str, list[float] | None] = dict.fromkeys(METRIC_KEYS)
    e = np.asarray(error, dtype=float)
    u = np.asarray(control, dtype=float)
    finite = np.all(np.isfinite(u), axis=0) & np.all(np.isfinite(e), axis=0)
    if t.size >= 2 and finite.any():
        out["iae"] = _pair(np.trapezoid(np.abs(np.where(finite, e, 0.0)), t, axis=1))
        out["control_rms"] = _pair(np.sqrt(np.mean(u[:, finite] ** 2, axis=1)))
        out["control_peak"] = _pair(np.max(np.abs(u[:, finite]), axis=1))
    if np.count_nonzero(steady & finite) >= 2:
        mask = steady & finite
        out["rms_error"] = _pair(np.sqrt(np.mean(e[:, mask] ** 2, axis=1)))
        out["max_error"] = _pair(np.max(np.abs(e[:, mask]), axis=1))
        out["control_rms_steady"] = _pair(np.sqrt(np.mean(u[:, mask] ** 2, axis=1)))
        out["control_peak_steady"] = _pair(np.max(np.abs(u[:, mask]), axis=1))
        span = t[mask][-1] - t[mask][0]
        if span > 0:
            out["chattering_index"] = _pair(
                np.sum(np.abs(np.diff(u[:, mask], axis=1)), axis=1) / span)
        if gamma is not None and gamma_hat is not None:
            diff = np.asarray(gamma) - np.asarray(gamma_hat)
            out["dynamics_estimate_rms_error"] = _pair(
                np.sqrt(np.mean(diff[:, mask] ** 2, axis=1)))
    if surface is not None and t.size >= 1 and np.isfinite(surface).any(axis=1).all():
        s = np.abs(np.asarray(surface, dtype=float))
        out["surface_peak"] = _pair(np.nanmax(s, axis=1))
        if np.count_nonzero(steady) and np.isfinite(s[:, steady]).any(axis=1).all():
            out["surface_band"] = _pair(np.nanmax(s[:, steady], axis=1))
        reach = []
        for axis in range(2):
            outside = np.flatnonzero(~(s[axis] <= surface_tolerance))
            if outside.size == 0:
                reach.append(0.0)
            elif outside[-1] == t.size - 1:
                reach.append(None)
            else:
                reach.append(float(t[outside[-1] + 1]))
        out["reaching_time"] = None if reach == [None, None] else reach
    if theta is not None and theta_times is not None and len(theta_times) >= 2 \
            and t.size >= 2:
        th = np.asarray(theta, dtype=float)
        tt = np.asarray(theta_times, dtype=float)
        # The quarter mark is step floor(0.75 N) of the run's own grid, so that a run
        # recorded every step and one recorded at that step only give the same drift.
        target = t[int(np.floor(0.75 * (t.size - 1)))]
        k = int(np.argmin(np.abs(tt - target)))
        change = np.abs(th[:, -1] - th[:, k]).reshape(2, 3)
        out["theta_drift"] = _pair(change.max(axis=1))
    return out
