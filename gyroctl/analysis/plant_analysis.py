"""Frequency figures of the gyroscope itself: Bode data, singular values, coupling,
pole migration with the rate.

Everything here is dimensionless (see :mod:`gyroctl.parameters`): frequencies are in
rad per dimensionless time unit, gains are ratios of dimensionless quantities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from gyroctl.analysis.grids import GridSettings
from gyroctl.analysis.grids import frequency_response_array as _response
from gyroctl.analysis.norms import hinf_norm, peak_gains
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.plant import ModalAnalysis, gyroscope_statespace, modal_analysis

__all__ = ["PlantAnalysis", "analyze_plant", "plant_io", "pole_migration"]

_Q = ("q[0]", "q[1]")
_U = ("u[0]", "u[1]")

def plant_io(
    params: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    *,
    omega_z: float | None = None,
) -> control.StateSpace:
    """The 2x2 block ``u -> q`` of the gyroscope.

    Parameters
    ----------
    params : PhysicalParameters or DimensionlessParameters, optional
        Gyroscope parameters (default: the paper's).
    omega_z : float, optional
        Dimensionless angular rate [-]; default ``params.omega_z``.

    Returns
    -------
    control.StateSpace
        Inputs ``u[0], u[1]`` [force units], outputs ``q[0], q[1]`` [length units].
    """
    g = gyroscope_statespace(params, omega_z=omega_z)
    return g[list(_Q), list(_U)]


def pole_migration(
    params: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    omega_z=None,
) -> dict:
    """How the two modes move with the angular rate.

    Parameters
    ----------
    params : PhysicalParameters or DimensionlessParameters, optional
        Gyroscope parameters (``params.omega_z`` is replaced by each rate).
    omega_z : array_like, optional
        Dimensionless angular rates [-]; default 21 rates from 0 to 1.

    Returns
    -------
    dict
        ``omega_z`` [-]; ``drive`` and ``sense``, each with ``natural_frequency`` [rad
        per time unit] and ``damping_ratio`` [-] per rate; ``poles``: per rate, the
        four plant poles as ``[re, im]`` pairs sorted by imaginary part [rad per time
        unit].
    """
    p = as_dimensionless(params)
    rates = np.linspace(0.0, 1.0, 21) if omega_z is None else np.asarray(omega_z, float)
    rates = rates.ravel()
    out = {"omega_z": rates.tolist(), "drive": {"natural_frequency": [], "damping_ratio": []},
           "sense": {"natural_frequency": [], "damping_ratio": []}, "poles": []}
    for wz in rates:
        modal = modal_analysis(p, omega_z=float(wz))
        for mode in modal.modes:
            out[mode.name]["natural_frequency"].append(mode.natural_frequency)
            out[mode.name]["damping_ratio"].append(mode.damping_ratio)
        poles = np.linalg.eigvals(gyroscope_statespace(p, omega_z=float(wz)).A)
        poles = poles[np.argsort(poles.imag)]
        out["poles"].append([[z.real, z.imag] for z in poles])
    return out


@dataclass(frozen=True)
class PlantAnalysis:
    """Frequency-domain figures of the gyroscope's ``u -> q`` block.

    Parameters
    ----------
    system : control.StateSpace
        The 2x2 ``u -> q`` block (:func:`plant_io`).
    omega : numpy.ndarray
        The resonance-aware grid [rad per time unit].
    response : control.FrequencyResponseData
        Its frequency response on ``omega`` (for :func:`control.bode_plot`).
    singular_values : numpy.ndarray
        ``(2, len(omega))``, largest first [-].
    hinf_norm : float or None
        ``control.norm(system, p='inf')`` [-].
    peak_gains : numpy.ndarray
        ``(2, 2)``: grid peak of ``|G_ij|`` (input ``u[j]``, output ``q[i]``) [-].
    peak_frequencies : numpy.ndarray
        ``(2, 2)``: where each peak is [rad per time unit].
    modal : ModalAnalysis
        The modes (:func:`gyroctl.plant.modal_analysis`, as ``gyroctl model``).
    coupling : dict
        Cross-axis coupling, see :func:`analyze_plant`.
    pole_migration : dict
        :func:`pole_migration` over the requested rates.
    """

    system: control.StateSpace
    omega: np.ndarray
    response: control.FrequencyResponseData
    singular_values: np.ndarray
    hinf_norm: float | None
    peak_gains: np.ndarray
    peak_frequencies: np.ndarray
    modal: ModalAnalysis
    coupling: dict
    pole_migration: dict

    @property
    def peak_gains_db(self) -> np.ndarray:
        """``20 log10`` of :attr:`peak_gains` [dB]."""
        return 20.0 * np.log10(self.peak_gains)

    def as_dict(self) -> dict:
        """JSON-ready dict (no arrays over the grid); the modal figures as ``gyroctl model``."""
        return {
            "hinf_norm": self.hinf_norm,
            "hinf_norm_db": None if self.hinf_norm is None else 20 * math.log10(self.hinf_norm),
            "grid_peak_singular_value": float(self.singular_values[0].max()),
            "grid_points": int(self.omega.size),
            "peak_gains_db": self.peak_gains_db.tolist(),
            "peak_frequencies": self.peak_frequencies.tolist(),
            **self.modal.as_dict(),
            "coupling": self.coupling,
            "pole_migration": self.pole_migration,
        }


def _db_ratio(num: float, den: float) -> float | None:
    """20 log10(num / den), or None when num is 0 (no coupling: minus infinity dB)."""
    return float(20.0 * math.log10(num / den)) if num > 0 and den > 0 else None


def analyze_plant(
    params: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    *,
    grid: GridSettings | None = None,
    omega_z_sweep=None,
) -> PlantAnalysis:
    """Bode data, singular values, H-infinity norm, coupling and pole migration.

    Parameters
    ----------
    params : PhysicalParameters or DimensionlessParameters, optional
        Gyroscope parameters (default: the paper's).
    grid : GridSettings, optional
        Frequency grid settings (default :class:`GridSettings()`), refined around
        the plant's poles.
    omega_z_sweep : array_like, optional
        Dimensionless rates for :func:`pole_migration` [-] (default: its default).

    Returns
    -------
    PlantAnalysis
        Its ``coupling`` holds ``x_to_y_db = 20 log10(max|G_yx| / max|G_xx|)`` (the
        y response to a force on x against the x response, peaks over frequency),
        ``y_to_x_db = 20 log10(max|G_xy| / max|G_yy|)`` [dB] (``None`` for uncoupled
        axes), and ``rga_11``, the
        magnitude of the relative gain array's (1, 1) entry
        ``G_xx G_yy / (G_xx G_yy - G_xy G_yx)`` at each mode's natural frequency
        (drive, sense) [-]: 1 for decoupled axes, far from 1 for strong interaction.
    """
    p = as_dimensionless(params)
    grid = grid or GridSettings()
    sys = plant_io(p)
    omega = grid.grid(sys)
    response = control.frequency_response(sys, omega)
    g = np.asarray(response.complex).reshape(2, 2, omega.size)
    sigma = np.linalg.svd(np.moveaxis(g, 2, 0), compute_uv=False).T
    peaks, freqs = peak_gains(sys, omega)
    modal = modal_analysis(p)
    rga = []
    for mode in modal.modes:
        gm = _response(sys, [mode.natural_frequency])[:, :, 0]
        rga.append(float(abs(gm[0, 0] * gm[1, 1] / np.linalg.det(gm))))
    coupling = {
        "x_to_y_db": _db_ratio(peaks[1, 0], peaks[0, 0]),
        "y_to_x_db": _db_ratio(peaks[0, 1], peaks[1, 1]),
        "rga_11": rga,
        "definition": "x_to_y_db = 20 log10(max|G_yx| / max|G_xx|), y_to_x_db = 20 "
                      "log10(max|G_xy| / max|G_yy|) (peaks over frequency); rga_11 = "
                      "|G_xx G_yy / det G| at the drive and sense natural frequencies",
    }
    return PlantAnalysis(
        system=sys, omega=omega, response=response, singular_values=sigma,
        hinf_norm=hinf_norm(sys), peak_gains=peaks, peak_frequencies=freqs,
        modal=modal, coupling=coupling,
        pole_migration=pole_migration(p, omega_z_sweep),
    )
