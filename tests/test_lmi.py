"""LMI checks: known feasible and infeasible cases, verification, agreement with
python-control's H-infinity norm."""

import control
import numpy as np
import pytest

from gyroctl.analysis import (
    GainReport,
    fuzzy_band,
    fuzzy_band_check,
    surface_decay_check,
    surface_matrix,
    switching_gain_check,
)
from gyroctl.analysis.lmi import decay_rate_lmi, hinf_bound_lmi, max_decay_rate
from gyroctl.laws import ControllerDesign
from gyroctl.laws.paper import fuzzy_reach


def test_decay_rate_of_a_single_matrix_is_its_spectral_abscissa():
    # For one matrix the largest Lyapunov decay rate equals -max Re(eig) (closed form).
    a = np.array([[-1.0, 5.0], [0.0, -3.0]])
    res = max_decay_rate(a)
    assert res.feasible
    assert res.value == pytest.approx(1.0, rel=1e-3)  # bisection rel_tol 1e-4, margin 1e-5
    assert decay_rate_lmi(a, 0.9).feasible
    assert decay_rate_lmi(a, 1.1).status == "infeasible"


@pytest.mark.parametrize("seed", range(5))
def test_unstable_matrix_is_never_feasible(seed):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((4, 4))
    a += (0.1 - np.max(np.linalg.eigvals(a).real)) * np.eye(4)  # spectral abscissa +0.1
    assert decay_rate_lmi(a, 0.0).status == "infeasible"
    assert max_decay_rate(a).status == "infeasible"


def test_common_lyapunov_function_known_cases():
    # Two stable matrices that share P = I (both have negative symmetric parts).
    a1 = np.array([[-1.0, 2.0], [-2.0, -1.0]])
    a2 = np.array([[-2.0, 0.5], [-0.5, -1.0]])
    res = max_decay_rate([a1, a2])
    assert res.feasible
    # With P = I the common rate is min over the symmetric parts' eigenvalues: 1.0; the
    # optimum can only be at most the worse single rate (1.0 for both), so it is 1.0.
    assert res.value == pytest.approx(1.0, rel=1e-3)
    # Two stable matrices (eigenvalues -1, -1) with no common quadratic Lyapunov
    # function: their midpoint [[-1, 5], [5, -1]] has eigenvalue -1 + 5 = 4 > 0.
    b1 = np.array([[-1.0, 0.0], [10.0, -1.0]])
    b2 = np.array([[-1.0, 10.0], [0.0, -1.0]])
    mid = 0.5 * (b1 + b2)
    assert np.max(np.linalg.eigvals(b1).real) < 0 and np.max(np.linalg.eigvals(b2).real) < 0
    assert np.max(np.linalg.eigvals(mid).real) > 0  # so no common P can exist
    assert decay_rate_lmi([b1, b2], 0.0).status == "infeasible"


def test_a_certificate_that_fails_verification_is_unverified():
    # A tolerance of 1e6 ||P|| on P's smallest eigenvalue makes any certificate fail:
    # the path that turns a solver's "optimal" into "unverified" is exercised without
    # faking the solver.
    res = decay_rate_lmi(np.array([[-1.0]]), 0.5, tol=1e6)
    assert res.status == "unverified"
    assert res.certificate is not None


@pytest.mark.parametrize("seed", range(6))
def test_hinf_bound_agrees_with_python_control(seed):
    rng = np.random.default_rng(100 + seed)
    n, m, p = 4, 2, 2
    a = rng.standard_normal((n, n))
    a -= (np.max(np.linalg.eigvals(a).real) + 0.2 + rng.uniform()) * np.eye(n)
    b, c = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    d = 0.1 * rng.standard_normal((p, m))
    res = hinf_bound_lmi(a, b, c, d)
    assert res.feasible
    # Independent: python-control's H-infinity norm (slycot ab13dd). Measured agreement
    # 7e-7 relative over these seeds (the bisection's and the verification margins).
    assert res.value == pytest.approx(control.norm(control.ss(a, b, c, d), p="inf"), rel=5e-6)


def test_hinf_bound_of_an_unstable_system_is_infeasible():
    res = hinf_bound_lmi(np.array([[0.5]]), np.array([[1.0]]), np.array([[1.0]]))
    assert res.status == "infeasible" and res.value is None


def test_surface_decay_of_the_paper_gains():
    design = ControllerDesign()
    a = surface_matrix(design)
    # Closed form: roots of 2 s^2 + 110 s + 10, the slow one -0.0910599.
    slow = max(np.roots([2.0, 110.0, 10.0]).real)
    assert max(np.linalg.eigvals(a).real) == pytest.approx(slow, rel=1e-12)
    res = surface_decay_check(design, 0.05)
    assert res.feasible
    assert res.value == pytest.approx(-slow, rel=1e-3)
    unreachable = surface_decay_check(design, 1e4)
    assert unreachable.status == "infeasible"


def test_switching_gain_margin_closed_form():
    design = ControllerDesign(kind="nbpidgsmc")
    res = switching_gain_check(design, (30.0, 30.0), approximation_bound=5.0)
    # Corrected condition rho > 2 (||d|| + eps_b): 2 (30 sqrt 2 + 5) = 94.85 < 100.
    assert res.feasible
    assert res.value == pytest.approx(100.0 - 2 * (30 * np.sqrt(2) + 5.0), rel=1e-6)
    tight = switching_gain_check(design, (40.0, 40.0))
    assert tight.status == "infeasible"  # 2 * 40 sqrt 2 = 113 > 100


