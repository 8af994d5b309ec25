"""Linearised loops, resonance-aware grids, margins and norms (gyroctl.analysis).

Every expected value is a closed form, an independent computation in the test, or the
compiled control laws themselves (the linear controller is held to their Jacobian).
"""

import json
import math

import control
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from gyroctl import analysis as ln
from gyroctl.errors import ParameterError
from gyroctl.laws import registry
from gyroctl.laws.design import ControllerDesign
from gyroctl.parameters import PAPER_DIMENSIONLESS
from gyroctl.sources import Reference
from gyroctl.spec import PAPER_KINDS as KINDS


def _db(x):
    return 20.0 * math.log10(x)


# -- grids and plant peaks ----------------------------------------------------------------

def test_single_axis_resonance_closed_form():
    # One axis of the paper's plant, G = 1/(s^2 + d s + w^2) with d = 0.01, w^2 = 355.3.
    # Closed form: |G|^2 = 1/((w^2 - x^2)^2 + d^2 x^2) is largest at x^2 = w^2 - d^2/2,
    # where |G| = 1/(d sqrt(w^2 - d^2/4)).
    d, w2 = 0.01, 355.3
    g = control.ss(control.tf([1.0], [1.0, d, w2]))
    omega = ln.frequency_grid(g)
    peaks, freqs = ln.peak_gains(g, omega)
    expected_peak = 1.0 / (d * math.sqrt(w2 - d**2 / 4))
    expected_freq = math.sqrt(w2 - d**2 / 2)
    # The grid bound of the module docstring: at most 0.043 dB below the peak.
    assert 0.0 <= _db(expected_peak) - _db(peaks[0, 0]) < 0.05
    # The grid spacing at the peak is 0.2 damping widths zeta wn = d / 2.
    assert abs(freqs[0, 0] - expected_freq) <= 0.2 * d / 2
    # A plain log grid of 50 points per decade misses the same peak by more than 10 dB
    # (the reason for the refinement; the issue says "tens of dB").
    plain = np.logspace(-2, 4, 301)
    assert _db(expected_peak) - _db(ln.peak_gains(g, plain)[0][0, 0]) > 10.0


def _exact_gain(p, i, j, w):
    """|G_ij(jw)| of Eq. (4) from (K - w^2 I + j w M)^-1, independent of StateSpace."""
    dyn = p.stiffness - w**2 * np.eye(2) + 1j * w * p.damping_coriolis()
    return abs(np.linalg.inv(dyn)[i, j])


def test_plant_peaks_within_0p1_db_of_bounded_maximisation():
    p = PAPER_DIMENSIONLESS
    analysis = ln.analyze_plant(p)
    omega = analysis.omega
    response = np.asarray(analysis.response.complex).reshape(2, 2, omega.size)
    for mode in analysis.modal.modes:
        wn, zeta = mode.natural_frequency, mode.damping_ratio
        lo, hi = wn * (1 - 5 * zeta), wn * (1 + 5 * zeta)
        window = (omega >= lo) & (omega <= hi)
        for i in (0, 1):
            for j in (0, 1):
                # Independent: a bounded scalar maximiser of the exact |G_ij| near the
                # mode (xatol far below the peak width zeta wn ~ 0.004).
                res = minimize_scalar(lambda w, i=i, j=j: -_exact_gain(p, i, j, w),
                                      bounds=(lo, hi), method="bounded",
                                      options={"xatol": 1e-10})
                assert lo + zeta * wn < res.x < hi - zeta * wn  # an interior maximum
                true_db = _db(-res.fun)
                grid_db = _db(np.abs(response[i, j, window]).max())
                # Required: within 0.1 dB; never above the true maximum (1e-9 dB of
                # rounding between two ways of computing the same response).
                assert -1e-9 <= true_db - grid_db < 0.1, (i, j, mode.name)
    # The 2x2 peak_gains_db are the largest of these per pair.
    assert np.allclose(analysis.peak_gains_db, _db_matrix(np.abs(response).max(axis=2)))


def _db_matrix(m):
    return 20 * np.log10(m)


