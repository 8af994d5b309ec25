"""Gain feasibility: the four checks of ``gyroctl check-gains``, each a small cvxpy
problem whose certificate is verified (:mod:`gyroctl.lmi`).

* ``surface_decay``: the reduced dynamics on the sliding surface,
  ``2 e' + (c1 + lambda1) e + lambda2 int(e) = 0`` per axis (``paper-notes.md`` item
  6; state ``[int(e), e]``), are exponentially stable with decay rate at least
  ``decay_rate`` (Lyapunov LMI); ``value`` is the largest certified decay rate.
* ``robust_stability``: the linearised closed loop (:mod:`gyroctl.linear`) at every
  vertex of the ``[uncertainty]`` box has a *common* quadratic Lyapunov function
  with decay rate at least ``decay_rate``: sufficient for stability over the box,
  not necessary; ``value`` is the largest certified common decay rate.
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

from gyroctl.laws.design import ControllerDesign
from gyroctl.lmi import SOLVERS, CheckResult, _solve, decay_rate_lmi, max_decay_rate

__all__ = [
    "CHECK_NAMES",
    "GainCheckSettings",
    "fuzzy_reach",
    "surface_decay_check",
    "surface_matrix",
    "switching_gain_check",
]

CHECK_NAMES = ("surface_decay", "robust_stability", "hinf_bound", "switching_gain")


@dataclass(frozen=True)
class GainCheckSettings:
    """Settings of the gain checks (the ``[lmi]`` config table).

    Parameters
    ----------
    decay_rate : float
        Required decay rate [1 per dimensionless time unit]. Default 0.05: the
        paper's gains put the slow surface pole at -0.091, so the default sits below
        it, and ``exp(-0.05 t)`` still falls to ``e^-1`` within the paper's 20-unit
        horizon.
    disturbance_bound : pair of float or None
        Per-axis bound of ``|d_i|`` [force units]; ``None`` takes 3 times the
        gaussian ``std`` per axis (a 3-sigma bound, exceeded by 0.27 % of samples) or
        the exact bound of a deterministic disturbance.
    approximation_bound : float
        ``eps_b``, a bound of the RBF approximation error ``||eps||`` [force units];
        the paper calls it arbitrarily small and gives no value; default 0.
    fuzzy_bound : float
        ``sigma_b``, a bound of the fuzzy approximation error [force units]; default
        0, but a continuous fuzzy basis cannot approximate ``rho S / ||S||`` within
        less than the jump it smooths, so the check uses at least the fuzzy term's
        reach (see :func:`switching_gain_check`).
    """

    decay_rate: float = 0.05
    disturbance_bound: tuple[float, float] | None = None
    approximation_bound: float = 0.0
    fuzzy_bound: float = 0.0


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
    c = design.backstepping_gain + design.proportional_gain
    return np.array([[0.0, 1.0], [-design.integral_gain / 2.0, -c / 2.0]])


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


def fuzzy_reach(design: ControllerDesign) -> float:
    """The largest ``|h_hat(S)|`` the fuzzy term can produce with ``theta0`` [force units].

    A normalised basis gives a convex combination of ``theta0``, so the reach is
    ``max |theta0_m|``; an unnormalised one can add them, up to ``sum |theta0_m|``.
    """
    theta = np.abs(np.asarray(design.theta0))
    return float(theta.max() if design.fuzzy_normalised else theta.sum())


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
        available = design.switching_gain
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