def band_closed_form(bound, reach, c=10.0, width=5.0):
    """docs/theory.md Section 10: the band of the symmetric memberships (-c, 0, c)."""
    r, kappa = 2 * bound / reach, c**2 / width**2
    y = (r + np.sqrt(r**2 + 4 * np.exp(-2 * kappa) * (1 - r**2))) \
        / (2 * np.exp(-kappa) * (1 - r))
    return width**2 / (2 * c) * np.log(y)


@pytest.mark.parametrize(("theta0", "centre", "width", "bound"), [
    ((-100.0, 0.0, 100.0), 10.0, 5.0, 30.0),   # the paper's memberships, 3-sigma bound
    ((-100.0, 0.0, 100.0), 10.0, 5.0, 10.0),
    ((-200.0, 0.0, 200.0), 10.0, 5.0, 30.0),   # a larger fuzzy term: a narrower band
    ((-100.0, 0.0, 100.0), 1.0, 0.5, 30.0),    # the adjusted memberships of the report
])
def test_fuzzy_band_equals_its_closed_form(theta0, centre, width, bound):
    design = ControllerDesign(theta0=theta0, fuzzy_centres=(-centre, 0.0, centre),
                              fuzzy_width=width)
    expected = band_closed_form(bound, max(abs(t) for t in theta0), centre, width)
    # Bisection to 1e-12 (1 + b) against a closed form: agreement to rounding, 1e-9.
    assert fuzzy_band(design, bound) == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_fuzzy_band_check_known_feasible_infeasible_and_not_applicable():
    design = ControllerDesign(kind="nbpidgsmfc")
    assert fuzzy_reach(design) == 100.0  # normalised basis: max |theta0|
    # No disturbance and eps_b = 0: the band is 0, feasible at any tolerance.
    quiet = fuzzy_band_check(design, (0.0, 0.0))
    assert quiet.feasible and quiet.value == 0.0
    # The paper's 3-sigma bound 30: b = 5.5076 (closed form) > the tolerance 1.
    loud = fuzzy_band_check(design, (30.0, 30.0))
    assert loud.status == "infeasible"
    assert loud.value == pytest.approx(band_closed_form(30.0, 100.0), rel=1e-9)
    assert fuzzy_band_check(design, (30.0, 30.0), surface_tolerance=6.0).feasible
    # The approximation bound adds to the disturbance: 20 + 10 is the same band as 30.
    assert fuzzy_band_check(design, (20.0, 5.0), approximation_bound=10.0).value \
        == pytest.approx(loud.value, rel=1e-12)
    # 2 (E + eps_b) >= max |theta0|: the term cannot dominate, no band.
    assert fuzzy_band_check(design, (50.0, 0.0)).status == "infeasible"
    assert fuzzy_band_check(design, (50.0, 0.0)).value is None
    # The certificate changes with the gains: a larger theta0 narrows the band.
    wide = fuzzy_band_check(design.replace(theta0=(-300.0, 0.0, 300.0)), (30.0, 30.0))
    assert wide.value == pytest.approx(band_closed_form(30.0, 300.0), rel=1e-9)
    assert wide.value < loud.value
    # A raw basis loses authority far from the centres: no certificate, no verdict.
    raw = fuzzy_band_check(design.replace(fuzzy_normalised=False), (0.0, 0.0))
    assert raw.status == "not_applicable" and "unnormalised" in raw.message
    assert GainReport([quiet, raw], 0.0).feasible
    assert not GainReport([loud, raw], 0.0).feasible


def test_surface_decay_value_is_the_spectral_abscissa_and_the_lmi_agrees():
    design = ControllerDesign(lambda1=60.0, lambda2=4.0)
    # Closed form: the slow root of 2 s^2 + (c1 + lambda1) s + lambda2 = 2 s^2 + 70 s + 4.
    slow = -max(np.roots([2.0, 70.0, 4.0]).real)
    res = surface_decay_check(design, 0.05)
    assert res.value == pytest.approx(slow, rel=1e-12)
    # The bisection of verified LMIs approaches it from below, conservative by the
    # certification margin 1e-5 (lmi.decay_rate_lmi) plus the bracket 1e-7 * slow.
    best = max_decay_rate(surface_matrix(design), rel_tol=1e-7)
    assert 0 <= slow - best.value <= 1e-5 + 2e-7 * slow


def test_hinf_bound_is_verified_strictly_at_small_norms():
    # The BPIDGSMC loop's norm from d to e is 1.8e-4 (gamma^2 ~ 3e-8): an absolute
    # tolerance would accept a bound wrong by 100 %. The certified bound must be at
    # least python-control's norm and within 1 % of it, and a gamma^2 just below the
    # certified one must leave the LMI with a non-negative eigenvalue.
    from gyroctl.analysis import linear_loop
    from gyroctl.analysis.lmi import _brl_matrix, _max_eig
    from gyroctl.laws import ControllerDesign

    sys_ = linear_loop(ControllerDesign(kind="bpidgsmc"), boundary_layer=1.0)
    sys_ = sys_.disturbance_to_error()
    res = hinf_bound_lmi(sys_.A, sys_.B, sys_.C, sys_.D)
    norm = control.norm(sys_, p="inf")
    assert res.feasible
    assert norm * (1 - 1e-6) <= res.value <= norm * 1.01
    low = (0.9 * norm) ** 2  # 10 % below the true norm: no P can certify it
    assert _max_eig(_brl_matrix(sys_.A, sys_.B, sys_.C, sys_.D, res.certificate, low)) >= 0
