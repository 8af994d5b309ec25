"""LMI feasibility with cvxpy: Lyapunov decay, common Lyapunov functions, the bounded
real lemma, with certificates that are verified before anything is called feasible.

Every check returns a :class:`CheckResult` whose ``status`` is

* ``"feasible"``: the solver found a certificate ``P`` *and* it passed a numerical
  verification (eigenvalues of ``P`` and of every LMI, with a stated tolerance);
* ``"infeasible"``: the solver proved the LMI infeasible (or the bisection found no
  feasible point);
* ``"unverified"``: the solver said "optimal" but its certificate fails verification
  (an interior-point solver can report success on a problem that is infeasible by a
  hair);
* ``"solver_error"``: no solver produced an answer;
* ``"not_applicable"``: no certificate can be given honestly for this design (the
  message says why); such a check is left out of a verdict.

Clarabel is the default solver; SCS is tried only when Clarabel fails.

The LMIs (``P = P'``; ``A`` a state matrix, ``alpha`` a decay rate):

* decay rate ``alpha``: ``P >= I``, ``A' P + P A + 2 (alpha + margin) P <= 0`` (all
  ``A`` of a set for a common Lyapunov function; homogeneous in ``P``, hence ``P >= I``
  without loss of generality), verified strictly at ``alpha``;
* bounded real lemma, for ``||C (sI - A)^-1 B + D||_inf < gamma``:
  ``P >= 0``, ``[[A'P + PA + C'C, PB + C'D], [B'P + D'C, D'D - gamma^2 I]] <= 0``,
  minimising ``gamma^2`` (linear in ``P`` and ``gamma^2``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

__all__ = [
    "SOLVERS",
    "STATUSES",
    "CheckResult",
    "decay_rate_lmi",
    "hinf_bound_lmi",
    "max_decay_rate",
]

SOLVERS = ("CLARABEL", "SCS")
"""Solvers in the order they are tried."""
# SCS is the fallback, tried where Clarabel fails, which is mostly near infeasibility;
# with its default 1e5 iterations it then ran 160 s on one 128-vertex LMI (PID) and
# still returned an inaccurate answer that the verification rejects. 5000 iterations
# bound it to a few seconds; an answer it leaves inaccurate is rejected either way.
_OPTIONS = {"SCS": {"max_iters": 5000}}
STATUSES = ("feasible", "infeasible", "unverified", "solver_error", "not_applicable")


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one LMI check.

    Parameters
    ----------
    name : str
        The check's name.
    status : str
        One of :data:`STATUSES`.
    value : float or None
        The check's figure (a decay rate, a bound, a margin), or ``None``.
    certificate : numpy.ndarray or None
        The verified (or, for ``"unverified"``, the rejected) matrix ``P``.
    solver : str or None
        The solver that produced the answer.
    message : str
        What was checked and found, in one line.
    """

    name: str
    status: str
    value: float | None
    certificate: np.ndarray | None
    solver: str | None
    message: str = ""

    @property
    def feasible(self) -> bool:
        """Whether the status is ``"feasible"``."""
        return self.status == "feasible"

    def as_dict(self) -> dict:
        """JSON-ready dict (without the certificate)."""
        return {"name": self.name, "status": self.status, "value": self.value,
                "solver": self.solver, "message": self.message}


def _solve(problem: cp.Problem, solvers: Sequence[str] = SOLVERS):
    """Solve with the first solver that answers; return (solver, cvxpy status)."""
    last = None
    for solver in solvers:
        try:
            with warnings.catch_warnings():
                # SCS and Clarabel warn about inaccurate solutions; the verification
                # below is what decides, so their warnings carry no information here.
                warnings.simplefilter("ignore")
                problem.solve(solver=solver, **_OPTIONS.get(solver, {}))
        except (cp.error.SolverError, ValueError, ArithmeticError) as exc:
            last = exc
            continue
        if problem.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.INFEASIBLE,
                              cp.INFEASIBLE_INACCURATE, cp.UNBOUNDED):
            return solver, problem.status
        last = problem.status
    return None, f"no solver answered ({last})"


def _max_eig(m: np.ndarray) -> float:
    return float(np.max(np.linalg.eigvalsh((m + m.T) / 2)))


def _min_eig(m: np.ndarray) -> float:
    return float(np.min(np.linalg.eigvalsh((m + m.T) / 2)))


