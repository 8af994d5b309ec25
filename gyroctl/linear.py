"""Linearised loops, resonance-aware frequency grids, margins and norms.

Everything here is dimensionless (see :mod:`gyroctl.parameters`): frequencies are in
rad per dimensionless time unit, gains are ratios of dimensionless quantities.

Frequency grids
---------------
The gyroscope's modes have quality factors near 2,000 (half-power width
``2 zeta wn ~ 0.01`` rad per time unit), so a log grid misses their peaks by tens of
dB. :func:`frequency_grid` adds, for every pole with a damping ratio below
``damping_threshold``, ``resonance_points`` points spread over ``resonance_span``
damping widths ``zeta wn`` on either side of ``wn``, and a geometric skirt beyond:
the peak of ``|G_ij(jw)|`` is then found within 0.05 dB (for a second-order peak
``|G| / |G|max ~ 1 / sqrt(1 + x^2)`` at ``x`` damping widths from the peak; the
default spacing of 0.2 damping widths leaves ``x <= 0.1``, i.e. 0.043 dB).

Linearised closed loops
-----------------------
:func:`linear_loop` linearises each of the paper's controllers near the sliding
surface, for regulation about a zero reference (``qd = 0``, so ``e1 = q``):

* the global term ``f`` is set to 0: it is an exogenous signal that decays as
  ``exp(-k t)`` and does not depend on the loop's state;
* the singular term ``S e1'e2 / (|S|^2 + delta^2)`` is dropped: it is cubic in small
  signals (its Jacobian at the origin is zero);
* the switching term ``rho S / max(|S|, phi)`` is replaced by its boundary-layer
  linear form ``(rho / phi) S`` with ``phi`` = ``boundary_layer`` (hard switching has no
  linearisation);
* for NBPIDGSMFC the fuzzy term ``theta_hat' psi(S)`` is linearised at ``S = 0`` with
  ``theta_hat`` frozen at ``theta0``: slope ``d(theta0' psi(S))/dS`` at 0 (2.83 for the
  paper's memberships and ``theta0 = (-100, 0, 100)``); the constant
  ``theta0' psi(0)`` (0 for a symmetric ``theta0``) only offsets the equilibrium;
* the RBF estimate is frozen at its initial weights ``W_hat(0) = 0``, so NBPIDGSMC and
  NBPIDGSMFC have ``Gamma_hat = 0``; BPIDGSMC uses its nominal model
  ``Gamma_hat = -M_n q' - K_n q`` (the design's ``model``).

With these, the law of :mod:`gyroctl.laws.controllers` (algebraic loop solved),

.. math::

    u = -\\hat\\Gamma - \\tfrac12\\big[(c_1+\\lambda_1)\\dot e_1 + \\lambda_2 e_1
        + \\kappa S\\big],
    \\qquad S = 2\\dot e_1 + (c_1+\\lambda_1) e_1 + \\lambda_2\\textstyle\\int e_1,

with ``kappa`` the slope of the switching term, is a linear time-invariant controller
with states ``int_e[0]``, ``int_e[1]``, inputs ``q[0], q[1], dq[0], dq[1]`` and outputs
``u[0], u[1]`` (:func:`linear_controller`). It always uses the design's nominal model;
the plant it is closed around may be perturbed. A test holds the linear controller to
the Jacobian of the compiled laws (finite differences), so the linear model follows
the laws written once.

Loop figures
------------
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
from dataclasses import dataclass, field

import control
import numpy as np

from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign, as_design
from gyroctl.laws.paper import switching_slope
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.plant import ModalAnalysis, gyroscope_statespace, modal_analysis
from gyroctl.spec import PAPER_KINDS, SPEC, record

__all__ = [
    "DiskMargin",
    "GridSettings",
    "LinearLoop",
    "LoopAnalysis",
    "PlantAnalysis",
    "analyze_loop",
    "analyze_plant",
    "design_loops",
    "disk_margin",
    "frequency_grid",
    "hinf_norm",
    "is_stable",
    "linear_controller",
    "linear_loop",
    "peak_gains",
    "plant_io",
    "pole_migration",
    "siso_margins",
    "switching_slope",
]

_Q = ("q[0]", "q[1]")
_U = ("u[0]", "u[1]")
_D = ("d[0]", "d[1]")
_Y = ("q[0]", "q[1]", "dq[0]", "dq[1]")

# A loop is asymptotically stable when every closed-loop pole has Re(p) < -1e-8.
# The margin is python-control's own test for "a pole on the imaginary axis"
# (np.isclose(Re p, 0), absolute tolerance 1e-8) in control.norm: a loop stable by
# this test never makes control.norm warn and return inf.
_STABILITY_MARGIN = 1e-8


# -- frequency grids --------------------------------------------------------------------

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


def _poles_of(sources) -> np.ndarray:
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
    >>> from gyroctl.linear import frequency_grid, plant_io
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
    for p in _poles_of(sources):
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


def _response(sys, omega) -> np.ndarray:
    """Complex frequency response, shape (outputs, inputs, len(omega))."""
    resp = control.frequency_response(sys, omega, squeeze=False)
    return np.asarray(resp.complex).reshape(sys.noutputs, sys.ninputs, len(omega))


def peak_gains(sys, omega) -> tuple[np.ndarray, np.ndarray]:
    """Peak of ``|G_ij(jw)|`` over a grid, for each input-output pair.

    Parameters
    ----------
    sys : control.LTI
        The system.
    omega : array_like
        Frequencies [rad per time unit]; use :func:`frequency_grid`.

    Returns
    -------
    peaks : numpy.ndarray
        ``peaks[i, j]`` = max over the grid of ``|G_ij|`` for input ``j`` to output
        ``i`` [-].
    frequencies : numpy.ndarray
        The grid frequency of each peak [rad per time unit].
    """
    omega = np.asarray(omega, dtype=float)
    mag = np.abs(_response(sys, omega))
    idx = np.argmax(mag, axis=2)
    return np.take_along_axis(mag, idx[..., None], axis=2)[..., 0], omega[idx]


def hinf_norm(sys) -> float | None:
    """H-infinity norm of a system, or ``None`` if it is not asymptotically stable.

    Parameters
    ----------
    sys : control.StateSpace
        The system.

    Returns
    -------
    float or None
        ``control.norm(sys, p='inf')`` (slycot's AB13DD, relative tolerance 1e-10) [-];
        ``None`` when a pole has ``Re(p) >= -1e-8``: python-control would return the
        L-infinity norm of an unstable system without a word.
    """
    if not is_stable(sys):
        return None
    # tol is the relative accuracy of the bisection: 1e-10 is far below the 0.1 dB
    # (1 %) any comparison here needs, and costs nothing with slycot.
    return float(control.norm(sys, p="inf", tol=1e-10))


def is_stable(sys) -> bool:
    """Whether every pole of ``sys`` has ``Re(p) < -1e-8`` (asymptotic stability).

    Parameters
    ----------
    sys : control.LTI or array_like of complex
        A system or its poles [rad per time unit].

    Returns
    -------
    bool
    """
    poles = _poles_of([sys])
    return bool(poles.size == 0 or np.max(poles.real) < -_STABILITY_MARGIN)


# -- the plant ---------------------------------------------------------------------------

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


# -- linearised controllers and loops ---------------------------------------------------

def linear_controller(
    design: ControllerDesign | str,
    *,
    plant: PhysicalParameters | DimensionlessParameters | None = None,
    boundary_layer: float | None = None,
    name: str | None = None,
) -> control.StateSpace:
    """A controller linearised about a zero reference, as a StateSpace.

    Parameters
    ----------
    design : ControllerDesign or str
        Gains, kind and nominal model (a kind takes its defaults).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The plant the loop is closed around: the nominal model when ``design.model``
        is ``None`` (BPIDGSMC cancels the nominal model). Default: the paper's.
    boundary_layer : float, optional
        ``phi`` of the switching term's linear form ``(rho / phi) S`` [surface units];
        default ``design.boundary_layer`` (must then be > 0 for BPIDGSMC, NBPIDGSMC).
    name : str, optional
        System name (default: the kind).

    Returns
    -------
    control.StateSpace
        Inputs ``q[0], q[1], dq[0], dq[1]``; outputs ``u[0], u[1]``, with
        ``u = C xi + D y`` (see the module docstring); for the paper's kinds the states
        are ``int_e[0], int_e[1]``.

    Raises
    ------
    ParameterError
        If the kind has no linearisation, or for hard switching.
    """
    design = as_design(design)
    lin = design.implementation.linear_controller(design, design.nominal(plant),
                                                  boundary_layer)
    if lin is None:
        raise ParameterError("kind", design.kind, "have a linearisation (this kind "
                             "declares none)")
    a, b, c, d, states = lin
    return control.ss(a, b, c, d, states=list(states), inputs=list(_Y),
                      outputs=list(_U), name=name or design.kind)


@dataclass(frozen=True)
class LinearLoop:
    """A linearised closed loop: nominal-model controller around a (perturbed) plant.

    Parameters
    ----------
    design : ControllerDesign
        The controller design (its ``model`` is the nominal plant).
    plant : DimensionlessParameters
        The true plant the loop is closed around.
    boundary_layer : float or None
        ``phi`` used for the switching term (``None`` for NBPIDGSMFC).
    controller : control.StateSpace
        :func:`linear_controller`.
    plant_system : control.StateSpace
        :func:`gyroscope_statespace` of :attr:`plant`.
    closed_loop : control.StateSpace
        Inputs ``d[0], d[1]``; outputs ``e[0], e[1]`` (``= q``, zero reference) and
        ``u[0], u[1]``; states the plant's then the controller's.
    loop_transfer : control.StateSpace
        ``L = -K G_u``, broken at the plant input (2x2), so that ``S = (I + L)^-1``.
    """

    design: ControllerDesign
    plant: DimensionlessParameters
    boundary_layer: float | None
    controller: control.StateSpace
    plant_system: control.StateSpace
    closed_loop: control.StateSpace
    loop_transfer: control.StateSpace

    @property
    def kind(self) -> str:
        """The controller kind."""
        return self.design.kind

    @property
    def linearisation(self) -> str:
        """How the kind's law was linearised (its registry entry's text)."""
        return self.design.implementation.linearisation

    @property
    def poles(self) -> np.ndarray:
        """Closed-loop poles [rad per time unit]."""
        return np.linalg.eigvals(self.closed_loop.A)

    @property
    def stable(self) -> bool:
        """Asymptotic stability (every pole with ``Re(p) < -1e-8``)."""
        return is_stable(self.poles)

    def disturbance_to_error(self) -> control.StateSpace:
        """The closed loop from ``d`` to ``e = q - qd`` (2x2)."""
        return self.closed_loop[["e[0]", "e[1]"], list(_D)]

    def channel_loop(self, channel: int) -> control.StateSpace:
        """SISO loop transfer at plant input ``channel`` with the other loop closed.

        Parameters
        ----------
        channel : {0, 1}
            The axis whose loop is broken (0: x, 1: y).

        Returns
        -------
        control.StateSpace
            ``L_i`` such that closing it with unity negative feedback gives the loop.
        """
        if channel not in (0, 1):
            raise ParameterError("channel", channel, "be 0 or 1")
        other = 1 - channel
        closing = np.zeros((2, 2))
        closing[other, other] = 1.0
        return self.loop_transfer.feedback(closing)[channel, channel]


def linear_loop(
    design: ControllerDesign | str,
    plant: PhysicalParameters | DimensionlessParameters | None = None,
    *,
    boundary_layer: float | None = None,
) -> LinearLoop:
    """The linearised loop of a design around a (possibly perturbed) plant.

    Parameters
    ----------
    design : ControllerDesign or str
        The controller (a kind takes its defaults). Its nominal model is
        ``design.model``, or the true plant when that is ``None``: to close a fixed
        controller around a perturbed plant, set ``model``.
    plant : PhysicalParameters or DimensionlessParameters, optional
        The true plant (default: ``design.model``, else the paper's gyroscope).
    boundary_layer : float, optional
        ``phi`` of the switching term's linear form [surface units]; default
        ``design.boundary_layer``.

    Returns
    -------
    LinearLoop

    Examples
    --------
    >>> import gyroctl
    >>> from gyroctl.linear import linear_loop
    >>> loop = linear_loop(gyroctl.ControllerDesign(kind="bpidgsmc", boundary_layer=1.0))
    >>> loop.stable
    True
    """
    design = as_design(design)
    p = design.nominal() if plant is None else as_dimensionless(plant)
    k = linear_controller(design, plant=p, boundary_layer=boundary_layer)
    g = gyroscope_statespace(p)
    a, b, c = g.A, g.B, g.C  # c = I, D = 0: the plant outputs its state
    b_u, b_d = b[:, 0:2], b[:, 2:4]
    ak, bk, ck, dk = k.A, k.B, k.C, k.D
    n, nk = a.shape[0], ak.shape[0]
    a_cl = np.block([[a + b_u @ dk @ c, b_u @ ck], [bk @ c, ak]])
    b_cl = np.vstack([b_d, np.zeros((nk, 2))])
    c_e = np.hstack([c[0:2], np.zeros((2, nk))])
    c_u = np.hstack([dk @ c, ck])
    closed = control.ss(
        a_cl, b_cl, np.vstack([c_e, c_u]), np.zeros((4, 2)),
        states=[*g.state_labels, *k.state_labels], inputs=list(_D),
        outputs=["e[0]", "e[1]", *_U], name=f"{design.kind}_closed_loop")
    # L = -K G_u: the plant driven at its input, the controller's output negated.
    a_l = np.block([[a, np.zeros((n, nk))], [bk @ c, ak]])
    b_l = np.vstack([b_u, np.zeros((nk, 2))])
    c_l = -np.hstack([dk @ c, ck])
    loop = control.ss(a_l, b_l, c_l, np.zeros((2, 2)),
                      states=[*g.state_labels, *k.state_labels],
                      inputs=["u_in[0]", "u_in[1]"], outputs=["u_out[0]", "u_out[1]"],
                      name=f"{design.kind}_loop")
    phi = None if design.implementation.switching != "fixed" else (
        design.boundary_layer if boundary_layer is None else float(boundary_layer))
    return LinearLoop(design, p, phi, k, g, closed, loop)


# -- margins -----------------------------------------------------------------------------

def siso_margins(loop, omega) -> dict:
    """Gain and phase margins of a SISO loop, from its response on a grid.

    :func:`control.stability_margins` is given the loop's frequency response on
    ``omega`` (an FRD, spline-interpolated between the points): its polynomial
    method finds a spurious phase crossover at ``w = 0`` for a loop with an
    integrator and fails on sharp resonances.

    Parameters
    ----------
    loop : control.LTI
        SISO loop transfer, negative-feedback convention.
    omega : array_like
        Frequencies [rad per time unit]; use :func:`frequency_grid` (the crossovers
        must lie inside).

    Returns
    -------
    dict
        ``gain_margin_db`` [dB] (``None`` without a phase crossover: infinite),
        ``phase_margin_deg`` [deg] (``None`` without a gain crossover),
        ``stability_margin``, the least distance of ``L(jw)`` to -1 over the grid
        (``1 / max|S(jw)|``; python-control's own figure only looks at interior
        local minima) [-],
        ``phase_crossover_frequency`` and ``gain_crossover_frequency`` [rad per time
        unit] (``None`` when there is none).
    """
    omega = np.asarray(omega, dtype=float)
    h = _response(loop, omega)[0, 0]
    frd = control.frd(h, omega, smooth=True)
    gm, pm, _, wpc, wgc, _ = control.stability_margins(frd)
    sm = np.min(np.abs(1.0 + h))

    def finite(v):
        v = float(v)
        return v if math.isfinite(v) else None

    gm = finite(gm)
    return {
        "gain_margin_db": None if gm is None or gm <= 0 else 20.0 * math.log10(gm),
        "phase_margin_deg": finite(pm),
        "stability_margin": finite(sm),
        "phase_crossover_frequency": finite(wpc),
        "gain_crossover_frequency": finite(wgc),
    }


@dataclass(frozen=True)
class DiskMargin:
    """Balanced (skew 0) disk margin of a loop, with its frequency dependence.

    Parameters
    ----------
    alpha : float
        Disk margin ``alpha`` = least ``1 / mu(S - I/2)`` over frequency [-].
    gain_margin_db : float or None
        Disk-based gain margin ``20 log10((1 + alpha/2) / (1 - alpha/2))`` [dB]
        (``None``: infinite, ``alpha >= 2``).
    phase_margin_deg : float or None
        Disk-based phase margin ``2 atan(alpha / 2)`` [deg].
    frequency : float
        Where the least margin is [rad per time unit].
    omega : numpy.ndarray
        Frequencies evaluated [rad per time unit].
    alphas : numpy.ndarray
        Disk margin at each of ``omega`` [-].
    """

    alpha: float
    gain_margin_db: float | None
    phase_margin_deg: float | None
    frequency: float
    omega: np.ndarray = field(repr=False)
    alphas: np.ndarray = field(repr=False)


def disk_margin(loop, omega, *, refine_points: int = 11, refine_levels: int = 3) -> DiskMargin:
    """MIMO disk margin by :func:`control.disk_margins`, refined around its minimum.

    Only meaningful for a loop whose closed loop is stable (python-control does not
    check it): :func:`analyze_loop` calls it only then.

    Parameters
    ----------
    loop : control.StateSpace
        Loop transfer ``L`` (square), negative-feedback convention.
    omega : array_like
        Frequencies [rad per time unit]; include the closed loop's lightly damped
        poles (:func:`frequency_grid`).
    refine_points : int, optional
        Points placed, evenly in log frequency, between the two neighbours of the
        current minimum at each refinement level [-].
    refine_levels : int, optional
        Number of refinement levels [-]. Each divides the spacing around the minimum
        by ``(refine_points - 1) / 2 = 5``: three levels take a grid of 8 points per
        decade (spacing 33 %) to 0.27 %, where the smooth (quadratic) minimum is
        resolved to better than 1e-5 relative.

    Returns
    -------
    DiskMargin
    """
    omega = np.asarray(omega, dtype=float)
    alphas, _, _ = control.disk_margins(loop, omega, returnall=True)
    for _ in range(refine_levels if refine_points > 0 else 0):
        i = int(np.argmin(alphas))
        lo, hi = omega[max(i - 1, 0)], omega[min(i + 1, omega.size - 1)]
        if not hi > lo:
            break
        extra = np.geomspace(lo, hi, refine_points)[1:-1]
        a_extra, _, _ = control.disk_margins(loop, extra, returnall=True)
        omega = np.concatenate([omega, extra])
        alphas = np.concatenate([alphas, a_extra])
        order = np.argsort(omega, kind="stable")
        omega, alphas = omega[order], alphas[order]
    i = int(np.argmin(alphas))
    alpha = float(alphas[i])
    half = alpha / 2.0
    gm = None if half >= 1.0 else 20.0 * math.log10((1.0 + half) / (1.0 - half))
    pm = math.degrees(2.0 * math.atan(half))
    return DiskMargin(alpha, gm, pm, float(omega[i]), omega, alphas)


def _sigma_max(h: np.ndarray) -> np.ndarray:
    """Largest singular value of each (n, n, N) frequency response slice."""
    return np.linalg.svd(np.moveaxis(h, 2, 0), compute_uv=False)[:, 0]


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
            "switching_slope": switching_slope(self.loop.design, self.loop.boundary_layer),
            "poles": [[float(z.real), float(z.imag)] for z in self.poles[order]],
            "disk_margin": disk.alpha if ok else None,
            "disk_gain_margin_db": disk.gain_margin_db if ok else None,
            "disk_phase_margin_deg": disk.phase_margin_deg if ok else None,
            "disk_margin_frequency": disk.frequency if ok else None,
            "sensitivity_peak": float(self.sensitivity.max()) if ok else None,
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
    return LoopAnalysis(loop, stable, poles, omega, sigma_s, sigma_t, disk, chans, hinf)


def design_loops(
    design: ControllerDesign,
    plant: PhysicalParameters | DimensionlessParameters | None = None,
    *,
    boundary_layer: float | None = None,
    kinds: Sequence[str] = PAPER_KINDS,
) -> dict[str, LinearLoop]:
    """The linearised loops of several kinds with the same gains.

    Parameters
    ----------
    design : ControllerDesign
        Gains and nominal model, applied to each of ``kinds``
        (:meth:`~gyroctl.laws.ControllerDesign.for_kind`).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The true plant (default ``design.model``, else the paper's).
    boundary_layer : float, optional
        ``phi`` of the switching term's linear form [surface units].
    kinds : sequence of str, optional
        Default: the paper's three.

    Returns
    -------
    dict
        Kind -> :class:`LinearLoop`.
    """
    return {k: linear_loop(design.for_kind(k), plant, boundary_layer=boundary_layer)
            for k in kinds}
