"""Controller laws: the surface, the solved algebraic loop, the estimators, the systems.

Every expected value here is computed independently in the test (numpy, the chain rule,
closed forms from docs/theory.md) or taken from the paper's printed numbers; none is
copied from the code's own output.
"""

import itertools
import math
import warnings

import numba
import numpy as np
import pytest

from gyroctl import PAPER_DIMENSIONLESS, ParameterError
from gyroctl.laws import Controller, ControllerDesign, global_offset
from gyroctl.laws.paper import PARAMETERS
from gyroctl.simulation import simulate
from gyroctl.sources import Disturbance, Reference
from gyroctl.systems import bpidgsmc, closed_loop, nbpidgsmc, nbpidgsmfc

# The paper's gains (Sec. IV), used in the hand computations below.
C1, LAMBDA1, LAMBDA2, K_DECAY, RHO = 10.0, 100.0, 10.0, 100.0, 100.0


# -- independent helpers (numpy only) ---------------------------------------------------
def gamma_of(plant, y):
    """Gamma(X) = -M q' - K q of Eq. (8), with M = D + 2 Omega, from the plant matrices."""
    return -(plant.damping_coriolis() @ y[2:4]) - plant.stiffness @ y[0:2]


def surface_of(design, t, xc, y, r, f0):
    """S = 2 e1' + (c1 + lambda1) e1 + lambda2 int(e1) - f0 exp(-k t) (docs/theory.md §2)."""
    e, de = y[0:2] - r[0:2], y[2:4] - r[2:4]
    gain = design.c1 + design.lambda1
    f = np.asarray(f0) * math.exp(-design.k * t)
    return 2 * de + gain * e + design.lambda2 * xc[0:2] - f, f


def with_offset(design, f0):
    """The design's controller with the global offset f0 written into its f0 block."""
    ctrl = design.controller()
    p = ctrl.parameters.copy()
    p[PARAMETERS.slice("f0")] = f0
    return ctrl.replace(parameters=p)


def n_features(design):
    """L: the Gaussian nodes rbf_grid^4, plus 4 linear features if enabled."""
    return design.rbf_grid**4 + (4 if design.rbf_linear else 0)


def evaluate(ctrl, t, xc, y, r):
    """Call a compiled law once; return (dxc, u, out)."""
    dxc = np.empty(ctrl.n_states)
    u = np.empty(2)
    out = np.empty(ctrl.n_outputs)
    ctrl.law(float(t), np.ascontiguousarray(xc, float), np.ascontiguousarray(y, float),
             np.ascontiguousarray(r, float), ctrl.parameters, dxc, u, out)
    return dxc, u, out


def rbf_features(design, z):
    """phi(z): Gaussians on itertools.product(grid, repeat=4), then optional linear z_s."""
    zs = np.asarray(z) / np.asarray(design.rbf_scale)
    grid = np.linspace(-1.0, 1.0, design.rbf_grid)
    centres = np.array(list(itertools.product(grid, repeat=4)))
    phi = np.exp(-np.sum((zs - centres) ** 2, axis=1) / design.rbf_width**2)
    if design.rbf_linear:
        phi = np.concatenate([phi, zs])
    return phi


def fuzzy_basis(design, s):
    """psi(S_i): Gaussians exp(-((S - c) / width)^2) at NM, ZO, PM, optionally normalised."""
    mu = np.exp(-(((s - np.asarray(design.fuzzy_centres)) / design.fuzzy_width) ** 2))
    return mu / mu.sum() if design.fuzzy_normalised else mu


def random_state(rng, design):
    """A random controller state of the design's layout (integrals, weights, theta)."""
    parts = [rng.normal(0, 0.3, 2)]
    if design.has_rbf:
        parts.append(rng.normal(0, 20.0, 2 * n_features(design)))
    if design.has_fuzzy:
        parts.append(rng.normal(0, 50.0, 6))
    return np.concatenate(parts)


VARIANTS = [
    ControllerDesign(kind="bpidgsmc"),
    ControllerDesign(kind="bpidgsmc", boundary_layer=0.3),
    ControllerDesign(kind="nbpidgsmc"),
    ControllerDesign(kind="nbpidgsmc", rbf_input="error", rbf_linear=True, rbf_grid=2),
    ControllerDesign(kind="nbpidgsmfc"),
    ControllerDesign(kind="nbpidgsmfc", fuzzy_normalised=False, rbf_width=0.7),
]
VARIANT_IDS = ["bpidgsmc", "bpidgsmc-phi", "nbpidgsmc", "nbpidgsmc-error-linear",
               "nbpidgsmfc", "nbpidgsmfc-raw"]