class _DecayProblem:
    """The decay-rate LMI of a set of matrices, compiled once for any rate (DPP).

    The rate is a cvxpy parameter, so a bisection re-solves the same canonicalised
    problem instead of rebuilding it at every step.
    """

    def __init__(self, mats, margin, solvers):
        self.mats = mats
        self.solvers = solvers
        n = mats[0].shape[0]
        self.P = cp.Variable((n, n), symmetric=True)
        self.rate = cp.Parameter(nonneg=True)
        eye = np.eye(n)
        cons = [self.P >> eye]
        # Strictness as a rate margin: the solver is asked for rate + margin, so that
        # the verification at rate (strictly negative eigenvalues) holds by 2 margin P
        # >= 2 margin I, far above the solver's accuracy.
        cons += [a.T @ self.P + self.P @ a + 2 * (self.rate + margin) * self.P << 0
                 for a in mats]
        self.problem = cp.Problem(cp.Minimize(cp.trace(self.P)), cons)

    def solve(self, rate, name, tol) -> CheckResult:
        self.rate.value = float(rate)
        solver, status = _solve(self.problem, self.solvers)
        if solver is None:
            return CheckResult(name, "solver_error", None, None, None, str(status))
        if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE) or self.P.value is None:
            return CheckResult(name, "infeasible", None, None, solver,
                               f"no P >= I with A'P + PA + 2 ({rate:g}) P < 0 ({solver})")
        Pv = np.asarray(self.P.value)
        Pv = (Pv + Pv.T) / 2
        scale = max(1.0, float(np.linalg.norm(Pv, 2)))
        worst = max(_max_eig(a.T @ Pv + Pv @ a + 2 * rate * Pv) for a in self.mats)
        ok = _min_eig(Pv) > tol * scale and worst < 0.0
        if not ok:
            return CheckResult(name, "unverified", None, Pv, solver,
                               f"{solver} returned {status}, but the certificate fails "
                               f"(max LMI eigenvalue {worst:.3g}, min eig P "
                               f"{_min_eig(Pv):.3g})")
        return CheckResult(name, "feasible", float(rate), Pv, solver,
                           f"P verified: max LMI eigenvalue {worst:.3g} < 0, "
                           f"min eig P {_min_eig(Pv):.3g}")


def _matrices(matrices):
    return [np.asarray(a, dtype=float) for a in
            ([matrices] if np.ndim(matrices) == 2 else matrices)]


def decay_rate_lmi(
    matrices: Sequence[np.ndarray] | np.ndarray,
    rate: float,
    *,
    name: str = "decay_rate",
    margin: float = 1e-5,
    tol: float = 1e-9,
    solvers: Sequence[str] = SOLVERS,
) -> CheckResult:
    """Is there ``P >= I`` with ``A' P + P A + 2 rate P < 0`` for every ``A``?

    A feasible ``P`` certifies that every ``x' = A x`` (and any switching among the
    ``A``, hence any convex combination) decays at least as ``exp(-rate t)`` in the
    norm ``sqrt(x' P x)``. For several matrices this is a common quadratic Lyapunov
    function: sufficient for robust stability over their convex hull, not necessary.

    Parameters
    ----------
    matrices : array_like or sequence of array_like
        One ``(n, n)`` state matrix or several.
    rate : float
        Decay rate ``alpha`` >= 0 [1 per dimensionless time unit].
    name : str, optional
        Name of the check in the result.
    margin : float, optional
        Strictness, as a decay-rate margin [1 per time unit]: the solver is asked for
        ``rate + margin`` and the certificate is verified at ``rate``, so its LMI
        eigenvalues are at most ``-2 margin`` (with ``P >= I``), far from the solver's
        accuracy. The default 1e-5 makes certified rates conservative by 1e-5, below
        0.1 % of any rate gyroctl's defaults ask for.
    tol : float, optional
        Verification: ``P``'s smallest eigenvalue must exceed ``tol * ||P||`` (1e-9:
        a few thousand times the rounding of the eigenvalue computation for
        ``n <= 10``), and every LMI's largest eigenvalue must be strictly negative, so
        that the certificate proves the decay rate without any tolerance in its favour.
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    CheckResult
        ``value`` is ``rate`` when feasible.
    """
    return _DecayProblem(_matrices(matrices), margin, solvers).solve(rate, name, tol)


def max_decay_rate(
    matrices: Sequence[np.ndarray] | np.ndarray,
    *,
    name: str = "decay_rate",
    upper: float | None = None,
    rel_tol: float = 1e-4,
    max_iter: int = 60,
    margin: float = 1e-5,
    tol: float = 1e-9,
    solvers: Sequence[str] = SOLVERS,
) -> CheckResult:
    """The largest decay rate with a verified Lyapunov certificate, by bisection.

    Parameters
    ----------
    matrices : array_like or sequence of array_like
        One state matrix or several (common Lyapunov function).
    name : str, optional
        Name of the check.
    upper : float, optional
        Upper end of the bisection [1/time unit]; default the smallest
        ``-max Re(eig(A))`` over the matrices (no common certificate can beat any
        single matrix) plus a margin.
    rel_tol : float, optional
        Bisection stops when the bracket is narrower than ``rel_tol * upper`` (1e-4:
        four significant digits, far below what gains are designed to).
    max_iter : int, optional
        Bisection steps at most.
    margin, tol : float, optional
        As in :func:`decay_rate_lmi`.
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    CheckResult
        ``value`` the largest certified rate (the certificate is the one at that
        rate); ``"infeasible"`` when even rate 0 (stability) has no certificate.
    """
    mats = _matrices(matrices)
    spectral = min(-float(np.max(np.linalg.eigvals(a).real)) for a in mats)
    if upper is None:
        upper = max(spectral, 0.0) * 1.001 + 1e-9
    problem = _DecayProblem(mats, margin, solvers)
    best = problem.solve(0.0, name, tol)
    if not best.feasible:
        return best
    lo, hi = 0.0, float(upper)
    for _ in range(max_iter):
        if hi - lo <= rel_tol * max(hi, 1e-12):
            break
        mid = 0.5 * (lo + hi)
        res = problem.solve(mid, name, tol)
        if res.feasible:
            lo, best = mid, res
        elif res.status == "solver_error":
            return res
        else:
            hi = mid
    return CheckResult(name, "feasible", lo, best.certificate, best.solver,
                       f"largest certified decay rate {lo:.6g} (spectral abscissa bound "
                       f"{spectral:.6g})")