def test_plant_hinf_norm_matches_grid_peak():
    analysis = ln.analyze_plant()
    # control.norm (slycot AB13DD) against the largest singular value on the grid:
    # the grid misses the peak by at most the grid bound (0.05 dB), never exceeds it.
    grid_peak = analysis.singular_values[0].max()
    assert 0.0 <= _db(analysis.hinf_norm) - _db(grid_peak) < 0.05
    # Independent: the largest singular value of (K - w^2 I + j w M)^-1, maximised
    # near the drive mode (where the grid peak is).
    p = PAPER_DIMENSIONLESS
    wn = analysis.modal["drive"].natural_frequency

    def neg_sigma(w):
        dyn = p.stiffness - w**2 * np.eye(2) + 1j * w * p.damping_coriolis()
        return -np.linalg.svd(np.linalg.inv(dyn), compute_uv=False)[0]

    res = minimize_scalar(neg_sigma, bounds=(wn * 0.999, wn * 1.001), method="bounded",
                          options={"xatol": 1e-10})
    assert analysis.hinf_norm == pytest.approx(-res.fun, rel=1e-6)


def test_uncoupled_plant_has_no_coupling():
    # omega_xy = d_xy = omega_z = 0: two independent axes, G diagonal, so the RGA is
    # the identity (rga_11 = 1) and there is no cross-axis response (None, not -inf).
    p = PAPER_DIMENSIONLESS.replace(omega_xy=0.0, d_xy=0.0, omega_z=0.0)
    coupling = ln.analyze_plant(p).coupling
    assert coupling["x_to_y_db"] is None and coupling["y_to_x_db"] is None
    assert coupling["rga_11"] == pytest.approx([1.0, 1.0], abs=1e-12)


def test_pole_migration_at_zero_rate_and_symmetry():
    p = PAPER_DIMENSIONLESS
    mig = ln.pole_migration(p, [-0.3, 0.0, 0.3])
    # At omega_z = 0 the natural frequencies are sqrt(eig(K)) to O(zeta^2) ~ 1e-7
    # (the damping shifts |lambda| only at second order): numpy eigvalsh of K.
    wn = np.sqrt(np.linalg.eigvalsh(p.stiffness))
    got = sorted([mig["drive"]["natural_frequency"][1], mig["sense"]["natural_frequency"][1]])
    assert got == pytest.approx(wn, rel=1e-6)
    # Reversing the rate reverses the Coriolis term, det(s^2 I + M s + K) is unchanged
    # (M^T = D - 2 Omega): same poles at +0.3 and -0.3.
    assert np.allclose(mig["poles"][0], mig["poles"][2], rtol=1e-10)


def test_grid_settings_are_validated():
    with pytest.raises(ParameterError, match="omega_max"):
        ln.GridSettings(omega_min=10.0, omega_max=1.0)
    with pytest.raises(ParameterError, match="resonance_points"):
        ln.GridSettings(resonance_points=1)


# -- margins against closed forms ---------------------------------------------------------

def test_siso_margins_of_a_loop_with_analytic_margins():
    # L = 2 / (s (s + 1) (s + 2)). Phase -180 deg where atan(w) + atan(w/2) = 90 deg,
    # i.e. w^2 = 2; there |L| = 2 / (sqrt2 sqrt3 sqrt6) = 1/3: gain margin 3 (9.54 dB).
    # Gain crossover: w^2 (w^2 + 1)(w^2 + 4) = 4, a cubic in x = w^2 (numpy roots);
    # phase margin = 90 - atan(w) - atan(w/2) degrees.
    loop = control.ss(control.tf([2.0], [1.0, 3.0, 2.0, 0.0]))
    omega = ln.frequency_grid(loop, omega_min=1e-3, omega_max=1e3)
    m = ln.siso_margins(loop, omega)
    x = max(r.real for r in np.roots([1.0, 5.0, 4.0, -4.0]) if abs(r.imag) < 1e-12)
    wc = math.sqrt(x)
    pm = 90.0 - math.degrees(math.atan(wc) + math.atan(wc / 2))
    # The FRD spline interpolation between grid points costs ~1e-7 relative.
    assert m["gain_margin_db"] == pytest.approx(_db(3.0), rel=1e-5)
    assert m["phase_crossover_frequency"] == pytest.approx([math.sqrt(2.0)], rel=1e-5)
    assert m["phase_margin_deg"] == pytest.approx(pm, rel=1e-5)
    assert m["gain_crossover_frequency"] == pytest.approx([wc], rel=1e-5)


