"""Gain feasibility: the four checks of ``gyroctl check-gains``, each a small cvxpy
problem whose certificate is verified (:mod:`gyroctl.lmi`).

* ``surface_decay``: the reduced dynamics on the sliding surface,
  ``2 e' + (c1 + lambda1) e + lambda2 int(e) = 0`` per axis (``paper-notes.md`` item
  6; state ``[int(e), e]``), are exponentially stable with decay rate at least
  ``decay_rate`` (Lyapunov LMI); ``value`` is the largest certified decay rate.
* ``robust_stability``: the linearised closed loop (:mod:`gyroctl.linear`) at every
  vertex of the ``[uncertainty]`` box has a *common* quadratic Lyapunov function:
  sufficient for stability over the box, not necessary; ``value`` is the largest
  certified common decay rate.
* ``hinf_bound``: an H-infinity bound from ``d`` to ``e`` of the nominal linearised
  loop by the bounded real lemma; ``value`` is the bound.
* ``switching_gain``: with the corrected derivation (docs, "Theory and departures"),
  the disturbance and the approximation error enter ``S'`` doubled, so sliding needs
  ``rho > 2 (E + eps_b)`` (``+ sigma_b`` for the fuzzy term), ``E`` a bound of
  ``||d||``; ``value`` is the margin, positive when sufficient.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign
from gyroctl.laws.paper import fuzzy_reach
from gyroctl.lmi import SOLVERS, CheckResult, _solve, decay_rate_lmi, max_decay_rate
from gyroctl.spec import MAP_GAINS, SPEC, record

__all__ = [
    "CHECK_NAMES",
    "GainCheckSettings",
    "GainMap",
    "GainReport",
    "fuzzy_reach",
    "gain_map",
    "gain_settings",
    "hinf_bound_check",
    "robust_stability_check",
    "run_checks",
    "surface_decay_check",
    "surface_matrix",
    "switching_gain_check",
]

CHECK_NAMES = ("surface_decay", "robust_stability", "hinf_bound", "switching_gain")


@record(SPEC, "lmi")
class GainCheckSettings:
    """Settings of the gain checks (the ``[lmi]`` config table).

    The default ``decay_rate`` 0.05 sits below the paper's slow surface pole (-0.091),
    and ``exp(-0.05 t)`` still falls to ``e^-1`` within the paper's 20-unit horizon. A
    negative ``disturbance_bound`` entry takes 3 times the gaussian ``std`` of that
    axis (a 3-sigma bound, exceeded by 0.27 % of samples) or the exact bound of a
    deterministic disturbance (:meth:`resolved`). A continuous fuzzy basis cannot
    approximate ``rho S / ||S||`` within less than the jump it smooths, so the
    switching check uses at least the fuzzy term's reach for ``fuzzy_bound`` (see
    :func:`switching_gain_check`).

    {parameters}
    """

    def resolved(self, disturbance) -> GainCheckSettings:
        """These settings with a negative ``disturbance_bound`` entry taken from
        ``disturbance`` (:meth:`gyroctl.sources.Disturbance.bound`).

        Parameters
        ----------
        disturbance : Disturbance
            The disturbance of the scenario.

        Returns
        -------
        GainCheckSettings
        """
        derived = disturbance.bound()
        bound = tuple(d if g < 0 else g
                      for g, d in zip(self.disturbance_bound, derived, strict=True))
        return self.replace(disturbance_bound=bound)


def surface_matrix(design: ControllerDesign) -> np.ndarray:
    """State matrix of the reduced dynamics on the surface, per axis.

    With ``e2 = e' + c1 e`` the surface (17) with ``f = 0`` is
    ``S = 2 e' + (c1 + lambda1) e + lambda2 int(e)``; on ``S = 0``, with the state
    ``z = [int(e), e]``, ``z' = A z`` and

    ``A = [[0, 1], [-lambda2 / 2, -(c1 + lambda1) / 2]]``.

    Parameters
    ----------
    design : ControllerDesign
        Gives ``c1``, ``lambda1``, ``lambda2``.

    Returns
    -------
    numpy.ndarray
        ``(2, 2)`` [1 per time unit]; both axes have the same matrix.
    """
    c = design.c1 + design.lambda1
    return np.array([[0.0, 1.0], [-design.lambda2 / 2.0, -c / 2.0]])


def surface_decay_check(design: ControllerDesign, decay_rate: float, *,
                        solvers: Sequence[str] = SOLVERS) -> CheckResult:
    """Check ``surface_decay``: the surface dynamics decay at least at ``decay_rate``.

    Parameters
    ----------
    design : ControllerDesign
        The gains.
    decay_rate : float
        Required decay rate [1 per time unit].
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    CheckResult
        ``feasible`` when a verified ``P`` exists at ``decay_rate``; ``value`` the
        largest certified rate (``None`` if the surface dynamics are unstable).
    """
    a = surface_matrix(design)
    at_rate = decay_rate_lmi(a, decay_rate, name="surface_decay", solvers=solvers)
    best = max_decay_rate(a, name="surface_decay", solvers=solvers)
    value = best.value if best.feasible else None
    if at_rate.status == "feasible":
        return CheckResult("surface_decay", "feasible", value, at_rate.certificate,
                           at_rate.solver, f"decay rate {decay_rate:g} certified; largest "
                           f"certified {value:.6g}")
    return CheckResult("surface_decay", at_rate.status, value, at_rate.certificate,
                       at_rate.solver, f"decay rate {decay_rate:g} not certified "
                       f"({at_rate.message}); largest certified "
                       f"{'none' if value is None else format(value, '.6g')}")


def switching_gain_check(
    design: ControllerDesign,
    disturbance_bound: Sequence[float],
    *,
    approximation_bound: float = 0.0,
    fuzzy_bound: float = 0.0,
    tol: float = 1e-6,
    solvers: Sequence[str] = SOLVERS,
) -> CheckResult:
    """Check ``switching_gain``: is the switching term large enough to slide?

    The required gain is the smallest ``rho_req`` with
    ``rho_req >= 2 (||d|| + eps_b) + sigma_b`` for every ``d`` in the box
    ``|d_i| <= E_i``: a small second-order cone program over the box's vertices
    (``||d||`` is convex, so its maximum over the box is at a vertex), solved by
    cvxpy and verified against the vertices.

    The available gain is ``rho`` for BPIDGSMC and NBPIDGSMC. For NBPIDGSMFC it is the
    fuzzy term's reach (:func:`fuzzy_reach`), and ``sigma_b`` is at least that reach:
    the ideal ``rho S / ||S||`` jumps by ``2 rho`` at ``S = 0`` and a continuous
    ``theta' psi(S)`` cannot come within less than ``rho`` of it near the jump, so the
    paper's condition ``rho > E + eps_b + sigma_b`` cannot hold for the fuzzy term.

    Parameters
    ----------
    design : ControllerDesign
        The controller.
    disturbance_bound : pair of float
        ``E_x, E_y`` [force units].
    approximation_bound : float, optional
        ``eps_b`` [force units] (BPIDGSMC uses the exact model: no RBF term).
    fuzzy_bound : float, optional
        ``sigma_b`` [force units] (NBPIDGSMFC only).
    tol : float, optional
        Verification tolerance on ``rho_req``, relative (1e-6: well above the
        solver's accuracy, well below any meaningful gain difference).
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    CheckResult
        ``value`` = available gain - ``rho_req`` (positive when sufficient).
    """
    bound = np.abs(np.asarray(disturbance_bound, dtype=float))
    eps_b = approximation_bound if design.has_rbf else 0.0
    if design.has_fuzzy:
        available = fuzzy_reach(design)
        sigma_b = max(fuzzy_bound, available)
        what = f"fuzzy reach {available:g}"
    else:
        available = design.rho
        sigma_b = 0.0
        what = f"rho = {available:g}"
    vertices = [np.array([sx * bound[0], sy * bound[1]]) for sx in (-1, 1) for sy in (-1, 1)]
    rho = cp.Variable()
    cons = [rho >= 2 * (cp.norm(v, 2) + eps_b) + sigma_b for v in vertices]
    problem = cp.Problem(cp.Minimize(rho), cons)
    solver, status = _solve(problem, solvers)
    if solver is None or status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return CheckResult("switching_gain", "solver_error", None, None, solver, str(status))
    required = float(rho.value)
    exact = max(2 * (float(np.linalg.norm(v)) + eps_b) + sigma_b for v in vertices)
    if abs(required - exact) > tol * max(1.0, exact):
        return CheckResult("switching_gain", "unverified", None, None, solver,
                           f"required gain {required:.6g} disagrees with the vertex "
                           f"bound {exact:.6g}")
    margin = available - exact
    status_out = "feasible" if margin > 0 else "infeasible"
    note = (f"{what} vs required 2 (||d|| + eps_b) + sigma_b = {exact:.6g} "
            f"(E = {bound[0]:g}, {bound[1]:g}; eps_b = {eps_b:g}; sigma_b = {sigma_b:g})")
    if design.has_fuzzy:
        note += "; sigma_b >= the fuzzy reach for any continuous fuzzy basis"
    return CheckResult("switching_gain", status_out, margin, None, solver, note)



def _vertex_loops(design: ControllerDesign, box, boundary_layer: float):
    from gyroctl.linear import linear_loop

    # The controller keeps its nominal model at every vertex.
    design = design.replace(model=design.model or box.nominal)
    return [linear_loop(design, box.parameters(v), boundary_layer=boundary_layer)
            for v in box.vertices()]


def robust_stability_check(
    design: ControllerDesign,
    box,
    *,
    boundary_layer: float = 1.0,
    solvers: Sequence[str] = SOLVERS,
) -> CheckResult:
    """Check ``robust_stability``: a common quadratic Lyapunov function over the box.

    The linearised loop (:func:`gyroctl.linear.linear_loop`, the controller on the
    nominal model) is built at every vertex of ``box``; one ``P`` with
    ``A_v' P + P A_v + 2 alpha P < 0`` for every vertex ``A_v`` certifies exponential
    stability at rate ``alpha`` of every loop in the convex hull of the vertex
    matrices, which contains the whole box because the loop matrix is affine in the
    plant entries (``omega_z`` enters ``M`` linearly). Sufficient, not necessary: a
    box can be robustly stable without a common quadratic function.

    Parameters
    ----------
    design : ControllerDesign
        The controller (nominal model in ``design.model``).
    box : gyroctl.uncertainty.UncertainBox
        The uncertain plant.
    boundary_layer : float, optional
        ``phi`` of the linearised switching term [surface units].
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    CheckResult
        ``feasible`` when a verified common ``P`` exists (``alpha = 0``); ``value`` the
        largest certified common decay rate [1 per time unit].
    """
    loops = _vertex_loops(design, box, boundary_layer)
    mats = [loop.closed_loop.A for loop in loops]
    unstable = sum(not loop.stable for loop in loops)
    if unstable:
        return CheckResult("robust_stability", "infeasible", None, None, None,
                           f"{unstable} of {len(loops)} vertex loops are unstable: no "
                           "Lyapunov function can exist")
    # Three significant digits are plenty for a certified rate; each bisection step is
    # an LMI with one block per vertex.
    best = max_decay_rate(mats, name="robust_stability", rel_tol=1e-3, solvers=solvers)
    if not best.feasible:
        return CheckResult("robust_stability", best.status, None, best.certificate,
                           best.solver, f"no common quadratic Lyapunov function over "
                           f"{len(mats)} vertices ({best.message}); sufficient, not "
                           "necessary: the box may still be stable")
    slowest = min(-float(np.max(np.linalg.eigvals(a).real)) for a in mats)
    return CheckResult("robust_stability", "feasible", best.value, best.certificate,
                       best.solver, f"common P over {len(mats)} vertices, certified decay "
                       f"rate {best.value:.4g} (slowest vertex pole {-slowest:.4g}); "
                       "sufficient, not necessary")


def hinf_bound_check(
    design: ControllerDesign,
    plant=None,
    *,
    boundary_layer: float = 1.0,
    solvers: Sequence[str] = SOLVERS,
) -> CheckResult:
    """Check ``hinf_bound``: an H-infinity bound from ``d`` to ``e`` (bounded real lemma).

    Parameters
    ----------
    design : ControllerDesign
        The controller.
    plant : DimensionlessParameters, optional
        The plant (default: the nominal model).
    boundary_layer : float, optional
        ``phi`` of the linearised switching term [surface units].
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    CheckResult
        ``value`` the certified bound [position per force unit] (equal to the norm at
        the optimum); ``"infeasible"`` for an unstable loop.
    """
    from gyroctl.linear import linear_loop
    from gyroctl.lmi import hinf_bound_lmi

    loop = linear_loop(design, plant, boundary_layer=boundary_layer)
    sys_ = loop.disturbance_to_error()
    # hinf_bound_lmi rescales internally: the norm here is of order 1e-4.
    return hinf_bound_lmi(sys_.A, sys_.B, sys_.C, sys_.D, name="hinf_bound", solvers=solvers)


@dataclass(frozen=True)
class GainReport:
    """All four checks for one configuration.

    Attributes
    ----------
    checks : list of CheckResult
        In :data:`CHECK_NAMES` order.
    seconds : float
        Wall time [s].
    """

    checks: list[CheckResult]
    seconds: float

    @property
    def feasible(self) -> bool:
        """Whether every check is feasible."""
        return all(c.feasible for c in self.checks)

    def as_dict(self) -> dict:
        """The JSON of ``gyroctl check-gains --json``."""
        return {"feasible": self.feasible,
                "checks": [{k: c.as_dict()[k] for k in ("name", "status", "value", "solver",
                                                         "message")} for c in self.checks]}


def run_checks(config, *, solvers: Sequence[str] = SOLVERS) -> GainReport:
    """Run the four checks for a validated config.

    Parameters
    ----------
    config : gyroctl.config.Config
        The configuration (``[controller]``, ``[uncertainty]``, ``[analysis]``
        ``boundary_layer``, ``[disturbance]``, ``[lmi]``).
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    GainReport
    """
    import time

    from gyroctl.scenario import Scenario
    from gyroctl.studies.analysis import AnalysisSettings

    start = time.perf_counter()
    scenario = Scenario.from_config(config)
    analysis = AnalysisSettings.from_config(config)
    settings = gain_settings(config, scenario)
    design = scenario.design
    phi = analysis.boundary_layer
    checks = [
        surface_decay_check(design, settings.decay_rate, solvers=solvers),
        robust_stability_check(design, analysis.box, boundary_layer=phi, solvers=solvers),
        hinf_bound_check(design, scenario.plant, boundary_layer=phi, solvers=solvers),
        switching_gain_check(design, settings.disturbance_bound,
                             approximation_bound=settings.approximation_bound,
                             fuzzy_bound=settings.fuzzy_bound, solvers=solvers),
    ]
    return GainReport(checks, time.perf_counter() - start)


def gain_settings(config, scenario) -> GainCheckSettings:
    """The ``[lmi]`` settings, with the disturbance bound resolved.

    Parameters
    ----------
    config : gyroctl.config.Config
        The configuration.
    scenario : gyroctl.scenario.Scenario
        Its scenario (gives the disturbance).

    Returns
    -------
    GainCheckSettings
    """
    try:
        settings = GainCheckSettings(**config.given_values("lmi"))
    except ParameterError as exc:
        raise config.error("lmi", exc) from None
    return settings.resolved(scenario.disturbance)


@dataclass(frozen=True)
class GainMap:
    """The checks over a grid of two gains.

    Attributes
    ----------
    x_gain, y_gain : str
        The ``[controller]`` keys varied.
    x, y : numpy.ndarray
        Grid values.
    status : numpy.ndarray
        ``(len(y), len(x))`` strings: ``"feasible"`` when ``surface_decay`` and
        ``hinf_bound`` are both feasible, else the first failing status.
    surface_decay_rate : numpy.ndarray
        ``(len(y), len(x))`` largest certified surface decay rate (NaN if none).
    hinf_bound : numpy.ndarray
        ``(len(y), len(x))`` certified H-infinity bound d -> e (NaN if none).
    seconds : float
        Wall time [s].
    """

    x_gain: str
    y_gain: str
    x: np.ndarray
    y: np.ndarray
    status: np.ndarray
    surface_decay_rate: np.ndarray
    hinf_bound: np.ndarray
    seconds: float

    def rows(self):
        """CSV rows: ``x, y, status, surface_decay_rate, hinf_bound``."""
        for j, yv in enumerate(self.y):
            for i, xv in enumerate(self.x):
                yield (xv, yv, self.status[j, i], self.surface_decay_rate[j, i],
                       self.hinf_bound[j, i])


def gain_map(
    design: ControllerDesign,
    x_gain: str,
    x_values,
    y_gain: str,
    y_values,
    *,
    decay_rate: float,
    plant=None,
    boundary_layer: float = 1.0,
    solvers: Sequence[str] = SOLVERS,
) -> GainMap:
    """Run ``surface_decay`` and ``hinf_bound`` over a grid of two gains.

    Parameters
    ----------
    design : ControllerDesign
        The base design.
    x_gain, y_gain : str
        ``[controller]`` keys (the paper's symbols: ``"lambda1"``, ``"rho"``, ...).
    x_values, y_values : array_like
        Grid values of each gain.
    decay_rate : float
        Required surface decay rate [1 per time unit].
    plant : PhysicalParameters or DimensionlessParameters, optional
        The plant of the linearised loops (default: the design's nominal model).
    boundary_layer : float, optional
        ``phi`` of the linearised switching term [surface units].
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    GainMap
    """
    import time

    for field_name, key in (("x_gain", x_gain), ("y_gain", y_gain)):
        if key not in MAP_GAINS:
            raise ParameterError(field_name, key, "be one of " + ", ".join(MAP_GAINS))
        if not design.uses(key):
            raise ParameterError(field_name, key, f"be a gain that {design.kind} uses "
                                 "(its linearised switching uses theta0, not rho)"
                                 if key == "rho" else f"be a gain that {design.kind} uses")
    if x_gain == y_gain:
        raise ParameterError("y_gain", y_gain, "differ from x_gain")
    start = time.perf_counter()
    xs, ys = np.asarray(x_values, dtype=float), np.asarray(y_values, dtype=float)
    status = np.empty((ys.size, xs.size), dtype=object)
    rate = np.full(status.shape, np.nan)
    bound = np.full(status.shape, np.nan)
    for j, yv in enumerate(ys):
        for i, xv in enumerate(xs):
            try:
                d = design.replace(**{x_gain: float(xv), y_gain: float(yv)})
            except ParameterError as exc:
                status[j, i] = f"invalid ({exc.field})"
                continue
            # The status is the very check of check-gains at decay_rate; the rate (three
            # digits are enough for a map) comes from the bisection.
            at_rate = decay_rate_lmi(surface_matrix(d), decay_rate, name="surface_decay",
                                     solvers=solvers)
            sd = max_decay_rate(surface_matrix(d), name="surface_decay", rel_tol=1e-3,
                                solvers=solvers)
            hb = hinf_bound_check(d, plant, boundary_layer=boundary_layer, solvers=solvers)
            if sd.feasible:
                rate[j, i] = sd.value
            if hb.feasible:
                bound[j, i] = hb.value
            status[j, i] = at_rate.status if not at_rate.feasible else hb.status
    return GainMap(x_gain, y_gain, xs, ys, status, rate, bound, time.perf_counter() - start)