def _brl_solve(a, b, c, d, solvers):
    n, m = b.shape
    P = cp.Variable((n, n), symmetric=True)
    g = cp.Variable(nonneg=True)
    top = cp.hstack([a.T @ P + P @ a + c.T @ c, P @ b + c.T @ d])
    bottom = cp.hstack([b.T @ P + d.T @ c, d.T @ d - g * np.eye(m)])
    lmi = cp.vstack([top, bottom])
    problem = cp.Problem(cp.Minimize(g), [P >> 0, (lmi + lmi.T) / 2 << 0])
    solver, status = _solve(problem, solvers)
    if solver is None or status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or g.value is None:
        return solver, status, None, None
    Pv = np.asarray(P.value)
    return solver, status, (Pv + Pv.T) / 2, float(g.value)


def _brl_matrix(a, b, c, d, P, g2):
    m = b.shape[1]
    return np.block([[a.T @ P + P @ a + c.T @ c, P @ b + c.T @ d],
                     [b.T @ P + d.T @ c, d.T @ d - g2 * np.eye(m)]])


def hinf_bound_lmi(
    a: np.ndarray,
    b: np.ndarray,
    c: np.ndarray,
    d: np.ndarray | None = None,
    *,
    name: str = "hinf_bound",
    tol: float = 1e-9,
    solvers: Sequence[str] = SOLVERS,
) -> CheckResult:
    """An H-infinity bound by the bounded real lemma: minimise ``gamma``.

    The certificate is verified with nothing in the bound's favour: every eigenvalue
    of the LMI at the reported ``gamma^2`` must be negative. When the solver's
    ``gamma^2`` leaves a positive eigenvalue within its accuracy, ``gamma^2`` is
    raised by the smallest of 1e-9 .. 1e-4 (relative) that makes them all negative,
    and that raised ``gamma`` is reported; a tolerance relative to the entries would
    mean nothing for the gyroscope loops, whose norms from ``d`` to ``e`` are of
    order 1e-4 (``gamma^2`` of order 1e-8).

    Parameters
    ----------
    a, b, c : numpy.ndarray
        State-space matrices of the map whose norm is bounded.
    d : numpy.ndarray, optional
        Feedthrough (default zero).
    name : str, optional
        Name of the check.
    tol : float, optional
        ``P`` must have no eigenvalue below ``-tol * ||P||`` (1e-9: rounding of the
        eigenvalue computation; a positive semidefinite ``P`` suffices for a Hurwitz
        ``a``).
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    CheckResult
        ``value`` the certified bound ``gamma`` (``>=`` the H-infinity norm, within
        1e-4 relative of it at most); ``"infeasible"`` for an unstable ``a``.
    """
    a, b, c = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (a, b, c))
    m = b.shape[1]
    d = np.zeros((c.shape[0], m)) if d is None else np.atleast_2d(np.asarray(d, dtype=float))
    if np.max(np.linalg.eigvals(a).real) >= 0:
        return CheckResult(name, "infeasible", None, None, None,
                           "the system is not asymptotically stable: no finite H-inf bound")
    solver, status, Pv, g2 = _brl_solve(a, b, c, d, solvers)
    if solver is None:
        return CheckResult(name, "solver_error", None, None, None, str(status))
    if Pv is None:
        return CheckResult(name, "infeasible", None, None, solver, f"{solver}: {status}")
    if _min_eig(Pv) < -tol * max(1.0, float(np.linalg.norm(Pv, 2))):
        return CheckResult(name, "unverified", None, Pv, solver,
                           f"{solver} returned {status}, but P is indefinite "
                           f"(min eigenvalue {_min_eig(Pv):.3g})")
    for bump in (0.0, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4):
        g2v = g2 * (1 + bump)
        worst = _max_eig(_brl_matrix(a, b, c, d, Pv, g2v))
        if worst < 0:
            return CheckResult(name, "feasible", math.sqrt(g2v), Pv, solver,
                               f"bounded real lemma verified: max LMI eigenvalue "
                               f"{worst:.3g} < 0 (gamma^2 raised by {bump:g})")
    return CheckResult(name, "unverified", None, Pv, solver,
                       f"{solver} returned {status}, but the LMI keeps a positive "
                       f"eigenvalue ({worst:.3g}) even with gamma^2 raised by 1e-4")