# -- 1. the solved algebraic loop gives the closed-form S' ------------------------------
@pytest.mark.parametrize("design", VARIANTS, ids=VARIANT_IDS)
def test_control_makes_surface_derivative_the_closed_form(design):
    rng = np.random.default_rng(20190327)
    # A true plant different from the nominal model, so that Gamma - Gamma_hat != 0
    # even for BPIDGSMC.
    plant = PAPER_DIMENSIONLESS.replace(omega_x_sq=390.0, d_xy=0.004, omega_z=0.3)
    delta = design.delta
    for _ in range(20):
        f0 = rng.normal(0, 5.0, 2)
        ctrl = with_offset(design, f0)
        t = rng.uniform(0, 0.05)
        r = rng.normal(0, [1, 1, 6, 6, 30, 30])
        # Tracking errors of the size met in a run (|S| of order 10; the large-|S| case
        # of the fuzzy basis has its own test below).
        y = r[0:4] + rng.normal(0, [0.1, 0.1, 2, 2])
        d = rng.normal(0, 10.0, 2)
        xc = random_state(rng, design)
        dxc, u, out = evaluate(ctrl, t, xc, y, r)
        s, f = surface_of(design, t, xc, y, r, f0)
        # The surface output is Eq. (17) as rewritten in docs/theory.md §2; rounding only.
        np.testing.assert_allclose(out[0:2], s, rtol=1e-12, atol=1e-12)
        # int(e1)' = e1 exactly.
        np.testing.assert_array_equal(dxc[0:2], y[0:2] - r[0:2])

        # Chain rule on S with the true plant: e1'' = Gamma(X) + u + d - qd''.
        e, de = y[0:2] - r[0:2], y[2:4] - r[2:4]
        gain = design.c1 + design.lambda1
        dde = gamma_of(plant, y) + u + d - r[4:6]
        df = -design.k * f
        terms = [2 * dde, gain * de, design.lambda2 * e, -df]
        ds_chain = sum(terms)

        # Closed form, docs/theory.md §4.
        gamma_hat, u_sw = out[2:4], out[4:6]
        e1e2 = e @ (de + design.c1 * e)
        ds_closed = 2 * (gamma_of(plant, y) - gamma_hat + d) \
            - s * e1e2 / (s @ s + delta**2) - u_sw
        # 1e-9 relative to the largest term summed (rounding of a cancelling sum of
        # terms up to ~1e4).
        scale = max(np.abs(np.array(terms)).sum(), 1.0)
        np.testing.assert_allclose(ds_chain, ds_closed, rtol=0, atol=1e-9 * scale)


# -- 2. u at a point computed by hand ---------------------------------------------------
def test_bpidgsmc_control_at_start_of_the_paper_scenario():
    design = ControllerDesign(kind="bpidgsmc")
    ref = Reference()
    r0 = ref.evaluate(0.0)
    # Paper reference sin(6.17 t), sin(5.11 t): qd(0) = 0, qd'(0) = (6.17, 5.11), qd''(0) = 0.
    np.testing.assert_allclose(r0, [0, 0, 6.17, 5.11, 0, 0], atol=1e-15)
    f0 = global_offset(design, np.zeros(4), r0)
    # docs/theory.md §3: f0 = -2 qd'(0) = (-12.34, -10.22) for the zero initial state.
    np.testing.assert_allclose(f0, [-2 * 6.17, -2 * 5.11], rtol=1e-15)
    ctrl = design.controller(np.zeros(4), ref)
    np.testing.assert_array_equal(ctrl.parameters[PARAMETERS.slice("f0")], f0)
    _, u, out = evaluate(ctrl, 0.0, np.zeros(2), np.zeros(4), r0)
    # At t = 0 and X = 0: Gamma_hat = 0, e1 = 0, e1' = -qd'(0), S = 0 so u_sw = 0 and the
    # singular term vanishes; u = -[(c1 + lambda1) e1' + k f0] / 2 (docs/theory.md §4):
    # -0.5 * (110 * (-6.17) + 100 * (-12.34)) = 956.35, and 792.05 on y.
    expected = [-0.5 * ((C1 + LAMBDA1) * (-6.17) + K_DECAY * (-12.34)),
                -0.5 * ((C1 + LAMBDA1) * (-5.11) + K_DECAY * (-10.22))]
    assert expected == pytest.approx([956.35, 792.05], abs=1e-9)
    # Rounding of a handful of products of size ~1e3.
    np.testing.assert_allclose(u, expected, rtol=1e-13)
    np.testing.assert_array_equal(out[0:2], [0.0, 0.0])  # S(0) = 0 by the global term
    np.testing.assert_array_equal(out[4:6], [0.0, 0.0])  # u_sw = 0 at S = 0


