"""The gyroscope as python-control systems, and its modal figures.

Two factories build the plant of Eq. (4), ``q'' + (D + 2 Omega) q' + K q = u + d``, in
dimensionless units:

* :func:`gyroscope_statespace`, a linear :class:`control.StateSpace` for a fixed
  angular rate ``omega_z``;
* :func:`gyroscope_nlsys`, a :class:`control.NonlinearIOSystem` in which ``omega_z``
  is an extra, possibly time-varying input (the Coriolis term ``-2 Omega q'`` is then
  bilinear in the input and the state).

Both name their signals the same way: states ``q[0]``, ``q[1]``, ``dq[0]``, ``dq[1]``
(``q[0]`` is the x axis, ``q[1]`` the y axis); inputs ``u[0]``, ``u[1]`` (control) and
``d[0]``, ``d[1]`` (disturbance); outputs equal to the states. The right-hand side is
written once, in :func:`gyroscope_acceleration`, a plain function of floats that the
nonlinear system and the fast simulation engine both call.

:func:`modal_analysis` gives the natural frequency, damping ratio and quality factor
of the two modes, named ``drive`` (the mode whose shape is dominated by x) and
``sense`` (by y).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import control
import numpy as np

from gyroctl._numba import helper
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)

__all__ = [
    "INPUT_NAMES",
    "OUTPUT_NAMES",
    "STATE_NAMES",
    "ModalAnalysis",
    "Mode",
    "gyroscope_acceleration",
    "gyroscope_nlsys",
    "gyroscope_statespace",
    "modal_analysis",
]

STATE_NAMES = ("q[0]", "q[1]", "dq[0]", "dq[1]")
"""Plant states: positions and velocities of the x (``[0]``) and y (``[1]``) axes."""
INPUT_NAMES = ("u[0]", "u[1]", "d[0]", "d[1]")
"""Plant inputs: control forces, then disturbance forces."""
OUTPUT_NAMES = STATE_NAMES
"""Plant outputs: the full state (positions, then velocities)."""


@helper
def gyroscope_acceleration(
    q0, q1, dq0, dq1, f0, f1, omega_x_sq, omega_y_sq, omega_xy, d_xx, d_yy, d_xy, omega_z
):
    """Accelerations of the gyroscope, Eq. (4): ``q'' = f - (D + 2 Omega) q' - K q``.

    A plain function of floats, with no allocation, compiled by numba, so that the
    python-control systems, the controller laws (for the model-based dynamics
    ``Gamma(X)``, with ``f = 0``) and the fast simulation engine all call this one
    definition.

    Parameters
    ----------
    q0, q1 : float
        Positions of the x and y axes [-] (units of ``q0``).
    dq0, dq1 : float
        Velocities [-] (per dimensionless time unit).
    f0, f1 : float
        Total applied force per axis, control plus disturbance, ``u + d`` [-].
    omega_x_sq, omega_y_sq, omega_xy, d_xx, d_yy, d_xy : float
        Dimensionless stiffness and damping entries [-].
    omega_z : float
        Dimensionless angular rate [-].

    Returns
    -------
    ddq0, ddq1 : float
        Accelerations of the x and y axes [-].
    """
    ddq0 = f0 - (d_xx * dq0 + (d_xy - 2.0 * omega_z) * dq1) - (omega_x_sq * q0 + omega_xy * q1)
    ddq1 = f1 - ((d_xy + 2.0 * omega_z) * dq0 + d_yy * dq1) - (omega_xy * q0 + omega_y_sq * q1)
    return ddq0, ddq1


def _state_matrices(p: DimensionlessParameters, omega_z: float):
    a = np.zeros((4, 4))
    a[0:2, 2:4] = np.eye(2)
    a[2:4, 0:2] = -p.stiffness
    a[2:4, 2:4] = -p.damping_coriolis(omega_z)
    b = np.zeros((4, 4))
    b[2:4, 0:2] = np.eye(2)
    b[2:4, 2:4] = np.eye(2)
    return a, b, np.eye(4), np.zeros((4, 4))


def gyroscope_statespace(
    params: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    *,
    omega_z: float | None = None,
    name: str = "gyroscope",
) -> control.StateSpace:
    """The gyroscope of Eq. (4) as a linear state-space system for a fixed rate.

    Parameters
    ----------
    params : PhysicalParameters or DimensionlessParameters, optional
        Gyroscope parameters; physical ones are made dimensionless first. Default: the
        paper's set, :data:`~gyroctl.parameters.PAPER_DIMENSIONLESS`.
    omega_z : float, optional
        Dimensionless angular rate [-]; defaults to ``params.omega_z``.
    name : str, optional
        System name used by :func:`control.interconnect`.

    Returns
    -------
    control.StateSpace
        States ``q[0], q[1], dq[0], dq[1]``; inputs ``u[0], u[1], d[0], d[1]``; outputs
        ``q[0], q[1], dq[0], dq[1]``. Time is dimensionless (``t* = omega0 t``).

    Examples
    --------
    >>> import control
    >>> from gyroctl import gyroscope_statespace
    >>> G = gyroscope_statespace()
    >>> Gu = G[['q[0]', 'q[1]'], ['u[0]', 'u[1]']]   # the 2x2 u -> q block
    >>> Gu.ninputs, Gu.noutputs
    (2, 2)
    """
    p = as_dimensionless(params)
    wz = p.omega_z if omega_z is None else float(omega_z)
    a, b, c, d = _state_matrices(p, wz)
    return control.ss(
        a, b, c, d,
        states=list(STATE_NAMES), inputs=list(INPUT_NAMES), outputs=list(OUTPUT_NAMES),
        name=name,
    )


def _nlsys_update(t, x, u, params):
    ddq0, ddq1 = gyroscope_acceleration(
        x[0], x[1], x[2], x[3], u[0] + u[2], u[1] + u[3],
        params["omega_x_sq"], params["omega_y_sq"], params["omega_xy"],
        params["d_xx"], params["d_yy"], params["d_xy"], u[4],
    )
    return np.array([x[2], x[3], ddq0, ddq1])


def gyroscope_nlsys(
    params: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    *,
    name: str = "gyroscope",
) -> control.NonlinearIOSystem:
    """The gyroscope of Eq. (4) with the angular rate as an input.

    The Coriolis term ``-2 Omega(omega_z) q'`` is bilinear in the input ``omega_z`` and
    the velocity, so the system is nonlinear. Its ``params`` (the keys of
    :data:`~gyroctl.parameters.DIMENSIONLESS_FIELDS` except ``omega_z``) can be
    overridden in a simulation without rebuilding it.

    Parameters
    ----------
    params : PhysicalParameters or DimensionlessParameters, optional
        Gyroscope parameters (``params.omega_z`` is not used: the rate is an input).
    name : str, optional
        System name used by :func:`control.interconnect`.

    Returns
    -------
    control.NonlinearIOSystem
        States ``q[0], q[1], dq[0], dq[1]``; inputs ``u[0], u[1], d[0], d[1], omega_z``;
        outputs ``q[0], q[1], dq[0], dq[1]``.
    """
    p = as_dimensionless(params)
    sys_params = {k: v for k, v in p.as_dict().items() if k != "omega_z"}
    return control.nlsys(
        _nlsys_update,
        None,
        states=list(STATE_NAMES),
        inputs=[*INPUT_NAMES, "omega_z"],
        outputs=list(OUTPUT_NAMES),
        params=sys_params,
        name=name,
    )


@dataclass(frozen=True)
class Mode:
    """One vibration mode of the gyroscope.

    Parameters
    ----------
    name : str
        ``"drive"`` (shape dominated by x) or ``"sense"`` (by y).
    natural_frequency : float
        Undamped natural frequency ``|lambda|`` [rad per dimensionless time unit].
    damping_ratio : float
        ``-Re(lambda) / |lambda|`` [-].
    quality_factor : float
        ``1 / (2 damping_ratio)`` [-]; ``inf`` for an undamped mode.
    eigenvalues : tuple of complex
        The eigenvalues of the mode [rad per dimensionless time unit].
    x_fraction : float
        Share of the x axis in the mode's position shape,
        ``|v_x|**2 / (|v_x|**2 + |v_y|**2)`` [-].
    frequency_hz : float or None
        Natural frequency in hertz [Hz], when the physical scales are known.
    """

    name: str
    natural_frequency: float
    damping_ratio: float
    quality_factor: float
    eigenvalues: tuple[complex, ...]
    x_fraction: float
    frequency_hz: float | None

    def as_dict(self) -> dict:
        """JSON-ready dict (eigenvalues as ``[re, im]`` pairs)."""
        return {
            "name": self.name,
            "natural_frequency": self.natural_frequency,
            "damping_ratio": self.damping_ratio,
            "quality_factor": self.quality_factor,
            "frequency_hz": self.frequency_hz,
            "x_fraction": self.x_fraction,
            "eigenvalues": [[z.real, z.imag] for z in self.eigenvalues],
        }


@dataclass(frozen=True)
class ModalAnalysis(Mapping):
    """The two modes of the gyroscope and their split.

    A read-only mapping from the mode name (``"drive"``, ``"sense"``) to its
    :class:`Mode`: ``modes["drive"]``, ``list(modes)``, ``modes.items()`` work as on a
    dict.

    Parameters
    ----------
    modes : tuple of Mode
        ``(drive, sense)``.
    named_by : str
        ``"shape"`` when the mode shapes decided the names, ``"frequency"`` when they
        did not (a mode-matched device) and the modes were named by ascending frequency.
    mode_split : float
        ``sense.natural_frequency - drive.natural_frequency`` [rad per dimensionless
        time unit].
    mode_split_hz : float or None
        The mode split in hertz [Hz], when the physical scales are known.
    """

    modes: tuple[Mode, Mode]
    named_by: str
    mode_split: float
    mode_split_hz: float | None

    def __getitem__(self, name: str) -> Mode:
        for mode in self.modes:
            if mode.name == name:
                return mode
        raise KeyError(name)

    def __iter__(self):
        return iter(mode.name for mode in self.modes)

    def __len__(self) -> int:
        return len(self.modes)

    def as_dict(self) -> dict:
        """JSON-ready dict."""
        return {
            "modes": [m.as_dict() for m in self.modes],
            "named_by": self.named_by,
            "mode_split": self.mode_split,
            "mode_split_hz": self.mode_split_hz,
        }


def _pair_eigenvalues(eigvals: np.ndarray, eigvecs: np.ndarray):
    """Group the four eigenvalues of A into two modes: a conjugate pair each, or, for an
    overdamped mode, two real eigenvalues. Returns a list of (eigenvalues, shape)."""
    # Eigenvalues with |Im| below 1e-12 of their modulus are real to rounding.
    scale = max(float(np.max(np.abs(eigvals))), 1.0)
    is_complex = np.abs(eigvals.imag) > 1e-12 * scale
    groups = []
    for i in np.flatnonzero(is_complex & (eigvals.imag > 0)):
        groups.append(((eigvals[i], np.conj(eigvals[i])), eigvecs[:2, i]))
    real_idx = list(np.flatnonzero(~is_complex))
    # Real eigenvalues come in twos per overdamped mode; pair them by shape, the most
    # x-like two together.
    real_idx.sort(key=lambda i: -_x_fraction(eigvecs[:2, i]))
    for a, b in zip(real_idx[0::2], real_idx[1::2], strict=True):
        shape = eigvecs[:2, a] if abs(eigvals[a]) <= abs(eigvals[b]) else eigvecs[:2, b]
        groups.append(((complex(eigvals[a].real), complex(eigvals[b].real)), shape))
    return groups


def _x_fraction(shape: np.ndarray) -> float:
    power = np.abs(shape) ** 2
    total = float(power.sum())
    return float(power[0] / total) if total > 0 else 0.5


def modal_analysis(
    params: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    *,
    omega_z: float | None = None,
    shape_tolerance: float = 1e-6,
) -> ModalAnalysis:
    """Natural frequencies, damping ratios and quality factors of the two modes.

    Parameters
    ----------
    params : PhysicalParameters or DimensionlessParameters, optional
        Gyroscope parameters. Default: the paper's set.
    omega_z : float, optional
        Dimensionless angular rate [-]; defaults to ``params.omega_z``.
    shape_tolerance : float, optional
        A mode's shape decides its name only when its x fraction differs from 1/2 by
        more than this [-]. The default, 1e-6, treats shapes equal to rounding (a
        mode-matched device, whose Coriolis-coupled modes are circular) as undecided.

    Returns
    -------
    ModalAnalysis
        The modes ``drive`` and ``sense``. For each mode with eigenvalues
        ``lambda, conj(lambda)``: ``natural_frequency = |lambda|``,
        ``damping_ratio = -Re(lambda) / |lambda|``, ``quality_factor = 1 / (2 zeta)``.
        An overdamped mode with real eigenvalues ``l1, l2`` has
        ``natural_frequency = sqrt(l1 l2)``, ``damping_ratio = -(l1 + l2) / (2 sqrt(l1 l2))``.

    Notes
    -----
    The drive mode is the one whose shape is dominated by the x axis, the sense mode
    the one dominated by y. When the shapes do not decide (both dominated by the same
    axis, or within ``shape_tolerance`` of an even split), the modes are named by
    ascending natural frequency: ``drive`` is the lower.

    Examples
    --------
    The paper's gyroscope: its natural frequencies are close to the square roots of
    the eigenvalues of the stiffness matrix (18.18 and 23.62), and ``Q ~ 2000``.

    >>> from gyroctl.plant import modal_analysis
    >>> modes = modal_analysis()
    >>> list(modes), modes.named_by
    (['drive', 'sense'], 'shape')
    >>> round(modes["drive"].natural_frequency, 2), round(modes["sense"].natural_frequency, 2)
    (18.18, 23.62)
    >>> round(modes["drive"].quality_factor)
    2077
    """
    p = as_dimensionless(params)
    wz = p.omega_z if omega_z is None else float(omega_z)
    a = _state_matrices(p, wz)[0]
    eigvals, eigvecs = np.linalg.eig(a)
    modes = []
    for lam, shape in _pair_eigenvalues(eigvals, eigvecs):
        l1, l2 = lam
        wn = math.sqrt(abs((l1 * l2).real))
        zeta = -float((l1 + l2).real) / (2.0 * wn)
        q = 1.0 / (2.0 * zeta) if zeta > 0 else math.inf
        modes.append((wn, zeta, q, lam, _x_fraction(shape)))
    modes.sort(key=lambda m: m[0])
    fx = [m[4] for m in modes]
    by_shape = (
        min(abs(f - 0.5) for f in fx) > shape_tolerance and (fx[0] - 0.5) * (fx[1] - 0.5) < 0
    )
    if by_shape and fx[1] > fx[0]:
        modes.reverse()  # the x-dominated mode first
    named_by = "shape" if by_shape else "frequency"
    scales = p.scales
    built = []
    for name, (wn, zeta, q, lam, xf) in zip(("drive", "sense"), modes, strict=True):
        hz = float(scales.frequency_to_hz(wn)) if scales is not None else None
        built.append(Mode(name, wn, zeta, q, tuple(complex(z) for z in lam), xf, hz))
    split = built[1].natural_frequency - built[0].natural_frequency
    split_hz = float(scales.frequency_to_hz(split)) if scales is not None else None
    return ModalAnalysis(tuple(built), named_by, split, split_hz)
