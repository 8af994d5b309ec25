"""Resonance-aware frequency grids and frequency responses.

The gyroscope's modes have quality factors near 2,000 (half-power width
``2 zeta wn ~ 0.01`` rad per time unit), so a log grid misses their peaks by tens of
dB. :func:`frequency_grid` adds, for every pole with a damping ratio below
``damping_threshold``, ``resonance_points`` points spread over ``resonance_span``
damping widths ``zeta wn`` on either side of ``wn``, and a geometric skirt beyond:
the peak of ``|G_ij(jw)|`` is then found within 0.05 dB (for a second-order peak
``|G| / |G|max ~ 1 / sqrt(1 + x^2)`` at ``x`` damping widths from the peak; the
default spacing of 0.2 damping widths leaves ``x <= 0.1``, i.e. 0.043 dB).

Everything here is dimensionless (see :mod:`gyroctl.parameters`): frequencies are in
rad per dimensionless time unit, gains are ratios of dimensionless quantities.
"""

from __future__ import annotations

import math

import control
import numpy as np

from gyroctl.errors import ParameterError
from gyroctl.spec import SPEC, record

__all__ = ["GridSettings", "frequency_grid", "frequency_response_array", "poles_of"]


@record(SPEC, "analysis", fields=("omega_min", "omega_max", "points_per_decade",
                                  "resonance_points", "resonance_span", "damping_threshold"))
class GridSettings:
    """Settings of a resonance-aware frequency grid (see :func:`frequency_grid`).

    The grid keys of the ``[analysis]`` table.

    {parameters}
    """

    def _check(self):
        if not self.omega_max > self.omega_min:
            raise ParameterError("omega_max", self.omega_max,
                                 f"be > omega_min = {self.omega_min!r}")

    def grid(self, *sources) -> np.ndarray:
        """The grid for these settings; see :func:`frequency_grid`.

        Parameters
        ----------
        *sources : control.LTI or array_like of complex
            Systems (their poles are used) or poles [rad per time unit].

        Returns
        -------
        numpy.ndarray
            Sorted frequencies [rad per time unit].
        """
        return frequency_grid(*sources, **self.as_kwargs())

    def as_kwargs(self) -> dict:
        """The settings as keyword arguments of :func:`frequency_grid`."""
        return {
            "omega_min": self.omega_min, "omega_max": self.omega_max,
            "points_per_decade": self.points_per_decade,
            "resonance_points": self.resonance_points,
            "resonance_span": self.resonance_span,
            "damping_threshold": self.damping_threshold,
        }


def poles_of(sources) -> np.ndarray:
    """The poles of several sources, concatenated.

    Parameters
    ----------
    sources : sequence
        LTI systems (their poles) or arrays of complex poles [rad per time unit].

    Returns
    -------
    numpy.ndarray
        Complex, 1-D.
    """
    poles = []
    for src in sources:
        if isinstance(src, control.LTI):
            poles.append(np.atleast_1d(src.poles()))
        else:
            poles.append(np.atleast_1d(np.asarray(src, dtype=complex)))
    return np.concatenate(poles) if poles else np.zeros(0, dtype=complex)


def frequency_grid(
    *sources,
    omega_min: float = 1e-2,
    omega_max: float = 1e4,
    points_per_decade: int = 50,
    resonance_points: int = 201,
    resonance_span: float = 20.0,
    damping_threshold: float = 0.1,
) -> np.ndarray:
    """A log frequency grid refined around every lightly damped pole.

    Parameters
    ----------
    *sources : control.LTI or array_like of complex
        Systems (their poles are used) or poles [rad per time unit].
    omega_min, omega_max : float, optional
        Range of the log grid [rad per time unit].
    points_per_decade : int, optional
        Points per decade of the log grid [-].
    resonance_points : int, optional
        For each pole ``p`` with natural frequency ``wn = |p|`` in the range and damping
        ratio ``zeta = -Re(p) / |p|`` below ``damping_threshold``, this many points
        ``wn exp(zeta x)``, ``x`` evenly spaced over ``[-resonance_span,
        resonance_span]`` [-], plus a geometric skirt of ``resonance_points // 4``
        points on each side out to ``20 resonance_span`` damping widths (at most one
        e-fold of ``wn``).
    resonance_span : float, optional
        Half-width of the dense part, in damping widths ``zeta wn`` [-]. The default 20
        with 201 points spaces the points 0.2 damping widths apart: a second-order
        peak is then missed by at most ``10 log10(1 + 0.1^2) = 0.04`` dB.
    damping_threshold : float, optional
        Poles with ``zeta`` below this are refined [-]; 0.1 (quality factor 5) covers
        every peak sharper than a log grid of 50 points per decade resolves.

    Returns
    -------
    numpy.ndarray
        Sorted, unique, positive frequencies [rad per time unit].

    Examples
    --------
    >>> from gyroctl.analysis import frequency_grid, plant_io
    >>> omega = frequency_grid(plant_io())
    >>> bool(omega.min() >= 1e-2 and omega.max() <= 1e4)
    True
    """
    decades = math.log10(omega_max / omega_min)
    parts = [np.logspace(math.log10(omega_min), math.log10(omega_max),
                         max(2, round(decades * points_per_decade) + 1))]
    x_core = np.linspace(-resonance_span, resonance_span, resonance_points)
    x_skirt = np.geomspace(resonance_span, 20.0 * resonance_span,
                           max(2, resonance_points // 4))[1:]
    for p in poles_of(sources):
        wn = abs(p)
        if wn == 0.0 or p.imag < 0.0:
            continue  # integrators; conjugates give the same frequency
        zeta = -p.real / wn
        if not (abs(zeta) < damping_threshold and omega_min <= wn <= omega_max):
            continue
        width = max(abs(zeta), 1e-12)  # an undamped pole: refine at the rounding scale
        skirt = np.minimum(width * x_skirt, 1.0)
        parts.append(wn * np.exp(width * x_core))
        parts.append(wn * np.exp(np.concatenate([-skirt, skirt])))
    omega = np.unique(np.concatenate(parts))
    return omega[(omega >= omega_min) & (omega <= omega_max)]


def frequency_response_array(sys, omega) -> np.ndarray:
    """The complex frequency response of an LTI system on a grid, as one array.

    Parameters
    ----------
    sys : control.LTI
        The system.
    omega : array_like
        Frequencies [rad per time unit].

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(outputs, inputs, len(omega))``.
    """
    resp = control.frequency_response(sys, omega, squeeze=False)
    return np.asarray(resp.complex).reshape(sys.noutputs, sys.ninputs, len(omega))
