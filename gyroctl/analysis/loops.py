"""Figures of a linearised loop: poles, margins, sensitivity, bandwidth, norms.

:func:`analyze_loop` gives the closed-loop poles and, for an asymptotically stable
loop only, the margins and norms: loop transfer broken at the plant input
``L = -K G_u`` (negative-feedback convention, ``S = (I + L)^-1``), per-channel gain and
phase margins (:func:`control.stability_margins` on each SISO loop with the other
loop closed), MIMO disk margins (:func:`control.disk_margins`, balanced skew),
sensitivity and complementary sensitivity peaks, the bandwidth and the H-infinity
norm from ``d`` to ``e = q - qd`` (:func:`control.norm`). python-control computes
these for unstable systems without checking; gyroctl reports ``None`` (JSON
``null``) instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gyroctl.analysis.grids import GridSettings
from gyroctl.analysis.grids import frequency_response_array as _response
from gyroctl.analysis.linearisation import LinearLoop
from gyroctl.analysis.margins import DiskMargin, disk_margin, siso_margins
from gyroctl.analysis.norms import hinf_norm, is_stable
from gyroctl.laws.paper import switching_slope

__all__ = ["LoopAnalysis", "analyze_loop"]

def _bandwidth(omega, sigma_s) -> float | None:
    """Lowest frequency where sigma_max(S) rises through 1/sqrt(2) (log interpolation)."""
    level = 1.0 / math.sqrt(2.0)
    above = sigma_s >= level
    if not above.any():
        return None
    i = int(np.argmax(above))
    if i == 0:
        return None  # already above at the lowest frequency: not a crossing
    x0, x1 = math.log(omega[i - 1]), math.log(omega[i])
    y0, y1 = math.log(sigma_s[i - 1]), math.log(sigma_s[i])
    return math.exp(x0 + (math.log(level) - y0) * (x1 - x0) / (y1 - y0))


@dataclass(frozen=True)
class LoopAnalysis:
    """Stability, margins and norms of a :class:`LinearLoop`.

    Parameters
    ----------
    loop : LinearLoop
        The loop analysed.
    stable : bool
        Asymptotic stability of the closed loop.
    poles : numpy.ndarray
        Closed-loop poles [rad per time unit].
    omega : numpy.ndarray
        The grid [rad per time unit]: refined around the closed loop's and the plant's
        lightly damped poles.
    sensitivity : numpy.ndarray
        ``sigma_max(S(jw))`` on ``omega`` [-], ``S = (I + L)^-1``.
    complementary_sensitivity : numpy.ndarray
        ``sigma_max(T(jw))`` on ``omega`` [-], ``T = I - S``.
    sensitivity_limit : float
        ``sigma_max(S(j inf)) = sigma_max((I + D_L)^-1)`` [-]: 1 for a strictly proper
        loop. The peaks reported are over all frequencies, this limit included.
    disk : DiskMargin or None
        The MIMO disk margin (``None`` if unstable).
    channels : list of dict
        :func:`siso_margins` of each channel, x then y (empty if unstable).
    hinf_d_to_e : float or None
        ``||e / d||_inf`` [-] (``None`` if unstable).
    """

    loop: LinearLoop
    stable: bool
    poles: np.ndarray
    omega: np.ndarray
    sensitivity: np.ndarray
    complementary_sensitivity: np.ndarray
    sensitivity_limit: float
    disk: DiskMargin | None
    channels: list
    hinf_d_to_e: float | None

    @property
    def bandwidth(self) -> float | None:
        """Lowest frequency where ``sigma_max(S)`` rises through -3 dB [rad per time unit]."""
        if not self.stable:
            return None
        return _bandwidth(self.omega, self.sensitivity)

    def as_dict(self) -> dict:
        """JSON-ready dict: ``null`` for every margin and norm of an unstable loop."""
        ok = self.stable

        def per_channel(key):
            return [c[key] for c in self.channels] if ok else [None, None]

        order = np.lexsort((self.poles.imag, self.poles.real))
        disk = self.disk
        return {
            "kind": self.loop.kind,
            "stable": ok,
            "linearisation": self.loop.linearisation,
            "boundary_layer": self.loop.boundary_layer,
            "switching_slope": (switching_slope(self.loop.design, self.loop.boundary_layer)
                                if self.loop.design is not None
                                and self.loop.design.implementation.surface else None),
            "poles": [[float(z.real), float(z.imag)] for z in self.poles[order]],
            "disk_margin": disk.alpha if ok else None,
            "disk_gain_margin_db": disk.gain_margin_db if ok else None,
            "disk_phase_margin_deg": disk.phase_margin_deg if ok else None,
            "disk_margin_frequency": disk.frequency if ok else None,
            # The supremum over all frequencies: the grid's peak, or the limit at
            # infinite frequency (1 for a strictly proper L), whichever is larger.
            "sensitivity_peak": (max(float(self.sensitivity.max()), self.sensitivity_limit)
                                 if ok else None),
            "complementary_sensitivity_peak": (
                float(self.complementary_sensitivity.max()) if ok else None),
            "bandwidth": self.bandwidth,
            "hinf_d_to_e": self.hinf_d_to_e,
            "gain_margin_db": per_channel("gain_margin_db"),
            "phase_margin_deg": per_channel("phase_margin_deg"),
            "phase_crossover_frequency": per_channel("phase_crossover_frequency"),
            "gain_crossover_frequency": per_channel("gain_crossover_frequency"),
            "stability_margin": per_channel("stability_margin"),
        }


def analyze_loop(
    loop: LinearLoop,
    *,
    grid: GridSettings | None = None,
    omega: Sequence[float] | None = None,
    channels: bool = True,
) -> LoopAnalysis:
    """Stability, disk and per-channel margins, sensitivity peaks, bandwidth, H-infinity.

    Parameters
    ----------
    loop : LinearLoop
        From :func:`linear_loop`.
    grid : GridSettings, optional
        Grid settings (default :class:`GridSettings()`); the grid is refined around
        the lightly damped poles of the closed loop (the poles of ``S`` and ``T``)
        and of the plant (the peaks of ``L``).
    omega : array_like, optional
        Use this grid instead [rad per time unit].
    channels : bool, optional
        Compute the per-channel margins (skipped by the uncertainty sweep).

    Returns
    -------
    LoopAnalysis
        Margins and norms only for an asymptotically stable loop; ``None`` (and
        ``[]`` for the channels) otherwise.
    """
    poles = loop.poles
    if omega is None:
        omega = (grid or GridSettings()).grid(poles, loop.plant_system)
    omega = np.asarray(omega, dtype=float)
    big_l = _response(loop.loop_transfer, omega)
    eye = np.eye(2)
    s = np.linalg.inv(eye[None] + np.moveaxis(big_l, 2, 0))  # (N, 2, 2)
    sigma_s = np.linalg.svd(s, compute_uv=False)[:, 0]
    sigma_t = np.linalg.svd(eye[None] - s, compute_uv=False)[:, 0]
    stable = is_stable(poles)
    disk = disk_margin(loop.loop_transfer, omega) if stable else None
    chans = [siso_margins(loop.channel_loop(i), omega) for i in (0, 1)] \
        if (stable and channels) else []
    hinf = hinf_norm(loop.disturbance_to_error()) if stable else None
    d_inf = np.asarray(loop.loop_transfer.D, dtype=float)
    s_inf = float(np.linalg.svd(np.linalg.inv(eye + d_inf), compute_uv=False)[0])
    return LoopAnalysis(loop, stable, poles, omega, sigma_s, sigma_t, s_inf, disk, chans,
                        hinf)
