"""Uncertain gyroscope parameters: a box, seeded samples and vertices, the worst case.

The box (:class:`UncertainBox`) is centred on a nominal dimensionless gyroscope:

* each stiffness and damping entry varies by a **relative** half-width (config keys
  ``k_xx``, ``k_yy``, ``k_xy`` for the stiffness entries ``omega_x^2``, ``omega_y^2``,
  ``omega_xy``, and ``d_xx``, ``d_yy``, ``d_xy`` for the damping entries): entry
  ``p`` ranges over ``[p (1 - r), p (1 + r)]``, ``0 <= r < 1``;
* the angular rate ``omega_z`` ranges over an **absolute** interval
  ``[omega_z_min, omega_z_max]`` (dimensionless, like every rate in gyroctl).

Every plant of the box must be physical: the stiffness matrix positive definite and
the damping matrix positive semidefinite at every point. Since the diagonal entries
stay positive (``r < 1``), this holds if and only if it holds at the worst corner,
``(1 - r_xx)(1 - r_yy) omega_x^2 omega_y^2 > (1 + r_xy)^2 omega_xy^2`` (and likewise,
with ``>=``, for the damping); a box that fails is refused, naming the key.

:func:`evaluate_uncertainty` closes each of the paper's linearised loops
(:func:`gyroctl.analysis.linear_loop`, controller on the nominal model) around every
plant of ``samples`` seeded uniform random points of the box plus its ``2^m``
vertices (``m`` the number of entries with a non-zero width: 7 by default, 128
vertices), and records the closed-loop poles, the disk margin and the H-infinity norm
from ``d`` to ``e``. The worst case is the smallest disk margin over all samples and
loops, an unstable sample counting as a disk margin of 0. The verdict
``robustly_stable_sampled`` says only that every sampled plant gave a stable loop: a
sampled check, not a certificate.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from gyroctl.analysis.grids import GridSettings, frequency_grid
from gyroctl.analysis.linearisation import linear_loop
from gyroctl.analysis.margins import disk_margin
from gyroctl.analysis.norms import hinf_norm, is_stable
from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign
from gyroctl.parameters import (
    DIMENSIONLESS_FIELDS,
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.spec import PAPER_KINDS, SPEC, record

__all__ = [
    "RELATIVE_ENTRIES",
    "UncertainBox",
    "UncertaintyResult",
    "evaluate_uncertainty",
]

RELATIVE_ENTRIES = {
    "k_xx": "omega_x_sq",
    "k_yy": "omega_y_sq",
    "k_xy": "omega_xy",
    "d_xx": "d_xx",
    "d_yy": "d_yy",
    "d_xy": "d_xy",
}
"""``[uncertainty]`` key of each relative half-width -> the dimensionless entry it widens."""


@record(SPEC, "uncertainty", fields=(*RELATIVE_ENTRIES, "omega_z"))
class UncertainBox:
    """A box of uncertain gyroscope parameters around a nominal set.

    The box keys of the ``[uncertainty]`` table: a relative half-width ``r`` gives its
    entry the range ``[p (1 - r), p (1 + r)]`` (``0 <= r < 1``: 1 or more would let the
    entry reach zero or change sign); ``omega_z`` is an absolute range.

    {parameters}
    nominal : DimensionlessParameters or PhysicalParameters, optional
        The centre (default: the paper's gyroscope); physical parameters are made
        dimensionless.

    Raises
    ------
    ParameterError
        For a half-width outside ``[0, 1)``, a reversed ``omega_z`` range, or a box
        with a non-physical corner (stiffness not positive definite: ``k_xy``;
        damping not positive semidefinite: ``d_xy``).
    """

    nominal: DimensionlessParameters = PAPER_DIMENSIONLESS

    def _check(self):
        if isinstance(self.nominal, PhysicalParameters):
            object.__setattr__(self, "nominal", as_dimensionless(self.nominal))
        if not isinstance(self.nominal, DimensionlessParameters):
            raise ParameterError("nominal", self.nominal, "be gyroscope parameters")
        lo, hi = self.omega_z
        if lo > hi:
            raise ParameterError("omega_z", list(self.omega_z), "be [min, max] with min <= max")
        n = self.nominal
        k_corner = (1 - self.k_xx) * (1 - self.k_yy) * n.omega_x_sq * n.omega_y_sq
        k_cross = ((1 + self.k_xy) * n.omega_xy) ** 2
        if not k_corner > k_cross:
            raise ParameterError(
                "k_xy", self.k_xy,
                "keep the stiffness matrix positive definite over the box, i.e. (1 + "
                f"k_xy)^2 omega_xy^2 = {k_cross:.6g} < (1 - k_xx)(1 - k_yy) omega_x_sq "
                f"omega_y_sq = {k_corner:.6g}")
        d_corner = (1 - self.d_xx) * (1 - self.d_yy) * n.d_xx * n.d_yy
        d_cross = ((1 + self.d_xy) * n.d_xy) ** 2
        if d_cross > d_corner:
            raise ParameterError(
                "d_xy", self.d_xy,
                "keep the damping matrix positive semidefinite over the box, i.e. (1 + "
                f"d_xy)^2 d_xy^2 = {d_cross:.6g} <= (1 - d_xx)(1 - d_yy) d_xx d_yy = "
                f"{d_corner:.6g}")

    @property
    def names(self) -> tuple[str, ...]:
        """The seven uncertain entries, in ``DIMENSIONLESS_FIELDS`` order."""
        return DIMENSIONLESS_FIELDS

    def bounds(self) -> np.ndarray:
        """``(7, 2)`` array of ``[low, high]`` per entry of :attr:`names` [-]."""
        rel = {field_: getattr(self, key) for key, field_ in RELATIVE_ENTRIES.items()}
        rows = []
        for name in self.names:
            if name == "omega_z":
                rows.append(self.omega_z)
                continue
            value = getattr(self.nominal, name)
            a, b = value * (1 - rel[name]), value * (1 + rel[name])
            rows.append((min(a, b), max(a, b)))
        return np.array(rows, dtype=float)

    def vertices(self) -> np.ndarray:
        """The ``2^m`` corners of the box, ``m`` the entries with a non-zero width.

        Returns
        -------
        numpy.ndarray
            ``(2^m, 7)`` points, columns as :attr:`names` [-].
        """
        b = self.bounds()
        free = [i for i in range(len(b)) if b[i, 1] > b[i, 0]]
        out = np.tile(b[:, 0], (2**len(free), 1))
        for row, corner in enumerate(itertools.product((0, 1), repeat=len(free))):
            for i, side in zip(free, corner, strict=True):
                out[row, i] = b[i, side]
        return out

    def sample(self, count: int, seed: int = 0) -> np.ndarray:
        """Uniform random points of the box, reproducible from the seed.

        Parameters
        ----------
        count : int
            Number of points.
        seed : int
            Seed of ``numpy.random.SeedSequence`` [-].

        Returns
        -------
        numpy.ndarray
            ``(count, 7)`` points, columns as :attr:`names` [-].
        """
        b = self.bounds()
        rng = np.random.default_rng(np.random.SeedSequence(seed))
        return b[:, 0] + (b[:, 1] - b[:, 0]) * rng.random((int(count), len(b)))

    def parameters(self, point) -> DimensionlessParameters:
        """The gyroscope at a point of the box (columns as :attr:`names`).

        Parameters
        ----------
        point : sequence of 7 floats
            The dimensionless entries, in the order of :attr:`names` [-].

        Returns
        -------
        DimensionlessParameters
            With the nominal model's scales.
        """
        values = dict(zip(self.names, (float(v) for v in point), strict=True))
        return DimensionlessParameters(**values, scales=self.nominal.scales)

    def as_dict(self) -> dict:
        """JSON-ready description: half-widths, ``omega_z`` range and entry bounds."""
        return {
            **{key: getattr(self, key) for key in RELATIVE_ENTRIES},
            "omega_z": list(self.omega_z),
            "bounds": {n: list(b) for n, b in zip(self.names, self.bounds().tolist(),
                                                   strict=True)},
        }


@dataclass(frozen=True)
class UncertaintyResult:
    """Poles, disk margins and norms of each loop over the samples of a box.

    Parameters
    ----------
    box : UncertainBox
        The box.
    points : numpy.ndarray
        ``(N, 7)`` plants sampled (columns :attr:`UncertainBox.names`) [-]: the random
        points first, then the vertices.
    origin : tuple of str
        ``"random"`` or ``"vertex"`` per point.
    seed : int
        Seed of the random points.
    poles : dict
        Kind -> ``(N, n)`` complex closed-loop poles [rad per time unit].
    stable : dict
        Kind -> ``(N,)`` bool.
    disk_margin : dict
        Kind -> ``(N,)`` disk margins [-] (NaN where unstable: not defined).
    hinf_d_to_e : dict
        Kind -> ``(N,)`` H-infinity norms from ``d`` to ``e`` [-] (NaN where unstable).
    """

    box: UncertainBox
    points: np.ndarray
    origin: tuple[str, ...]
    seed: int
    poles: dict = field(repr=False)
    stable: dict = field(repr=False)
    disk_margin: dict = field(repr=False)
    hinf_d_to_e: dict = field(repr=False)

    @property
    def kinds(self) -> tuple[str, ...]:
        """The loops evaluated."""
        return tuple(self.stable)

    @property
    def count(self) -> int:
        """Number of plants sampled (random points plus vertices)."""
        return int(self.points.shape[0])

    @property
    def robustly_stable_sampled(self) -> bool:
        """Every loop stable at every sampled plant (a sampled verdict, not a proof)."""
        return bool(all(s.all() for s in self.stable.values()))

    def spectral_abscissa(self, kind: str) -> np.ndarray:
        """Largest real part of the closed-loop poles per sample [rad per time unit].

        Parameters
        ----------
        kind : str
            The loop (a controller kind of :attr:`kinds`).

        Returns
        -------
        numpy.ndarray
            ``(N,)``, one per sample [rad per time unit].
        """
        return self.poles[kind].real.max(axis=1)

    def worst_case(self) -> dict:
        """The smallest disk margin over all samples and loops (unstable counts as 0).

        Returns
        -------
        dict
            ``loop`` (kind), ``disk_margin`` [-] (0 for an unstable sample, by this
            convention), ``stable``, ``index`` and ``origin`` of the sample, and
            ``parameters`` (the seven dimensionless entries) [-]; ties go to the first
            loop in :attr:`kinds`, then the first sample.
        """
        best = None
        for kind in self.kinds:
            score = np.where(self.stable[kind], self.disk_margin[kind], 0.0)
            i = int(np.argmin(score))
            if best is None or score[i] < best[0]:
                best = (float(score[i]), kind, i)
        if best is None:
            return {"loop": None, "disk_margin": None, "stable": None, "index": None,
                    "origin": None, "parameters": None}
        score, kind, i = best
        return {
            "loop": kind,
            "disk_margin": score,
            "stable": bool(self.stable[kind][i]),
            "index": i,
            "origin": self.origin[i],
            "parameters": dict(zip(self.box.names, self.points[i].tolist(), strict=True)),
        }

    def as_dict(self) -> dict:
        """JSON-ready summary (per-sample values are in :meth:`table`)."""
        loops = {}
        for kind in self.kinds:
            st = self.stable[kind]
            dm = self.disk_margin[kind][st]
            hinf = self.hinf_d_to_e[kind][st]
            loops[kind] = {
                "stable_count": int(st.sum()),
                "unstable_count": int((~st).sum()),
                "disk_margin_min": float(dm.min()) if dm.size else None,
                "disk_margin_median": float(np.median(dm)) if dm.size else None,
                "disk_margin_max": float(dm.max()) if dm.size else None,
                "hinf_d_to_e_max": float(hinf.max()) if hinf.size else None,
                "spectral_abscissa_max": float(self.spectral_abscissa(kind).max())
                if self.count else None,
            }
        return {
            "samples": self.count,
            "random_samples": int(sum(o == "random" for o in self.origin)),
            "vertices": int(sum(o == "vertex" for o in self.origin)),
            "seed": self.seed,
            "box": self.box.as_dict(),
            "robustly_stable_sampled": self.robustly_stable_sampled,
            "worst_case": self.worst_case(),
            "loops": loops,
        }

    def table(self) -> tuple[list[str], list[np.ndarray]]:
        """Per-sample columns for a CSV: the entries, then per loop its figures.

        Returns
        -------
        header : list of str
            ``index``, ``vertex`` (1 for a vertex), the seven entries, then for each
            kind ``<kind>_stable``, ``<kind>_spectral_abscissa``,
            ``<kind>_disk_margin``, ``<kind>_hinf_d_to_e`` (empty where unstable).
        columns : list of numpy.ndarray
        """
        header = ["index", "vertex", *self.box.names]
        cols = [np.arange(self.count, dtype=float),
                np.array([o == "vertex" for o in self.origin], dtype=float),
                *self.points.T]
        for kind in self.kinds:
            header += [f"{kind}_stable", f"{kind}_spectral_abscissa", f"{kind}_disk_margin",
                       f"{kind}_hinf_d_to_e"]
            cols += [self.stable[kind].astype(float), self.spectral_abscissa(kind),
                     self.disk_margin[kind], self.hinf_d_to_e[kind]]
        return header, cols


def evaluate_uncertainty(
    design: ControllerDesign,
    box: UncertainBox | None = None,
    *,
    samples: int = 200,
    seed: int = 0,
    vertices: bool = True,
    boundary_layer: float | None = None,
    grid: GridSettings | None = None,
    points_per_decade: int = 8,
    kinds: Sequence[str] = PAPER_KINDS,
) -> UncertaintyResult:
    """Close each linearised loop around every sampled plant of a box.

    Parameters
    ----------
    design : ControllerDesign
        Gains and nominal model, applied to each of ``kinds``. The controller never
        sees the perturbation: its nominal model is ``design.model``, or the box's
        nominal when that is ``None``.
    box : UncertainBox, optional
        Default: :class:`UncertainBox` around ``design.nominal()``.
    samples : int, optional
        Number of uniform random points [-].
    seed : int, optional
        Seed of ``numpy.random.SeedSequence`` for the random points [-].
    vertices : bool, optional
        Add the box's vertices (default true).
    boundary_layer : float, optional
        ``phi`` of the switching term's linear form [surface units].
    grid : GridSettings, optional
        Range and resonance refinement of each sample's frequency grid (default
        :class:`~gyroctl.analysis.GridSettings()`); its ``points_per_decade`` is replaced
        by ``points_per_decade``.
    points_per_decade : int, optional
        Density of each sample's log grid [-]. The grid is refined around the lightly
        damped poles of the sample's closed loop (the poles of ``S``) and around the
        grid minimum of the disk margin (:func:`~gyroctl.analysis.disk_margin`): 8
        points per decade give the paper's loops' disk margins within 1e-6 of a
        400-per-decade grid (the tests hold them to 1e-5 of the full analysis). A
        coarse grid can miss a second, narrower dip of the margin; the resonance
        refinement covers the dips due to lightly damped closed-loop poles.
    kinds : sequence of str, optional
        Loops to evaluate; default the paper's three.

    Returns
    -------
    UncertaintyResult
    """
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 0:
        raise ParameterError("samples", samples, "be an integer >= 0")
    box = box or UncertainBox(nominal=design.nominal())
    # The controllers keep the nominal model whatever plant they are closed around.
    design = design.replace(model=design.model or box.nominal)
    base = grid or GridSettings()
    settings = GridSettings(**{**base.as_kwargs(), "points_per_decade": points_per_decade})
    random_points = box.sample(samples, seed)
    parts = [random_points]
    origin = ["random"] * samples
    if vertices:
        corners = box.vertices()
        parts.append(corners)
        origin += ["vertex"] * len(corners)
    points = np.vstack(parts)
    designs = {k: design.for_kind(k) for k in kinds}
    poles, stable, dms, norms = {}, {}, {}, {}
    for kind, des in designs.items():
        p_list, s_list, d_list, h_list = [], [], [], []
        for point in points:
            loop = linear_loop(des, box.parameters(point), boundary_layer=boundary_layer)
            pl = loop.poles
            ok = is_stable(pl)
            p_list.append(pl)
            s_list.append(ok)
            if ok:
                omega = frequency_grid(pl, **settings.as_kwargs())
                d_list.append(disk_margin(loop.loop_transfer, omega).alpha)
                h_list.append(hinf_norm(loop.disturbance_to_error()))
            else:
                d_list.append(math.nan)
                h_list.append(math.nan)
        # The plant's 4 states and the controller's linear states (2 integrals for the
        # paper's kinds; PID adds its 2 derivative filters).
        poles[kind] = np.array(p_list, dtype=complex).reshape(len(points), p_list[0].size)
        stable[kind] = np.array(s_list, dtype=bool)
        dms[kind] = np.array(d_list, dtype=float)
        norms[kind] = np.array(h_list, dtype=float)
    return UncertaintyResult(box, points, tuple(origin), int(seed), poles, stable, dms, norms)
