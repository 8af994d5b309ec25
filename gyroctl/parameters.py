"""Gyroscope parameters: physical (SI) and dimensionless, validated and frozen.

The model is the two-axis vibratory gyroscope of Chu, Fei and Hou (2019), Eq. (1):

.. math::

    m \\ddot x + d_{xx} \\dot x + d_{xy} \\dot y + k_{xx} x + k_{xy} y
        = u_x + d_x + 2 m \\Omega_z \\dot y

    m \\ddot y + d_{xy} \\dot x + d_{yy} \\dot y + k_{xy} x + k_{yy} y
        = u_y + d_y - 2 m \\Omega_z \\dot x

and its dimensionless form, Eq. (2)-(4), obtained with the length scale ``q0``, the
frequency scale ``omega0`` and time ``t* = omega0 t``:

.. math::

    \\ddot q + (D + 2 \\Omega) \\dot q + K q = u + d,
    \\quad K = \\begin{bmatrix} \\omega_x^2 & \\omega_{xy} \\\\
                                \\omega_{xy} & \\omega_y^2 \\end{bmatrix},
    \\quad \\Omega = \\begin{bmatrix} 0 & -\\Omega_z \\\\ \\Omega_z & 0 \\end{bmatrix}.

Units convention (used by every part of gyroctl)
-------------------------------------------------
Models, simulation and analysis work in the paper's dimensionless units: time
``t* = omega0 t``, position ``q / q0``, force ``u / (m omega0**2 q0)``, frequency in
rad per dimensionless time unit. Physical quantities appear only where the physical
scales are known (a :class:`PhysicalParameters` set), and a JSON or CSV key is in SI
units only when its name ends in ``_hz``, ``_s``, ``_m`` or ``_n``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from gyroctl._checks import real_number as _check_finite
from gyroctl.errors import ParameterError

__all__ = [
    "DIMENSIONLESS_FIELDS",
    "PAPER_DIMENSIONLESS",
    "PAPER_PARAMETERS",
    "PHYSICAL_FIELDS",
    "DimensionlessParameters",
    "PhysicalParameters",
    "Scales",
    "as_dimensionless",
]

PHYSICAL_FIELDS = (
    "mass", "k_xx", "k_yy", "k_xy", "d_xx", "d_yy", "d_xy", "omega_z", "q0", "omega0",
)
"""Names of the physical parameters, in SI units, in their canonical order."""

DIMENSIONLESS_FIELDS = (
    "omega_x_sq", "omega_y_sq", "omega_xy", "d_xx", "d_yy", "d_xy", "omega_z",
)
"""Names of the dimensionless parameters of Eq. (2)-(4), in their canonical order."""


def _check_positive(name: str, value: float) -> None:
    if not value > 0.0:
        raise ParameterError(name, value, "be > 0")


def _check_stiffness(names: tuple[str, str, str], kxx: float, kyy: float, kxy: float) -> None:
    """Raise unless [[kxx, kxy], [kxy, kyy]] is symmetric positive definite."""
    for name, value in zip(names[:2], (kxx, kyy), strict=True):
        if not value > 0.0:
            raise ParameterError(
                name, value, "be > 0 (the stiffness matrix must be positive definite)"
            )
    det = kxx * kyy - kxy * kxy
    if not det > 0.0:
        raise ParameterError(
            names[2],
            kxy,
            f"satisfy {names[2]}**2 < {names[0]} * {names[1]} = {kxx * kyy!r} "
            "(the stiffness matrix must be positive definite)",
        )


def _check_damping(names: tuple[str, str, str], dxx: float, dyy: float, dxy: float) -> None:
    """Raise unless [[dxx, dxy], [dxy, dyy]] is symmetric positive semidefinite."""
    for name, value in zip(names[:2], (dxx, dyy), strict=True):
        if value < 0.0:
            raise ParameterError(
                name, value, "be >= 0 (the damping matrix must be positive semidefinite)"
            )
    # A 2x2 symmetric matrix with a non-negative diagonal is PSD iff its determinant is
    # >= 0. The tolerance, 1e-12 of dxx*dyy, forgives only the rounding of a matrix that
    # is singular by construction (dxy**2 == dxx*dyy).
    det = dxx * dyy - dxy * dxy
    if det < -1e-12 * (dxx * dyy):
        raise ParameterError(
            names[2],
            dxy,
            f"satisfy {names[2]}**2 <= {names[0]} * {names[1]} = {dxx * dyy!r} "
            "(the damping matrix must be positive semidefinite)",
        )


@dataclass(frozen=True)
class Scales:
    """Physical scales of the dimensionless model.

    Parameters
    ----------
    mass : float
        Proof mass ``m`` [kg].
    q0 : float
        Reference length ``q0`` [m].
    omega0 : float
        Reference frequency ``omega0`` [rad/s]; dimensionless time is ``t* = omega0 t``.
    """

    mass: float
    q0: float
    omega0: float

    def __post_init__(self) -> None:
        for name in ("mass", "q0", "omega0"):
            value = _check_finite(name, getattr(self, name))
            _check_positive(name, value)
            object.__setattr__(self, name, value)

    @property
    def time_unit_s(self) -> float:
        """Duration of one dimensionless time unit, ``1 / omega0`` [s]."""
        return 1.0 / self.omega0

    @property
    def length_unit_m(self) -> float:
        """Length of one dimensionless length unit, ``q0`` [m]."""
        return self.q0

    @property
    def force_unit_n(self) -> float:
        """Force of one dimensionless force unit, ``m omega0**2 q0`` [N]."""
        return self.mass * self.omega0**2 * self.q0

    def time_to_seconds(self, t):
        """Convert dimensionless time ``t*`` [-] to seconds [s].

        Parameters
        ----------
        t : float or array_like
            Dimensionless time ``t*`` [-].

        Returns
        -------
        numpy.ndarray
            Time [s].
        """
        return np.asarray(t, dtype=float) / self.omega0

    def seconds_to_time(self, t_s):
        """Convert time in seconds [s] to dimensionless time ``t* = omega0 t`` [-].

        Parameters
        ----------
        t_s : float or array_like
            Time [s].

        Returns
        -------
        numpy.ndarray
            Dimensionless time [-].
        """
        return np.asarray(t_s, dtype=float) * self.omega0

    def length_to_metres(self, q):
        """Convert a dimensionless position ``q / q0`` [-] to metres [m].

        Parameters
        ----------
        q : float or array_like
            Dimensionless position ``q / q0`` [-].

        Returns
        -------
        numpy.ndarray
            Position [m].
        """
        return np.asarray(q, dtype=float) * self.q0

    def metres_to_length(self, q_m):
        """Convert a position in metres [m] to the dimensionless ``q / q0`` [-].

        Parameters
        ----------
        q_m : float or array_like
            Position [m].

        Returns
        -------
        numpy.ndarray
            Dimensionless position [-].
        """
        return np.asarray(q_m, dtype=float) / self.q0

    def force_to_newtons(self, u):
        """Convert a dimensionless force ``u / (m omega0**2 q0)`` [-] to newtons [N].

        Parameters
        ----------
        u : float or array_like
            Dimensionless force [-].

        Returns
        -------
        numpy.ndarray
            Force [N].
        """
        return np.asarray(u, dtype=float) * self.force_unit_n

    def newtons_to_force(self, u_n):
        """Convert a force in newtons [N] to the dimensionless ``u / (m omega0**2 q0)``.

        Parameters
        ----------
        u_n : float or array_like
            Force [N].

        Returns
        -------
        numpy.ndarray
            Dimensionless force [-].
        """
        return np.asarray(u_n, dtype=float) / self.force_unit_n

    def frequency_to_hz(self, omega):
        """Convert a dimensionless angular frequency [rad per ``t*`` unit] to hertz [Hz].

        Parameters
        ----------
        omega : float or array_like
            Dimensionless angular frequency [rad per ``t*`` unit].

        Returns
        -------
        numpy.ndarray
            Frequency [Hz].
        """
        return np.asarray(omega, dtype=float) * self.omega0 / (2.0 * math.pi)

    def hz_to_frequency(self, f_hz):
        """Convert a frequency in hertz [Hz] to dimensionless rad per ``t*`` unit.

        Parameters
        ----------
        f_hz : float or array_like
            Frequency [Hz].

        Returns
        -------
        numpy.ndarray
            Dimensionless angular frequency [rad per ``t*`` unit].
        """
        return np.asarray(f_hz, dtype=float) * (2.0 * math.pi) / self.omega0


@dataclass(frozen=True)
class DimensionlessParameters:
    """Dimensionless gyroscope parameters of Eq. (2)-(4) of Chu, Fei and Hou (2019).

    Parameters
    ----------
    omega_x_sq : float
        ``omega_x**2 = k_xx / (m omega0**2)`` [-].
    omega_y_sq : float
        ``omega_y**2 = k_yy / (m omega0**2)`` [-].
    omega_xy : float
        ``omega_xy = k_xy / (m omega0**2)`` [-].
    d_xx, d_yy, d_xy : float
        Entries of the dimensionless damping matrix ``D* = D / (m omega0)`` [-].
    omega_z : float
        Dimensionless angular rate ``Omega_z* = Omega_z / omega0`` [-].
    scales : Scales or None
        The physical scales, when known (``None`` for a purely dimensionless set).

    Raises
    ------
    ParameterError
        If a value is not finite, the stiffness matrix is not positive definite or the
        damping matrix is not positive semidefinite. The message names the field.
    """

    omega_x_sq: float
    omega_y_sq: float
    omega_xy: float
    d_xx: float
    d_yy: float
    d_xy: float
    omega_z: float
    scales: Scales | None = dataclasses.field(default=None, compare=True)

    def __post_init__(self) -> None:
        for name in DIMENSIONLESS_FIELDS:
            object.__setattr__(self, name, _check_finite(name, getattr(self, name)))
        _check_stiffness(
            ("omega_x_sq", "omega_y_sq", "omega_xy"),
            self.omega_x_sq, self.omega_y_sq, self.omega_xy,
        )
        _check_damping(("d_xx", "d_yy", "d_xy"), self.d_xx, self.d_yy, self.d_xy)

    @property
    def stiffness(self) -> np.ndarray:
        """Dimensionless stiffness matrix ``K*`` (2x2) [-]."""
        return np.array([[self.omega_x_sq, self.omega_xy], [self.omega_xy, self.omega_y_sq]])

    @property
    def damping(self) -> np.ndarray:
        """Dimensionless damping matrix ``D*`` (2x2) [-]."""
        return np.array([[self.d_xx, self.d_xy], [self.d_xy, self.d_yy]])

    def rate_matrix(self, omega_z: float | None = None) -> np.ndarray:
        """Skew rate matrix ``Omega* = [[0, -Omega_z*], [Omega_z*, 0]]`` [-].

        Parameters
        ----------
        omega_z : float, optional
            Dimensionless angular rate [-]; defaults to :attr:`omega_z`.
        """
        wz = self.omega_z if omega_z is None else float(omega_z)
        return np.array([[0.0, -wz], [wz, 0.0]])

    def damping_coriolis(self, omega_z: float | None = None) -> np.ndarray:
        """The matrix ``M = D* + 2 Omega*`` of Eq. (4) (2x2) [-].

        Parameters
        ----------
        omega_z : float, optional
            Dimensionless angular rate [-]; defaults to :attr:`omega_z`.
        """
        return self.damping + 2.0 * self.rate_matrix(omega_z)

    def as_array(self) -> np.ndarray:
        """The parameters as a float array, in the order of :data:`DIMENSIONLESS_FIELDS`."""
        return np.array([getattr(self, name) for name in DIMENSIONLESS_FIELDS], dtype=float)

    def as_dict(self) -> dict[str, float]:
        """The parameters as a dict keyed by :data:`DIMENSIONLESS_FIELDS`."""
        return {name: getattr(self, name) for name in DIMENSIONLESS_FIELDS}

    def replace(self, **changes) -> DimensionlessParameters:
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes
            New values of fields, by name (:data:`DIMENSIONLESS_FIELDS`, ``scales``).

        Returns
        -------
        DimensionlessParameters
        """
        return dataclasses.replace(self, **changes)

    def to_physical(self, scales: Scales | None = None) -> PhysicalParameters:
        """Convert back to physical parameters in SI units.

        Parameters
        ----------
        scales : Scales, optional
            The physical scales; defaults to :attr:`scales`.

        Returns
        -------
        PhysicalParameters

        Raises
        ------
        ParameterError
            If no scales are known.
        """
        scales = self.scales if scales is None else scales
        if scales is None:
            raise ParameterError(
                "scales", None, "be given (mass, q0, omega0) to convert to physical units"
            )
        m, w0 = scales.mass, scales.omega0
        stiff = m * w0**2
        damp = m * w0
        return PhysicalParameters(
            mass=m,
            k_xx=self.omega_x_sq * stiff,
            k_yy=self.omega_y_sq * stiff,
            k_xy=self.omega_xy * stiff,
            d_xx=self.d_xx * damp,
            d_yy=self.d_yy * damp,
            d_xy=self.d_xy * damp,
            omega_z=self.omega_z * w0,
            q0=scales.q0,
            omega0=w0,
        )