def test_bpidgsmc_control_at_a_general_point_by_hand():
    # u = -Gamma_hat + qd'' - [(c1+l1) e1' + l2 e1 + k f + S e1'e2/(|S|^2+d^2) + u_sw] / 2
    design = ControllerDesign(kind="bpidgsmc")
    f0 = np.array([0.7, -1.1])
    ctrl = with_offset(design, f0)
    t, xc = 0.01, np.array([0.02, -0.01])
    y = np.array([0.3, -0.2, 1.5, 2.0])
    r = np.array([0.25, -0.1, 1.0, 2.5, -3.0, 4.0])
    _, u, _ = evaluate(ctrl, t, xc, y, r)
    e, de = y[0:2] - r[0:2], y[2:4] - r[2:4]
    f = f0 * math.exp(-K_DECAY * t)
    s = 2 * de + (C1 + LAMBDA1) * e + LAMBDA2 * xc - f
    sing = s * (e @ (de + C1 * e)) / (s @ s + 0.1**2)
    usw = RHO * s / np.linalg.norm(s)
    gamma_hat = gamma_of(PAPER_DIMENSIONLESS, y)
    expected = -gamma_hat + r[4:6] - 0.5 * ((C1 + LAMBDA1) * de + LAMBDA2 * e + K_DECAY * f
                                            + sing + usw)
    np.testing.assert_allclose(u, expected, rtol=1e-12)  # rounding only


# -- 3. the RBF estimate and its weight law ---------------------------------------------
@pytest.mark.parametrize("rbf_input", ["state", "error"])
@pytest.mark.parametrize("rbf_linear", [False, True])
@pytest.mark.parametrize("grid", [2, 3])
def test_rbf_estimate_is_w_transpose_phi(rbf_input, rbf_linear, grid):
    design = ControllerDesign(kind="nbpidgsmc", rbf_input=rbf_input, rbf_linear=rbf_linear,
                              rbf_grid=grid, rbf_width=0.8, F=37.0,
                              rbf_scale=(1.5, 1.2, 7.0, 5.0))
    rng = np.random.default_rng(7)
    ctrl = with_offset(design, (0.3, -0.4))
    n_feat = grid**4 + (4 if rbf_linear else 0)
    assert ctrl.n_states == 2 + 2 * n_feat
    for _ in range(5):
        t = rng.uniform(0, 0.1)
        y = rng.normal(0, [1, 1, 6, 6])
        r = rng.normal(0, [1, 1, 6, 6, 30, 30])
        xc = random_state(rng, design)
        dxc, _, out = evaluate(ctrl, t, xc, y, r)
        z = y if rbf_input == "state" else y - r[0:4]
        phi = rbf_features(design, z)
        w = xc[2:].reshape(n_feat, 2)  # xc[2 + 2 j + i] = W[j, i]
        # Sum of up to 85 products of size ~20: rounding well below 1e-11.
        np.testing.assert_allclose(out[2:4], w.T @ phi, rtol=1e-11, atol=1e-11)
        s, _ = surface_of(design, t, xc, y, r, (0.3, -0.4))
        # W_hat' = F phi S^T (Eq. (34)), laid out like W.
        np.testing.assert_allclose(dxc[2:].reshape(n_feat, 2),
                                   design.F * np.outer(phi, s),
                                   rtol=1e-12, atol=1e-12)