def test_every_gain_crossing_is_listed():
    # L = 3/s (s^2 + 0.03 s + 2.25)/(s^2 + 0.3 s + 2.25): |L| ~ 3/w, with a notch of
    # depth 0.1 at w = 1.5 where 3/w = 2, so |L| crosses 1 down before the notch, up
    # after it and down again near w = 3. The crossings, found here by brentq on
    # |L(jw)| - 1 evaluated with numpy, are all reported.
    from scipy.optimize import brentq

    num = np.polymul([3.0], [1.0, 0.03, 2.25])
    den = np.polymul([1.0, 0.0], [1.0, 0.3, 2.25])

    def gain(w):
        return abs(np.polyval(num, 1j * w) / np.polyval(den, 1j * w)) - 1.0

    dense = np.logspace(-1, 2, 200001)
    g = np.array([gain(w) for w in dense[::100]])
    ws = dense[::100]
    roots = [brentq(gain, ws[i], ws[i + 1], xtol=1e-14)
             for i in np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:]))]
    assert len(roots) == 3
    loop = control.ss(control.tf(num, den))
    m = ln.siso_margins(loop, ln.frequency_grid(loop, omega_min=1e-2, omega_max=1e3))
    # FRD interpolation between grid points: ~1e-7 relative (as above).
    assert m["gain_crossover_frequency"] == pytest.approx(roots, rel=1e-5)


def test_margins_at_the_top_of_the_grid_are_their_limits():
    # L = 0.5 / (s + 1): |1 + L(jw)| = |jw + 1.5| / |jw + 1| falls towards 1 as w -> inf
    # and never reaches it: its infimum over all frequencies is the limit, exactly 1,
    # not the value at the top of a grid (1 + 6e-9 at w = 1e4).
    loop = control.ss(control.tf([0.5], [1.0, 1.0]))
    m = ln.siso_margins(loop, ln.frequency_grid(loop, omega_min=1e-2, omega_max=1e4))
    assert m["stability_margin"] == 1.0
    # sigma_max(S) of the paper's strictly proper loops tends to 1: their peak over all
    # frequencies is at least that limit.
    a = ln.analyze_loop(ln.linear_loop(ControllerDesign(kind="nbpidgsmfc")))
    assert a.sensitivity_limit == 1.0
    assert a.as_dict()["sensitivity_peak"] >= 1.0


def _disk_alpha(k):
    # L = k / (s (s + 1)): (S - T)/2 = (s^2 + s - k) / (2 (s^2 + s + k)). With x = w^2,
    # |.|^2 = (1 + 4 k x / ((k - x)^2 + x)) / 4, largest at x = k: ||.||_inf =
    # sqrt(1 + 4k) / 2, so the balanced disk margin is alpha = 2 / sqrt(1 + 4k).
    return 2.0 / math.sqrt(1.0 + 4.0 * k)


def test_disk_margin_of_a_loop_with_analytic_margin():
    k = 1.0
    loop = control.ss(control.tf([k], [1.0, 1.0, 0.0]))
    dm = ln.disk_margin(loop, ln.frequency_grid(loop))
    alpha = _disk_alpha(k)
    # Refinement around the grid minimum: within 1e-5 (docstring bound 1e-4).
    assert dm.alpha == pytest.approx(alpha, rel=1e-5)
    # The margin is attained at x = w^2 = k (closed form above); the refinement puts the
    # grid's minimum there to rounding (measured: exact).
    assert dm.frequency == pytest.approx(math.sqrt(k), rel=1e-6)
    # Balanced disk: gain interval [(1 - a/2)/(1 + a/2), (1 + a/2)/(1 - a/2)], phase
    # margin 2 atan(a/2) (Seiler, Packard and Gahinet 2020, Sec. 3).
    assert dm.gain_margin_db == pytest.approx(_db((1 + alpha / 2) / (1 - alpha / 2)), rel=1e-4)
    assert dm.phase_margin_deg == pytest.approx(math.degrees(2 * math.atan(alpha / 2)),
                                                rel=1e-4)
    # python-control's own worst-case figures on the refined grid agree with ours.
    ref = control.disk_margins(loop, dm.omega)
    assert ref[0] == pytest.approx(dm.alpha, rel=1e-12)
    assert ref[2] == pytest.approx(dm.phase_margin_deg, rel=1e-9)


def test_mimo_disk_margin_of_decoupled_loops_is_the_smaller():
    # diag(L1, L2): the structured singular value of a diagonal matrix with diagonal
    # uncertainty is its largest entry, so alpha = min(alpha_1, alpha_2), closed form.
    l1 = control.tf([1.0], [1.0, 1.0, 0.0])
    l2 = control.tf([4.0], [1.0, 1.0, 0.0])
    loop = control.ss(control.append(control.ss(l1), control.ss(l2)))
    dm = ln.disk_margin(loop, ln.frequency_grid(loop))
    assert dm.alpha == pytest.approx(min(_disk_alpha(1.0), _disk_alpha(4.0)), rel=1e-4)


