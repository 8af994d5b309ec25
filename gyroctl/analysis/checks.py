"""The gain checks: each with a verified certificate or a closed form.

Which checks apply depends on the kind (:func:`check_names`); a check either gives a
verdict (``feasible``, ``infeasible``, ``unverified``, ``solver_error``) or says it is
``not_applicable`` with the reason, and is then left out of the verdict:

* ``surface_decay``: the reduced dynamics on the sliding surface,
  ``2 e' + (c1 + lambda1) e + lambda2 int(e) = 0`` per axis (docs, "Theory", Section 3;
  state ``[int(e), e]``), decay at least at ``decay_rate``: a Lyapunov LMI whose
  certificate is verified. ``value`` is the largest certifiable rate, in closed form
  ``-max Re eig(A)`` (any smaller rate has a quadratic certificate).
* ``robust_stability``: the linearised loop (:mod:`gyroctl.analysis`) at every vertex of
  the ``[uncertainty]`` box has a *common* quadratic Lyapunov function (verified LMI):
  sufficient for stability over the box, not necessary; ``value`` is the largest
  certified common decay rate (a bisection; the gain map checks feasibility only).
* ``hinf_bound``: an H-infinity bound from ``d`` to ``e`` of the nominal linearised
  loop by the bounded real lemma (verified); ``value`` is the bound.
* ``switching_gain`` (fixed switching ``rho S / max(|S|, phi)``): the disturbance and
  the approximation error enter ``S'`` doubled (docs, "Theory", Section 4), so
  sliding needs ``rho > 2 (||d|| + eps_b)``; ``||d||`` over the box ``|d_i| <= E_i``
  is largest at a corner, ``sqrt(E_x^2 + E_y^2)``, a closed form. ``value`` is the
  margin ``rho - 2 (||E|| + eps_b)``.
* ``fuzzy_band`` (the adaptive fuzzy switching): the ultimate bound on ``|S_i|`` that
  an ideal fuzzy term ``theta*' psi(S_i)`` with ``|theta*_m| <= max |theta0|``
  guarantees against ``|d_i| + eps_b`` (docs, "Theory", Section 10); ``value`` is the
  band, feasible when it is within ``surface_tolerance``. With a raw (unnormalised)
  basis the term loses authority far from the centres, no band can be certified, and
  the check is ``not_applicable``.

:func:`evaluate_checks` runs them for one design; :func:`run_checks` for a config,
and :func:`gain_map` over a grid, with the same statuses, so that a map point is
``feasible`` exactly where ``check-gains`` with those gains exits 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from gyroctl.analysis.lmi import SOLVERS, CheckResult, decay_rate_lmi, max_decay_rate
from gyroctl.laws.design import ControllerDesign
from gyroctl.spec import SPEC, record

__all__ = [
    "GainCheckSettings",
    "check_names",
    "fuzzy_band",
    "fuzzy_band_check",
    "hinf_bound_check",
    "ideal_fuzzy_switching",
    "robust_stability_check",
    "surface_decay_check",
    "surface_matrix",
    "switching_gain_check",
]


@record(SPEC, "lmi")
class GainCheckSettings:
    """Settings of the gain checks (the ``[lmi]`` config table).

    The default ``decay_rate`` 0.05 sits below the paper's slow surface pole (-0.091),
    and ``exp(-0.05 t)`` still falls to ``e^-1`` within the paper's 20-unit horizon. A
    negative ``disturbance_bound`` entry takes 3 times the gaussian ``std`` of that
    axis (a 3-sigma bound, exceeded by 0.27 % of samples) or the exact bound of a
    deterministic disturbance (:meth:`resolved`). The default ``surface_tolerance``, 1
    surface unit, is the band of the reaching-time metric: about 1/12 of the surface's
    natural scale on the paper's reference, ``2 qd'(0) = 12.3``.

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


# -- the checks ---------------------------------------------------------------------------