def test_rbf_linear_features_represent_gamma_exactly():
    # docs/theory.md §8: with the state input and the linear features, W with the block
    # -([K M] diag(s))^T on the linear features and zeros elsewhere gives Gamma exactly.
    design = ControllerDesign(kind="nbpidgsmc", rbf_linear=True)
    p = PAPER_DIMENSIONLESS
    km = np.hstack([p.stiffness, p.damping_coriolis()])
    w_lin = -(km @ np.diag(design.rbf_scale)).T
    xc = np.zeros(2 + 2 * n_features(design))
    xc[2 + 2 * design.rbf_grid**4:] = w_lin.ravel()
    y = np.array([0.4, -0.9, 3.0, -5.5])
    _, _, out = evaluate(design.controller(), 0.0, xc, y, np.zeros(6))
    np.testing.assert_allclose(out[2:4], gamma_of(p, y), rtol=1e-12)  # rounding only


# -- 4. the fuzzy switching and its adaptive law ----------------------------------------
@pytest.mark.parametrize("normalised", [True, False])
def test_fuzzy_term_is_theta_transpose_psi(normalised):
    design = ControllerDesign(kind="nbpidgsmfc", fuzzy_normalised=normalised,
                              gamma=3.5, fuzzy_width=4.0,
                              fuzzy_centres=(-8.0, 1.0, 12.0))
    ctrl = with_offset(design, (0.0, 0.0))
    rng = np.random.default_rng(11)
    r = np.array([0.1, 0.2, 1.0, -1.0, 0.0, 0.0])
    for s_target in [(-20.0, 0.0), (-3.0, 0.4), (5.0, 12.0), (30.0, -9.0)]:
        xc = random_state(rng, design)
        xc[0:2] = 0.0
        # With e1 = 0, integral 0 and f0 = 0: S = 2 e1', so e1' = S / 2.
        y = np.concatenate([r[0:2], r[2:4] + np.asarray(s_target) / 2])
        dxc, _, out = evaluate(ctrl, 0.0, xc, y, r)
        np.testing.assert_allclose(out[0:2], s_target, rtol=1e-14, atol=1e-14)
        theta = xc[-6:].reshape(2, 3)
        for i in range(2):
            psi = fuzzy_basis(design, s_target[i])
            # Three products: rounding only.
            assert out[4 + i] == pytest.approx(theta[i] @ psi, rel=1e-12, abs=1e-12)
            # theta_i' = gamma psi_i(S_i) S_i, Eq. (46).
            np.testing.assert_allclose(dxc[-6 + 3 * i:dxc.size - 3 + 3 * i],
                                       3.5 * psi * s_target[i], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("s_value", [150.0, -150.0, 400.0, -1000.0])
def test_normalised_fuzzy_term_at_large_surface(s_value):
    # The normalised basis mu_m / sum(mu) is defined for every S: in the log domain
    # psi_m = exp(a_m - max a) / sum(exp(a - max a)), a_m = -((S - c_m) / width)^2, which
    # tends to (0, 0, 1) for S -> +inf and (1, 0, 0) for S -> -inf. So for |S| >= 150
    # h_hat is theta_PM (theta_NM) to far below rounding: psi_ZO / psi_PM at S = 150 is
    # exp(((150-10)^2 - 150^2) / 25) = exp(-116).
    design = ControllerDesign(kind="nbpidgsmfc")
    ctrl = with_offset(design, (0.0, 0.0))
    xc = design.initial_state()
    r = np.zeros(6)
    y = np.array([0.0, 0.0, s_value / 2, 0.0])  # S = (2 e1', 0) with e1 = 0, f0 = 0
    a = -(((s_value - np.array(design.fuzzy_centres)) / design.fuzzy_width) ** 2)
    psi = np.exp(a - a.max()) / np.exp(a - a.max()).sum()
    dxc, _, out = evaluate(ctrl, 0.0, xc, y, r)
    assert out[0] == s_value  # S = 2 (S/2): exact for these values
    theta = np.asarray(design.theta0)
    # Rounding only.
    assert out[4] == pytest.approx(theta @ psi, rel=1e-12)
    np.testing.assert_allclose(dxc[-6:-3], design.gamma * psi * s_value,
                               rtol=1e-12, atol=1e-12)


def test_fuzzy_default_initial_parameters_follow_theta0():
    design = ControllerDesign(kind="nbpidgsmfc", theta0=(-60.0, 1.0, 70.0))
    # docs/theory.md §10: theta_hat_i(0) = theta0 on each axis, after the integrals and
    # the 2 L weights (zero).
    x0 = design.initial_state()
    assert x0.size == 2 + 2 * 81 + 6
    np.testing.assert_array_equal(x0[-6:], [-60.0, 1.0, 70.0, -60.0, 1.0, 70.0])
    np.testing.assert_array_equal(x0[:-6], 0.0)


# -- 5. the switching term ---------------------------------------------------------------
def _switch(design, s_target):
    ctrl = with_offset(design, (0.0, 0.0))
    r = np.array([0.0, 0.0, 2.0, -1.0, 0.0, 0.0])
    # e1 = 0, integral 0, f0 = 0, so S = 2 e1'.
    y = np.concatenate([r[0:2], r[2:4] + np.asarray(s_target, float) / 2])
    _, _, out = evaluate(ctrl, 0.0, np.zeros(2), y, r)
    # S = 2 ((r + S/2) - r): exact up to the rounding of the sum, 1e-15 absolute.
    np.testing.assert_allclose(out[0:2], s_target, rtol=0, atol=1e-15)
    return out[0:2], out[4:6]


@pytest.mark.parametrize("s", [(3.0, -4.0), (1e-6, 2e-6), (-0.02, 0.0), (50.0, 50.0)])
def test_hard_switching_is_rho_times_unit_direction(s):
    design = ControllerDesign(kind="bpidgsmc", rho=73.0)
    s, usw = _switch(design, s)
    # rho S / |S| with the Euclidean norm (docs/theory.md §7): magnitude rho, direction S.
    assert np.linalg.norm(usw) == pytest.approx(73.0, rel=1e-13)
    np.testing.assert_allclose(usw, 73.0 * s / np.linalg.norm(s), rtol=1e-13, atol=1e-13)


def test_switching_is_zero_on_the_surface():
    # docs/theory.md §7: u_sw = 0 at S = 0 (hard switching and boundary layer).
    for phi in (0.0, 0.2):
        _, usw = _switch(ControllerDesign(kind="bpidgsmc", boundary_layer=phi), (0.0, 0.0))
        np.testing.assert_array_equal(usw, [0.0, 0.0])


def test_boundary_layer_is_linear_inside_and_saturated_outside():
    phi = 0.5
    design = ControllerDesign(kind="bpidgsmc", boundary_layer=phi)
    # Inside |S| < phi: rho S / phi (linear in S).
    for target in [(0.1, -0.2), (0.3, 0.3), (-0.49, 0.0)]:
        s, usw = _switch(design, target)
        np.testing.assert_allclose(usw, RHO * s / phi, rtol=1e-13, atol=1e-13)
    # Outside: rho S / |S|, magnitude rho.
    for target in [(0.3, 0.4001), (-3.0, 4.0)]:
        s, usw = _switch(design, target)
        np.testing.assert_allclose(usw, RHO * s / np.linalg.norm(s), rtol=1e-13, atol=1e-13)
    # Continuous across |S| = phi: (0.3, 0.4) has norm 0.5 in both formulas, so
    # u_sw = 100 (0.3, 0.4) / 0.5 = (60, 80) (to the rounding of 0.3, 0.4 and the norm).
    np.testing.assert_allclose(_switch(design, (0.3, 0.4))[1], [60.0, 80.0], rtol=1e-12)


# -- 6. the python-control factories -----------------------------------------------------
CONTROLLER_INPUT_NAMES = ["q[0]", "q[1]", "dq[0]", "dq[1]", "qd[0]", "qd[1]",
                          "dqd[0]", "dqd[1]", "ddqd[0]", "ddqd[1]"]
CONTROLLER_OUTPUT_NAMES = ["u[0]", "u[1]", "s[0]", "s[1]", "gamma_hat[0]",
                           "gamma_hat[1]", "u_sw[0]", "u_sw[1]"]


@pytest.mark.parametrize(("factory", "n_weights", "n_theta"),
                         [(bpidgsmc, 0, 0), (nbpidgsmc, 2 * 81, 0), (nbpidgsmfc, 2 * 81, 6)])
def test_factories_name_their_signals(factory, n_weights, n_theta):
    sys = factory()
    # Module docstring of gyroctl.systems and of gyroctl.laws.controllers.
    assert sys.input_labels == CONTROLLER_INPUT_NAMES
    assert sys.output_labels == CONTROLLER_OUTPUT_NAMES
    expected_states = (["int_e[0]", "int_e[1]"]
                       + [f"w_hat[{i}]" for i in range(n_weights)]
                       + [f"theta_hat[{i}]" for i in range(n_theta)])
    assert sys.state_labels == expected_states
    assert sys.name == factory.__name__


def test_params_override_changes_output_without_rebuilding():
    sys = bpidgsmc()
    x = np.array([0.01, -0.02])
    # A point off the surface: S = 2 e1' - f0 = 2 * (0.5, -0.25) with f0 = 0.
    uin = np.array([0.0, 0.0, 1.5, 0.75, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0])
    base = sys.output(0.0, x, uin)
    half = sys.output(0.0, x, uin, params={"rho": 50.0})
    again = sys.output(0.0, x, uin)
    # u_sw is proportional to rho: halving rho halves it...
    np.testing.assert_allclose(half[6:8], 0.5 * base[6:8], rtol=1e-13)
    # ... and u contains -u_sw / 2, so u moves by +u_sw(rho=100) / 4.
    np.testing.assert_allclose(half[0:2] - base[0:2], 0.25 * base[6:8], rtol=1e-10)
    # The override is not sticky: the defaults come back on the next call.
    np.testing.assert_array_equal(again, base)
    # Same as a system built with that gain.
    np.testing.assert_allclose(half, bpidgsmc(rho=50.0).output(0.0, x, uin),
                               rtol=1e-14)
    # params are the config keys the kind uses, checked like the design's.
    with pytest.raises(ParameterError, match="rho"):
        sys.output(0.0, x, uin, params={"rho": -1.0})


@pytest.mark.parametrize("kind", ["bpidgsmc", "nbpidgsmc", "nbpidgsmfc"])
def test_closed_loop_builds_without_warning(kind):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sys = closed_loop(ControllerDesign(kind=kind))
    assert sys.input_labels == ["d[0]", "d[1]", "omega_z"]
    n_ctrl = ControllerDesign(kind=kind).initial_state().size
    assert sys.nstates == 4 + n_ctrl
    for name in ["q[0]", "dq[1]", "qd[0]", "ddqd[1]", "u[0]", "s[1]", "u_sw[0]"]:
        assert name in sys.output_labels


# -- 7. design validation ----------------------------------------------------------------
@pytest.mark.parametrize(("changes", "field"), [
    ({"kind": "bpidgsmc", "rho": -1.0}, "rho"),
    ({"delta": 0.0}, "delta"),
    ({"delta": -0.1}, "delta"),
    ({"kind": "no-such-kind"}, "kind"),
    ({"rbf_grid": 0}, "rbf_grid"),
    ({"rbf_grid": 2.0}, "rbf_grid"),
    ({"theta0": (-100.0, 100.0)}, "theta0"),
    ({"rbf_scale": (1.0, 1.0, 1.0, 0.0)}, "rbf_scale"),
    ({"kind": "nbpidgsmc", "boundary_layer": float("nan")}, "boundary_layer"),
    ({"rbf_input": "velocity"}, "rbf_input"),
])
def test_design_validation_names_the_field(changes, field):
    with pytest.raises(ParameterError) as info:
        ControllerDesign(**changes)
    assert info.value.field == field
    assert str(info.value).startswith(field)
    assert info.value.exit_code == 2


def test_design_replace_rejects_unknown_field():
    with pytest.raises(ParameterError) as info:
        ControllerDesign().replace(rhoo=3.0)
    assert info.value.field == "rhoo"


# -- 8. a user's own law -----------------------------------------------------------------
@numba.njit
def _pd_law(t, xc, y, r, p, dxc, u, out):
    """PD with model feedforward: u = qd'' - Gamma(X) - kp e - kd e'.

    p = [kp, kd, omega_x_sq, omega_y_sq, omega_xy, d_xx, d_yy, d_xy, omega_z]; state:
    the integrals of e; output: the feedback part.
    """
    kp, kd = p[0], p[1]
    wx2, wy2, wxy, dxx, dyy, dxy, wz = p[2], p[3], p[4], p[5], p[6], p[7], p[8]
    # Gamma(X) = -(D + 2 Omega) q' - K q, written out by hand.
    g0 = -(dxx * y[2] + (dxy - 2.0 * wz) * y[3]) - (wx2 * y[0] + wxy * y[1])
    g1 = -((dxy + 2.0 * wz) * y[2] + dyy * y[3]) - (wxy * y[0] + wy2 * y[1])
    e0, e1 = y[0] - r[0], y[1] - r[1]
    fb0 = -kp * e0 - kd * (y[2] - r[2])
    fb1 = -kp * e1 - kd * (y[3] - r[3])
    u[0] = r[4] - g0 + fb0
    u[1] = r[5] - g1 + fb1
    dxc[0] = e0
    dxc[1] = e1
    out[0] = fb0
    out[1] = fb1


A_PD = 20.0  # double pole of the error dynamics at -A_PD: kp = A^2, kd = 2 A


def _pd_controller():
    return Controller(
        name="pd", law=_pd_law,
        parameters=np.concatenate([[A_PD**2, 2 * A_PD], PAPER_DIMENSIONLESS.as_array()]),
        initial_state=np.zeros(2), state_names=("int_e[0]", "int_e[1]"),
        output_names=("fb[0]", "fb[1]"),
    )


def test_user_law_tracks_with_the_linear_error_dynamics():
    ctrl = _pd_controller()
    none = Disturbance(kind="none")
    fast = simulate(ctrl, disturbance=none, t_final=1.0, transient=0.5)
    pc = simulate(ctrl, disturbance=none, t_final=1.0, transient=0.5,
                  engine="python-control")
    assert not fast.diverged and not pc.diverged
    # Same compiled law, same fixed-step RK4: only the order of floating-point
    # operations can differ.
    np.testing.assert_allclose(fast.states, pc.states, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.y, pc.y, rtol=0, atol=1e-9)
    # Exact model cancellation and d = 0 leave e'' + 2 a e' + a^2 e = 0 with e(0) = 0,
    # e'(0) = -qd'(0) = -(A_i w_i): e(t) = e'(0) t exp(-a t) (closed form), and
    # int e = e'(0) (1 - (1 + a t) exp(-a t)) / a^2.
    t = fast.time
    de0 = -np.array([6.17, 5.11])
    e_exact = de0[:, None] * t * np.exp(-A_PD * t)
    int_exact = de0[:, None] * (1 - (1 + A_PD * t) * np.exp(-A_PD * t)) / A_PD**2
    # RK4 at h a = 0.02: global error O((h a)^4) ~ 1e-7 of the peak 6.17 / (20 e) = 0.11.
    e = np.vstack([fast.signal("e[0]"), fast.signal("e[1]")])
    np.testing.assert_allclose(e, e_exact, rtol=0, atol=1e-6)
    np.testing.assert_allclose(fast.states[4:6], int_exact, rtol=0, atol=1e-6)
    # The law's own output is the feedback -kp e - kd e', here from the logged state.
    de = np.vstack([fast.signal("dq[0]") - fast.signal("dqd[0]"),
                    fast.signal("dq[1]") - fast.signal("dqd[1]")])
    np.testing.assert_allclose(np.vstack([fast.signal("fb[0]"), fast.signal("fb[1]")]),
                               -A_PD**2 * e - 2 * A_PD * de, rtol=0, atol=1e-9)
    # No surface output: the surface metrics do not apply.
    assert fast.metrics["reaching_time"] is None
    assert fast.metrics["dynamics_estimate_rms_error"] is None


def test_user_law_in_closed_loop():
    ctrl = _pd_controller()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sys = closed_loop(ctrl)
    assert sys.nstates == 4 + 2
    assert "fb[0]" in sys.output_labels and "fb[1]" in sys.output_labels
    # At X = 0, t = 0 the loop's accelerations are u + d + Gamma(0) = qd''(0) + kd qd'(0)
    # = 2 a (6.17, 5.11) (qd''(0) = 0), from the law written above.
    x0 = np.zeros(6)
    dx = sys.dynamics(0.0, x0, [0.0, 0.0, PAPER_DIMENSIONLESS.omega_z])
    np.testing.assert_allclose(dx[2:4], 2 * A_PD * np.array([6.17, 5.11]), rtol=1e-13)
    # The integral states' derivative is e(0) = 0.
    np.testing.assert_array_equal(dx[4:6], [0.0, 0.0])
    # User parameters are a python-control parameter: doubling kd doubles the feedback.
    p = ctrl.parameters.copy()
    p[1] *= 2
    dx2 = sys.dynamics(0.0, x0, [0.0, 0.0, PAPER_DIMENSIONLESS.omega_z],
                       params={"parameters": p})
    np.testing.assert_allclose(dx2[2:4], 4 * A_PD * np.array([6.17, 5.11]), rtol=1e-13)