# -- the linear controller against the compiled laws ---------------------------------------

DESIGNS = [
    {},  # the paper's gains
    {"c1": 5.0, "lambda1": 40.0, "lambda2": 3.0,
     "rho": 50.0, "fuzzy_centres": (-2.0, 0.5, 3.0), "fuzzy_width": 1.5,
     "theta0": (-80.0, 10.0, 120.0),
     "model": PAPER_DIMENSIONLESS.replace(omega_z=0.3, d_xy=0.004)},
    {"fuzzy_normalised": False, "delta": 0.5},
]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("changes", DESIGNS)
@pytest.mark.parametrize("phi", [1.0, 0.25])
def test_linear_controller_is_the_jacobian_of_the_law(kind, changes, phi):
    # The changes that apply to this kind (a key a kind does not use is an error).
    base = ControllerDesign(kind=kind)
    applicable = {k: v for k, v in {"boundary_layer": phi, **changes}.items()
                  if k == "model" or base.uses(k)}
    design = ControllerDesign(kind=kind, **applicable)
    law = registry.get(kind).law
    # Zero initial state and zero reference: the offset f0 = 0, so the global term f = 0.
    p = design.pack(np.zeros(4), Reference(amplitude=(0.0, 0.0)))
    x0 = design.initial_state()  # int_e = 0, W_hat = 0, theta_hat = theta0
    r = np.zeros(6)  # zero reference qd = qd' = qd'' = 0

    def u_of(z):
        xc = x0.copy()
        xc[0:2] = z[0:2]
        y = np.ascontiguousarray(z[2:6])
        dxc, u, out = np.zeros_like(xc), np.zeros(2), np.zeros(6)
        law(0.0, xc, y, r, p, dxc, u, out)
        return u

    # Central differences at h = 1e-6: |S| <= ~1e-4 stays inside the boundary layer,
    # the singular term (cubic) contributes O(h^2), rounding ~1e-16 |u| / h.
    h = 1e-6
    jac = np.column_stack([(u_of(h * e) - u_of(-h * e)) / (2 * h) for e in np.eye(6)])
    k = ln.linear_controller(design)
    expected = np.hstack([k.C, k.D])  # u = C int_e + D [q, dq]
    assert np.allclose(jac, expected, rtol=1e-6, atol=1e-6 * np.abs(expected).max())
    # The law's output at a small state is the constant of the frozen fuzzy term,
    # theta0' psi(0) (0 unless theta0 is asymmetric), plus the linear increment. At
    # |z| ~ 1e-8 (|S| ~ 1e-6) the quadratic term of the fuzzy basis is ~1e-6 of it.
    z = 1e-8 * np.array([0.3, -0.7, 1.0, 0.4, -0.2, 0.9])
    increment = u_of(z) - u_of(np.zeros(6))
    assert np.allclose(increment, expected @ z, rtol=1e-4, atol=0)


def test_fuzzy_slope_closed_form():
    # Paper's memberships: mu_c(S) = exp(-((S - c)/5)^2), c = -10, 0, 10, normalised.
    # At S = 0: mu = (e^-4, 1, e^-4), d mu/dS = (-0.8 e^-4, 0, 0.8 e^-4), sum' = 0, so
    # d(psi_PM - psi_NM)/dS = 1.6 e^-4 / (1 + 2 e^-4) and the slope with theta0 =
    # (-100, 0, 100) is 100 times that: 2.83 (docs, Theory, Section 10).
    e4 = math.exp(-4.0)
    expected = 100.0 * 1.6 * e4 / (1.0 + 2.0 * e4)
    assert ln.switching_slope(ControllerDesign(kind="nbpidgsmfc")) == pytest.approx(
        expected, rel=1e-12)
    assert round(expected, 2) == 2.83


def test_hard_switching_has_no_linearisation():
    with pytest.raises(ParameterError, match="boundary_layer"):
        ln.linear_controller(ControllerDesign(kind="bpidgsmc"))  # phi = 0 by default


# -- loops -------------------------------------------------------------------------------

def test_closed_loop_matches_interconnect():
    # The hand-built closed loop against python-control's interconnect of the same
    # plant and controller (signals joined by name).
    loop = ln.linear_loop(ControllerDesign(kind="nbpidgsmc"), boundary_layer=1.0)
    ref = control.interconnect([loop.plant_system, loop.controller],
                               inplist=["d[0]", "d[1]"],
                               outlist=["q[0]", "q[1]", "u[0]", "u[1]"])
    w = np.array([0.05, 1.0, 18.2, 300.0])
    mine = np.asarray(control.frequency_response(loop.closed_loop, w).complex)
    theirs = np.asarray(control.frequency_response(ref, w).complex)
    assert np.allclose(mine, theirs, rtol=1e-10, atol=0)