def check_names(design: ControllerDesign) -> tuple[str, ...]:
    """The checks that apply to a design's kind, in the order they are reported.

    Parameters
    ----------
    design : ControllerDesign
        The controller.

    Returns
    -------
    tuple of str
        ``surface_decay`` (for the kinds on the paper's surface), ``robust_stability``
        and ``hinf_bound`` (every kind with a linearisation), then ``switching_gain``
        (fixed switching) or ``fuzzy_band`` (fuzzy switching).
    """
    kind = design.implementation
    last = {"fixed": ("switching_gain",), "fuzzy": ("fuzzy_band",)}.get(kind.switching, ())
    first = ("surface_decay",) if kind.surface else ()
    return (*first, "robust_stability", "hinf_bound", *last)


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
        ``feasible`` when a verified ``P`` exists at ``decay_rate``. ``value`` is the
        largest certifiable rate, ``-max Re eig(A)`` in closed form (``None`` if the
        surface dynamics are unstable): for one matrix every rate below it has a
        quadratic certificate, and none above.
    """
    a = surface_matrix(design)
    best = -float(np.max(np.linalg.eigvals(a).real))
    value = best if best > 0 else None
    at_rate = decay_rate_lmi(a, decay_rate, name="surface_decay", solvers=solvers)
    largest = "none (unstable)" if value is None else format(value, ".6g")
    if at_rate.feasible:
        return CheckResult("surface_decay", "feasible", value, at_rate.certificate,
                           at_rate.solver, f"decay rate {decay_rate:g} certified; largest "
                           f"certifiable -max Re eig(A) = {largest}")
    return CheckResult("surface_decay", at_rate.status, value, at_rate.certificate,
                       at_rate.solver, f"decay rate {decay_rate:g} not certified "
                       f"({at_rate.message}); largest certifiable {largest}")


def switching_gain_check(design: ControllerDesign, disturbance_bound: Sequence[float], *,
                         approximation_bound: float = 0.0) -> CheckResult:
    """Check ``switching_gain``: is the fixed switching gain large enough to slide?

    The required gain is ``2 (||d|| + eps_b)`` for the worst ``d`` in the box
    ``|d_i| <= E_i``: ``||d||`` is convex, so its maximum is at a corner,
    ``sqrt(E_x^2 + E_y^2)`` (closed form).

    Parameters
    ----------
    design : ControllerDesign
        A kind with fixed switching (BPIDGSMC, NBPIDGSMC).
    disturbance_bound : pair of float
        ``E_x, E_y`` [force units].
    approximation_bound : float, optional
        ``eps_b`` [force units]; not used by BPIDGSMC, whose model is exact.

    Returns
    -------
    CheckResult
        ``value`` = ``rho - 2 (||E|| + eps_b)`` [force units], positive when sufficient.
    """
    bound = np.abs(np.asarray(disturbance_bound, dtype=float))
    eps_b = approximation_bound if design.has_rbf else 0.0
    norm = float(math.hypot(*bound))
    required = 2.0 * (norm + eps_b)
    margin = design.rho - required
    return CheckResult(
        "switching_gain", "feasible" if margin > 0 else "infeasible", margin, None, None,
        f"rho = {design.rho:g} vs required 2 (||E|| + eps_b) = {required:.6g} (E = "
        f"{bound[0]:g}, {bound[1]:g}, ||E|| = {norm:.6g}; eps_b = {eps_b:g})")


def ideal_fuzzy_switching(design: ControllerDesign, s) -> np.ndarray:
    """The ideal fuzzy term ``h*(S) = B (psi_PM(S) - psi_NM(S))``, ``B = max |theta0|``.

    The best fuzzy term with parameters of size at most ``B``: ``theta* = (-B, 0, B)``
    on the normalised basis (docs, "Theory", Section 10).

    Parameters
    ----------
    design : ControllerDesign
        Gives the memberships and ``theta0``.
    s : float or array_like
        Surface values ``S_i`` [surface units].

    Returns
    -------
    numpy.ndarray
        ``h*(S)`` [force units], the shape of ``s``.
    """
    s = np.asarray(s, dtype=float)
    c = np.asarray(design.fuzzy_centres, dtype=float)
    logits = -(((s[..., None] - c) / design.fuzzy_width) ** 2)
    logits -= logits.max(axis=-1, keepdims=True)
    mu = np.exp(logits)
    psi = mu / mu.sum(axis=-1, keepdims=True)
    reach = float(np.max(np.abs(design.theta0)))
    return reach * (psi[..., 2] - psi[..., 0])


def fuzzy_band(design: ControllerDesign, bound: float, *, tol: float = 1e-12) -> float:
    """The ultimate bound on ``|S_i|`` of the ideal fuzzy term against ``bound``.

    The smallest ``b >= 0`` with ``h*(S) >= 2 bound`` for ``S >= b`` and
    ``h*(S) <= -2 bound`` for ``S <= -b``: outside ``[-b, b]``,
    ``S_i S_i' < 0`` whatever ``|w_i| <= bound`` (``S_i' = 2 w_i - h*(S_i)``). ``h*`` is
    increasing (a softmax of logits linear in ``S``, with the PM slope above the NM
    one), so each side is one root, found by bisection.

    Parameters
    ----------
    design : ControllerDesign
        A kind with the fuzzy switching, normalised basis.
    bound : float
        ``|w_i| = |d_i + eps_i|`` at most [force units].
    tol : float, optional
        Bisection stops at ``tol (1 + b)`` [surface units] (1e-12: rounding).

    Returns
    -------
    float
        The band ``b`` [surface units]; ``inf`` when ``max |theta0| <= 2 bound`` (the
        term cannot dominate).
    """
    target = 2.0 * float(bound)
    if float(np.max(np.abs(design.theta0))) <= target:
        return math.inf
    sides = []
    for sign in (1.0, -1.0):
        def excess(x, sign=sign):
            return sign * float(ideal_fuzzy_switching(design, sign * x)) - target

        if excess(0.0) >= 0:
            sides.append(0.0)
            continue
        hi = max(abs(c) for c in design.fuzzy_centres) + design.fuzzy_width
        while excess(hi) < 0:
            hi *= 2.0
            if hi > 1e12:
                return math.inf  # numerically out of reach
        lo = 0.0
        while hi - lo > tol * (1.0 + hi):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if excess(mid) < 0 else (lo, mid)
        sides.append(hi)
    return max(sides)


def fuzzy_band_check(design: ControllerDesign, disturbance_bound: Sequence[float], *,
                     approximation_bound: float = 0.0,
                     surface_tolerance: float = 1.0) -> CheckResult:
    """Check ``fuzzy_band``: the ultimate bound on ``|S_i|`` under the fuzzy switching.

    Per axis ``S_i' = 2 w_i - h_i - R_i`` with ``|w_i| <= E_i + eps_b`` (docs,
    "Theory", Sections 4 and 10; the singular term ``R`` cancels against the
    Lyapunov function of ``e1`` as in Section 5). The certificate is the band
    :func:`fuzzy_band` of the ideal term of size ``max |theta0|``, the larger of the
    two axes, compared with ``surface_tolerance``.

    Parameters
    ----------
    design : ControllerDesign
        A kind with the fuzzy switching.
    disturbance_bound : pair of float
        ``E_x, E_y`` [force units].
    approximation_bound : float, optional
        ``eps_b``, bound of the RBF approximation error [force units].
    surface_tolerance : float, optional
        The largest acceptable band [surface units].

    Returns
    -------
    CheckResult
        ``value`` the band [surface units] (``None`` when unbounded);
        ``not_applicable`` for a raw (unnormalised) basis.
    """
    if not design.fuzzy_normalised:
        return CheckResult("fuzzy_band", "not_applicable", None, None, None,
                           "the raw (unnormalised) fuzzy basis loses authority far from "
                           "its centres (h -> 0), so no ultimate bound on |S| can be "
                           "certified; set fuzzy_normalised = true")
    bound = np.abs(np.asarray(disturbance_bound, dtype=float))
    band = max(fuzzy_band(design, e + approximation_bound) for e in bound)
    reach = float(np.max(np.abs(design.theta0)))
    what = (f"ideal fuzzy term of size max |theta0| = {reach:g} against "
            f"2 (|d_i| + eps_b) = 2 ({bound.max():g} + {approximation_bound:g})")
    if not math.isfinite(band):
        return CheckResult("fuzzy_band", "infeasible", None, None, None,
                           f"{what}: cannot dominate, no band")
    status = "feasible" if band <= surface_tolerance else "infeasible"
    return CheckResult("fuzzy_band", status, band, None, None,
                       f"{what}: |S_i| ultimately <= {band:.6g} (tolerance "
                       f"{surface_tolerance:g})")


def _vertex_loops(design: ControllerDesign, box, boundary_layer: float):
    from gyroctl.analysis.linearisation import linear_loop

    # The controller keeps its nominal model at every vertex.
    design = design.replace(model=design.model or box.nominal)
    return [linear_loop(design, box.parameters(v), boundary_layer=boundary_layer)
            for v in box.vertices()]


def robust_stability_check(
    design: ControllerDesign,
    box,
    *,
    boundary_layer: float = 1.0,
    value: bool = True,
    solvers: Sequence[str] = SOLVERS,
) -> CheckResult:
    """Check ``robust_stability``: a common quadratic Lyapunov function over the box.

    The linearised loop (:func:`gyroctl.analysis.linear_loop`, the controller on the
    nominal model) is built at every vertex of ``box``; one ``P`` with
    ``A_v' P + P A_v + 2 alpha P < 0`` for every vertex ``A_v`` certifies exponential
    stability at rate ``alpha`` of every loop in the convex hull of the vertex
    matrices, which contains the whole box because the loop matrix is affine in the
    plant entries (``omega_z`` enters ``M`` linearly). Sufficient, not necessary: a
    box can be robustly stable without a common quadratic function.

    Parameters
    ----------
    design : ControllerDesign
        The controller (nominal model ``design.model``, else the box's nominal).
    box : gyroctl.analysis.uncertainty.UncertainBox
        The uncertain plant.
    boundary_layer : float, optional
        ``phi`` of the linearised switching term [surface units].
    value : bool, optional
        Find the largest certified common decay rate by bisection (default); with
        ``False`` only the feasibility LMI at rate 0 is solved (the status is the
        same) and ``value`` is ``None``.
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    CheckResult
        ``feasible`` when a verified common ``P`` exists at rate 0; ``value`` the
        largest certified common decay rate [1 per time unit].
    """
    loops = _vertex_loops(design, box, boundary_layer)
    mats = [loop.closed_loop.A for loop in loops]
    unstable = sum(not loop.stable for loop in loops)
    if unstable:
        return CheckResult("robust_stability", "infeasible", None, None, None,
                           f"{unstable} of {len(loops)} vertex loops are unstable: no "
                           "Lyapunov function can exist")
    if value:
        # Three significant digits are plenty for a certified rate; each bisection step
        # is an LMI with one block per vertex.
        best = max_decay_rate(mats, name="robust_stability", rel_tol=1e-3, solvers=solvers)
    else:
        best = decay_rate_lmi(mats, 0.0, name="robust_stability", solvers=solvers)
    if not best.feasible:
        return CheckResult("robust_stability", best.status, None, best.certificate,
                           best.solver, f"no common quadratic Lyapunov function over "
                           f"{len(mats)} vertices ({best.message}); sufficient, not "
                           "necessary: the box may still be stable")
    slowest = min(-float(np.max(np.linalg.eigvals(a).real)) for a in mats)
    rate = f"certified decay rate {best.value:.4g}" if value else "stability certified"
    return CheckResult("robust_stability", "feasible", best.value if value else None,
                       best.certificate, best.solver,
                       f"common P over {len(mats)} vertices, {rate} (slowest vertex "
                       f"pole {-slowest:.4g}); sufficient, not necessary")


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
    from gyroctl.analysis.linearisation import linear_loop
    from gyroctl.analysis.lmi import hinf_bound_lmi

    loop = linear_loop(design, plant, boundary_layer=boundary_layer)
    sys_ = loop.disturbance_to_error()
    # hinf_bound_lmi rescales internally: the norm here is of order 1e-4.
    return hinf_bound_lmi(sys_.A, sys_.B, sys_.C, sys_.D, name="hinf_bound", solvers=solvers)