@dataclass(frozen=True)
class PhysicalParameters:
    """Physical gyroscope parameters of Eq. (1) of Chu, Fei and Hou (2019), SI units.

    Parameters
    ----------
    mass : float
        Proof mass ``m`` [kg].
    k_xx, k_yy, k_xy : float
        Spring constants and the coupling stiffness [N/m].
    d_xx, d_yy, d_xy : float
        Damping constants and the coupling damping [N s/m].
    omega_z : float
        Angular rate about z, ``Omega_z`` [rad/s].
    q0 : float
        Reference length [m].
    omega0 : float
        Reference frequency [rad/s]. The paper says 1000 Hz, but its printed
        dimensionless values need ``omega0 = 1000 rad/s`` (docs, "Theory", Section 1).

    Raises
    ------
    ParameterError
        If a value is not finite, ``mass``, ``q0`` or ``omega0`` is not positive, the
        stiffness matrix is not positive definite or the damping matrix is not
        positive semidefinite. The message names the field and the value.
    """

    mass: float
    k_xx: float
    k_yy: float
    k_xy: float
    d_xx: float
    d_yy: float
    d_xy: float
    omega_z: float
    q0: float
    omega0: float

    def __post_init__(self) -> None:
        for name in PHYSICAL_FIELDS:
            object.__setattr__(self, name, _check_finite(name, getattr(self, name)))
        for name in ("mass", "q0", "omega0"):
            _check_positive(name, getattr(self, name))
        _check_stiffness(("k_xx", "k_yy", "k_xy"), self.k_xx, self.k_yy, self.k_xy)
        _check_damping(("d_xx", "d_yy", "d_xy"), self.d_xx, self.d_yy, self.d_xy)

    @property
    def scales(self) -> Scales:
        """The physical scales ``(mass, q0, omega0)``."""
        return Scales(mass=self.mass, q0=self.q0, omega0=self.omega0)

    @property
    def stiffness(self) -> np.ndarray:
        """Stiffness matrix (2x2) [N/m]."""
        return np.array([[self.k_xx, self.k_xy], [self.k_xy, self.k_yy]])

    @property
    def damping(self) -> np.ndarray:
        """Damping matrix (2x2) [N s/m]."""
        return np.array([[self.d_xx, self.d_xy], [self.d_xy, self.d_yy]])

    def as_dict(self) -> dict[str, float]:
        """The parameters as a dict keyed by :data:`PHYSICAL_FIELDS`."""
        return {name: getattr(self, name) for name in PHYSICAL_FIELDS}

    def replace(self, **changes) -> PhysicalParameters:
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes
            New values of fields, by name (:data:`PHYSICAL_FIELDS`).

        Returns
        -------
        PhysicalParameters
        """
        return dataclasses.replace(self, **changes)

    def to_dimensionless(self) -> DimensionlessParameters:
        """Convert to the dimensionless parameters of Eq. (2)-(4).

        Returns
        -------
        DimensionlessParameters
            With ``omega_x_sq = k_xx / (m omega0**2)``, ``omega_xy = k_xy / (m omega0**2)``,
            ``d_ij* = d_ij / (m omega0)``, ``omega_z* = Omega_z / omega0``, and the scales
            attached so that results can be converted back to SI units.
        """
        stiff = self.mass * self.omega0**2
        damp = self.mass * self.omega0
        return DimensionlessParameters(
            omega_x_sq=self.k_xx / stiff,
            omega_y_sq=self.k_yy / stiff,
            omega_xy=self.k_xy / stiff,
            d_xx=self.d_xx / damp,
            d_yy=self.d_yy / damp,
            d_xy=self.d_xy / damp,
            omega_z=self.omega_z / self.omega0,
            scales=self.scales,
        )


def as_dimensionless(
    params: PhysicalParameters | DimensionlessParameters,
) -> DimensionlessParameters:
    """Return the dimensionless form of either kind of parameter set.

    Parameters
    ----------
    params : PhysicalParameters or DimensionlessParameters
        A parameter set.

    Returns
    -------
    DimensionlessParameters
    """
    if isinstance(params, PhysicalParameters):
        return params.to_dimensionless()
    if isinstance(params, DimensionlessParameters):
        return params
    raise ParameterError(
        "params", params, "be a PhysicalParameters or DimensionlessParameters instance"
    )


PAPER_PARAMETERS = PhysicalParameters(
    mass=1.8e-7,
    k_xx=63.955,
    k_yy=95.92,
    k_xy=12.779,
    d_xx=1.8e-6,
    d_yy=1.8e-6,
    d_xy=3.6e-7,
    omega_z=100.0,
    q0=1e-6,
    omega0=1000.0,
)
"""The gyroscope of Sec. IV of Chu, Fei and Hou, "Adaptive Neural Backstepping PID
Global Sliding Mode Fuzzy Control of MEMS Gyroscope", IEEE Access 7 (2019),
doi:10.1109/ACCESS.2019.2905927. ``omega0`` is 1000 rad/s, not the printed 1000 Hz:
only rad/s reproduces the printed dimensionless values (docs, "Theory", Section 1)."""

PAPER_DIMENSIONLESS = PAPER_PARAMETERS.to_dimensionless()
"""The dimensionless form of :data:`PAPER_PARAMETERS`: 355.3, 532.9, 70.99, 0.01, 0.01,
0.002, 0.1 to the paper's printed precision (Sec. IV)."""