def test_bpidgsmc_nominal_poles_are_the_surface_and_reduced_dynamics():
    # With the exact model, S' = -u_sw = -(rho/phi) S (Theory, Section 4) and on S = 0
    # the error obeys 2 s^2 + (c1 + lambda1) s + lambda2 = 0 (Section 3): each axis has
    # the poles -rho/phi, -54.91, -0.0911 for the paper's gains.
    design = ControllerDesign(kind="bpidgsmc")
    loop = ln.linear_loop(design, boundary_layer=2.0)
    expected = np.concatenate([[-50.0, -50.0], np.roots([2.0, 110.0, 10.0]),
                               np.roots([2.0, 110.0, 10.0])])
    assert np.allclose(np.sort(loop.poles.real), np.sort(expected.real), rtol=1e-9)
    assert np.allclose(loop.poles.imag, 0.0, atol=1e-6)


def test_channel_loops_close_to_the_same_poles():
    # Closing the SISO loop of one channel (other loop closed inside it) with unity
    # negative feedback must give back the MIMO closed loop's poles.
    loop = ln.linear_loop(ControllerDesign(kind="nbpidgsmfc"))
    for i in (0, 1):
        closed = control.feedback(loop.channel_loop(i), 1.0)
        assert np.allclose(np.sort_complex(closed.poles()), np.sort_complex(loop.poles),
                           rtol=1e-6)


def test_loop_hinf_matches_grid_peak_and_disk_margin_is_reported():
    loop = ln.linear_loop(ControllerDesign(kind="bpidgsmc"), boundary_layer=1.0)
    a = ln.analyze_loop(loop)
    assert a.stable
    sys = loop.disturbance_to_error()
    h = np.asarray(control.frequency_response(sys, a.omega).complex).reshape(2, 2, -1)
    grid_peak = np.linalg.svd(np.moveaxis(h, 2, 0), compute_uv=False)[:, 0].max()
    # control.norm against the grid: within 0.05 dB, never below it.
    assert 0.0 <= _db(a.hinf_d_to_e) - _db(grid_peak) < 0.05
    # Closed form for this loop: per axis e/d = s / (s^3 + 155 s^2 + 5505 s + 500)
    # (model cancelled, kappa = 100); |e/d| at w is w / |den(jw)|, maximised over w.
    res = minimize_scalar(
        lambda w: -w / abs(np.polyval([1.0, 155.0, 5505.0, 500.0], 1j * w)),
        bounds=(0.1, 10.0), method="bounded", options={"xatol": 1e-10})
    assert a.hinf_d_to_e == pytest.approx(-res.fun, rel=1e-6)
    d = a.as_dict()
    assert 0 < d["disk_margin"] < 2
    # Balanced disk: phase margin 2 atan(alpha / 2) (Seiler, Packard, Gahinet 2020).
    assert d["disk_phase_margin_deg"] == pytest.approx(
        math.degrees(2 * math.atan(d["disk_margin"] / 2)), rel=1e-12)


def _walk(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _walk(v)
    elif isinstance(obj, list | tuple):
        for v in obj:
            yield from _walk(v)
    else:
        yield obj


@pytest.mark.parametrize("kind", KINDS)
def test_unstable_configuration_reports_nulls(kind):
    # lambda1 = -300: c1 + lambda1 = -290 < 0, so 2 s^2 - 290 s + 10 has roots in the
    # right half plane (Theory, Section 3): every loop is unstable.
    design = ControllerDesign(kind=kind, lambda1=-300.0)
    a = ln.analyze_loop(ln.linear_loop(design, boundary_layer=1.0))
    d = a.as_dict()
    assert d["stable"] is False
    for key in ("disk_margin", "disk_gain_margin_db", "disk_phase_margin_deg",
                "sensitivity_peak", "complementary_sensitivity_peak", "bandwidth",
                "hinf_d_to_e"):
        assert d[key] is None, key
    assert d["gain_margin_db"] == [None, None] and d["phase_margin_deg"] == [None, None]
    assert max(z[0] for z in d["poles"]) > 0
    assert not any(isinstance(v, float) and not math.isfinite(v) for v in _walk(d))
    json.dumps(d, allow_nan=False)
