"""Closed-loop simulation: the reduced dynamics, the Lyapunov bound, the two engines,
python-control's own solver, seeds, boundedness, divergence, settings and metrics.

Expected values are closed forms (docs/theory.md), the paper's printed numbers,
independent computations written here (numpy, scipy) or another solver
(control.input_output_response); none is copied from gyroctl's own output.
"""

import math
import warnings

import control
import numba
import numpy as np
import pytest

from gyroctl import PAPER_DIMENSIONLESS, ParameterError
from gyroctl.errors import ExitCode
from gyroctl.laws import Controller, ControllerDesign, global_offset
from gyroctl.laws.paper import PARAMETERS
from gyroctl.metrics import compute_metrics
from gyroctl.simulation import (
    ClosedLoopResponse,
    SimulationDiverged,
    SimulationSettings,
    simulate,
)
from gyroctl.sources import Disturbance, Reference, seed_sequence
from gyroctl.systems import closed_loop, initial_state

# Most runs here are short: they check trajectories, not the steady-state metrics, so
# the warning that t_final <= transient leaves those null is expected (its own test is
# test_short_horizon_warns_and_nulls_the_steady_state_metrics).
pytestmark = pytest.mark.filterwarnings("ignore:t_final = .* <= transient:UserWarning")

NONE = Disturbance(kind="none")
# The paper's gains (Sec. IV).
C1, LAMBDA1, LAMBDA2, K_DECAY, RHO = 10.0, 100.0, 10.0, 100.0, 100.0
DELTA = 0.1  # the default delta
H = 1e-3  # the default step


def pair(resp, name):
    """The two axes of a signal, shape (2, n)."""
    return np.vstack([resp.signal(f"{name}[0]"), resp.signal(f"{name}[1]")])


def gamma_of(plant, q, dq):
    """Gamma(X) = -M q' - K q (Eq. (8)) for arrays of shape (2, n)."""
    return -(plant.damping_coriolis() @ dq) - plant.stiffness @ q


def reduced_error(t, f0, c1=C1, lambda1=LAMBDA1, lambda2=LAMBDA2, k=K_DECAY):
    """e1(t) of 2 w'' + (c1 + lambda1) w' + lambda2 w = f0 exp(-k t), w(0) = w'(0) = 0,
    e1 = w' (docs/theory.md §3), by partial fractions of E1(s) = s f0 /
    ((s + k)(2 s^2 + (c1 + lambda1) s + lambda2)): the sum of the residues p E(p) e^{pt}."""
    poles = [*np.roots([2.0, c1 + lambda1, lambda2]), -k]
    out = np.zeros_like(t)
    for i, p in enumerate(poles):
        others = np.prod([p - q for j, q in enumerate(poles) if j != i])
        out = out + (p / (2.0 * others)) * np.exp(p * t)
    return np.outer(f0, out.real)


# -- 1. BPIDGSMC without disturbance: on the surface, reduced dynamics -----------------
def test_reduced_dynamics_closed_form_matches_the_printed_numbers():
    # docs/theory.md §3: roots -54.91 and -0.0911; e1x = 0.1370 e^{-100t} - 0.1371 e^{-54.91t}
    # + 1.03e-4 e^{-0.0911t}, minimum -0.0297 at t = 0.013 (printed to 3-4 digits).
    roots = np.sort(np.roots([2.0, 110.0, 10.0]))
    # Half a unit of the last printed digit.
    assert roots[0] == pytest.approx(-54.91, abs=5e-3)
    assert roots[1] == pytest.approx(-0.0911, abs=5e-5)
    t = np.linspace(0, 0.05, 50001)
    e = reduced_error(t, [-12.34, -10.22])
    i = np.argmin(e[0])
    assert e[0, i] == pytest.approx(-0.0297, abs=5e-5)  # printed to 4 decimals
    assert t[i] == pytest.approx(0.013, abs=5e-4)  # printed to 3 decimals
    # y axis scaled by 10.22 / 12.34 (linearity in f0).
    np.testing.assert_allclose(e[1], e[0] * 10.22 / 12.34, rtol=1e-12, atol=1e-18)
    printed = 0.1370 * np.exp(-100 * t) - 0.1371 * np.exp(-54.91 * t) \
        + 1.03e-4 * np.exp(-0.0911 * t)
    # Four printed digits on coefficients of size 0.137: 1e-4 absolute.
    np.testing.assert_allclose(e[0], printed, rtol=0, atol=1e-4)


def test_bpidgsmc_without_disturbance_slides_from_t0_and_follows_reduced_dynamics():
    resp = simulate("bpidgsmc", disturbance=NONE, t_final=5.0, step=H)
    assert not resp.diverged
    s = pair(resp, "s")
    # S(0) = 0 by the global term (docs/theory.md §3); afterwards hard switching keeps S
    # within one step's worth of switching, rho h = 0.1 (observed ~ rho h / 6).
    assert np.linalg.norm(s[:, 0]) <= 1e-12
    assert np.max(np.linalg.norm(s, axis=0)) <= RHO * H
    # f0 = -2 qd'(0) for the zero initial state and the paper's reference.
    expected = reduced_error(resp.time, [-2 * 6.17, -2 * 5.11])
    peak = np.max(np.abs(expected), axis=1)
    assert peak[0] == pytest.approx(0.0297, abs=5e-5)  # docs/theory.md §3
    e = pair(resp, "e")
    # The residual chattering of S (<= rho h) filtered by s / (2 s^2 + 110 s + 10),
    # whose gain is at most 1/110: measured 2.5e-4 of each axis's peak. 1e-3 of the
    # peak, below the slow tail of the curve itself (3.2e-3 of the peak after t = 1),
    # so that a wrong tail cannot pass.
    for axis in range(2):
        np.testing.assert_allclose(e[axis], expected[axis], rtol=0, atol=1e-3 * peak[axis])


def test_boundary_layer_follows_reduced_dynamics_closely():
    # docs/theory.md §3: with phi = 0.1 the BPIDGSMC reproduces the curve. Inside the
    # layer u_sw = rho S / phi is a fast stable pole (rate 1000), so S stays near zero:
    # measured 2.9e-5 of the peak over [0, 5]; 1e-4, far below the tail (3.2e-3).
    design = ControllerDesign(kind="bpidgsmc", boundary_layer=0.1)
    resp = simulate(design, disturbance=NONE, t_final=5.0, step=H)
    expected = reduced_error(resp.time, [-2 * 6.17, -2 * 5.11])
    peak = np.max(np.abs(expected), axis=1)
    e = pair(resp, "e")
    for axis in range(2):
        np.testing.assert_allclose(e[axis], expected[axis], rtol=0, atol=1e-4 * peak[axis])


@pytest.mark.parametrize("kind", ["bpidgsmc", "nbpidgsmfc"])
def test_global_offset_puts_a_nonzero_initial_state_on_the_surface(kind):
    x0 = (0.5, -0.3, 1.0, 2.0)
    resp = simulate(kind, x0=x0, disturbance=NONE, t_final=0.01)
    # f0 = 2 e1'(0) + (c1 + lambda1) e1(0) (docs/theory.md §3), written out by hand:
    # e1(0) = x0[0:2] - qd(0) = (0.5, -0.3), e1'(0) = x0[2:4] - qd'(0) = (1 - 6.17, 2 - 5.11).
    f0 = 2 * np.array([1 - 6.17, 2 - 5.11]) + (C1 + LAMBDA1) * np.array([0.5, -0.3])
    np.testing.assert_allclose(
        global_offset(ControllerDesign(kind=kind), x0, Reference().evaluate(0.0)), f0,
        rtol=1e-14)
    np.testing.assert_allclose(resp.states[:4, 0], x0, rtol=0, atol=0)
    # S(0) = 0: the surface of the initial state minus f0, rounding of terms ~ 50.
    np.testing.assert_allclose(pair(resp, "s")[:, 0], 0.0, rtol=0, atol=1e-12)


# -- 2. the corrected inequality (22) ----------------------------------------------------
@pytest.mark.parametrize("on_surface", [True, False], ids=["global-offset", "off-surface"])
@pytest.mark.parametrize("disturbance", [
    Disturbance(kind="constant", value=(10.0, -5.0)),
    Disturbance(kind="sinusoid", amplitude=(12.0, 8.0), frequency=(3.0, 7.0),
                phase=(0.0, 1.0)),
], ids=["constant", "sinusoid"])
def test_lyapunov_inequality_22_corrected(on_surface, disturbance):
    design = ControllerDesign(kind="bpidgsmc")
    ref = Reference()
    # With the global offset S(0) = 0; with f0 = 0 the run starts off the surface,
    # S(0) = 2 e1'(0) = -2 qd'(0), |S(0)| = 16, and the reaching phase is visible.
    f0 = np.array(global_offset(design, np.zeros(4), ref.evaluate(0.0))) if on_surface \
        else np.zeros(2)
    ctrl = design.controller(np.zeros(4), ref)
    p = ctrl.parameters.copy()
    p[PARAMETERS.slice("f0")] = f0
    ctrl = ctrl.replace(parameters=p)
    resp = simulate(ctrl, disturbance=disturbance, t_final=2.0, step=H)
    assert not resp.diverged
    t = resp.time
    q, dq, qd, dqd = pair(resp, "q"), pair(resp, "dq"), pair(resp, "qd"), pair(resp, "dqd")
    ddqd, u, d = pair(resp, "ddqd"), pair(resp, "u"), pair(resp, "d")
    int_e = resp.states[resp.state_labels.index("int_e[0]"):][:2]
    e1, de1 = q - qd, dq - dqd
    e2 = de1 + C1 * e1
    f = f0[:, None] * np.exp(-K_DECAY * t)
    # The surface from its definition (docs/theory.md §2) agrees with the logged one.
    s = 2 * de1 + (C1 + LAMBDA1) * e1 + LAMBDA2 * int_e - f
    np.testing.assert_allclose(s, pair(resp, "s"), rtol=0, atol=1e-10)  # rounding
    # S' from the true dynamics: e1'' = Gamma(X) + u + d - qd'' (plant = nominal model).
    dde1 = gamma_of(PAPER_DIMENSIONLESS, q, dq) + u + d - ddqd
    ds = 2 * dde1 + (C1 + LAMBDA1) * de1 + LAMBDA2 * e1 + K_DECAY * f
    dv2 = np.sum(e1 * de1, axis=0) + np.sum(s * ds, axis=0)
    norm_s = np.linalg.norm(s, axis=0)
    e1e2 = np.sum(e1 * e2, axis=0)
    bound = (-C1 * np.sum(e1 * e1, axis=0)
             - norm_s * (RHO - 2 * np.linalg.norm(d, axis=0))
             + np.abs(e1e2) * DELTA**2 / (norm_s**2 + DELTA**2))
    # docs/theory.md §5: bound - V2' = 2(|S||d| - S.d) + (|e1e2| - e1e2) delta^2/(...) >= 0
    # at every point (it needs only Cauchy-Schwarz, for any S, including S = 0). The
    # slack covers rounding of S' (terms ~1e3, relative 1e-12) times |S|.
    slack = 1e-9 * (1 + norm_s)
    assert np.all(dv2 <= bound + slack)
    # Where |S| > 10 delta the bound is negative (rho - 2|d| >= 100 - 2 * 14.5 here),
    # so V2 decreases.
    far = norm_s > 10 * DELTA
    assert np.all(dv2[far] < 0)
    v2 = 0.5 * np.sum(e1 * e1, axis=0) + 0.5 * norm_s**2
    if on_surface:
        # V2(0) = 0 (e1(0) = 0, S(0) = 0), so V2 rises at first.
        assert v2[0] <= 1e-24
        assert v2[5] > v2[0]
        assert not np.any(far)  # sliding from t = 0: |S| <= rho h throughout
    else:
        # Reaching: |S| falls at rate >= rho - 2|d| - |R| >= 50 from 16, within
        # 16 / 50 = 0.32 time units; the check above covered that phase.
        assert np.count_nonzero(far) >= 100
        assert norm_s[0] == pytest.approx(2 * math.hypot(6.17, 5.11), rel=1e-12)
        assert np.all(norm_s[t > 0.4] <= RHO * H)


# -- 3. the two engines ------------------------------------------------------------------
@pytest.mark.parametrize("method", ["rk4", "euler"])
@pytest.mark.parametrize("kind", ["bpidgsmc", "nbpidgsmc", "nbpidgsmfc"])
def test_fast_engine_agrees_with_python_control_path(kind, method):
    kwargs = dict(t_final=0.5, step=H, method=method)
    fast = simulate(kind, engine="fast", **kwargs)
    slow = simulate(kind, engine="python-control", **kwargs)
    assert not fast.diverged and not slow.diverged
    assert fast.output_labels == slow.output_labels
    assert fast.states.shape == slow.states.shape
    # Same laws, same fixed-step scheme and held gaussian disturbance: they differ only
    # in the order of floating-point operations.
    np.testing.assert_allclose(fast.states[:4], slow.states[:4], rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.states, slow.states, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(fast.y, slow.y, rtol=1e-9, atol=1e-9)


# -- 4. python-control's variable-step solver on the closed loop ------------------------
@pytest.mark.parametrize("design", [
    ControllerDesign(kind="bpidgsmc", boundary_layer=0.5),
    ControllerDesign(kind="nbpidgsmfc"),
], ids=["bpidgsmc-phi0.5", "nbpidgsmfc"])
def test_input_output_response_agrees_with_simulate(design):
    x0 = np.zeros(4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sys = closed_loop(design, x0=x0)
    t = np.linspace(0.0, 1.0, 1001)
    u = np.vstack([np.zeros((2, t.size)), np.full(t.size, PAPER_DIMENSIONLESS.omega_z)])
    x_init = initial_state(sys)
    # The controller's part is its own initial state (theta_hat(0) = theta0), not zero.
    np.testing.assert_array_equal(x_init, np.concatenate([x0, design.initial_state()]))
    ref = control.input_output_response(
        sys, t, u, x_init,
        solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-10, max_step=1e-2),
    )
    assert ref.success
    sim = simulate(design, disturbance=NONE, t_final=1.0, step=H, x0=x0)
    q_ref = np.vstack([ref.outputs[ref.output_labels.index(n)] for n in ("q[0]", "q[1]")])
    # RK4's global error at h = 1e-3: (h lambda)^4 / 120 with the fastest rate, rho/phi
    # = 200 (or k = 100), times the transient size |e1| ~ 0.03, is ~4e-7; solve_ivp adds
    # ~1e-8. 2e-6 is five times that estimate.
    np.testing.assert_allclose(pair(sim, "q"), q_ref, rtol=0, atol=2e-6)


# -- 5. seeds ----------------------------------------------------------------------------
def test_seeds_reproduce_and_differ():
    a = simulate("bpidgsmc", disturbance=Disturbance(seed=3), t_final=0.2)
    b = simulate("bpidgsmc", disturbance=Disturbance(seed=3), t_final=0.2)
    c = simulate("bpidgsmc", disturbance=Disturbance(seed=4), t_final=0.2)
    np.testing.assert_array_equal(a.y, b.y)
    np.testing.assert_array_equal(a.states, b.states)
    assert not np.array_equal(pair(a, "d"), pair(c, "d"))
    assert not np.array_equal(a.states[:4], c.states[:4])


@pytest.mark.parametrize(("seed", "run", "n_runs"), [(0, 0, 1), (7, 2, 5), (123, 9, 10)])
def test_seed_sequence_is_the_spawned_child(seed, run, n_runs):
    # numpy's documented batch seeding: SeedSequence(seed).spawn(N)[i].
    child = np.random.SeedSequence(seed).spawn(n_runs)[run]
    mine = seed_sequence(seed, run)
    np.testing.assert_array_equal(mine.generate_state(8), child.generate_state(8))
    draws = np.random.default_rng(child).standard_normal((50, 2)) * 10.0
    np.testing.assert_array_equal(Disturbance(seed=seed).samples(50, run=run), draws)


def test_run_alone_equals_run_in_batch():
    dist = Disturbance(seed=11, std=(10.0, 4.0))
    n_runs, run = 6, 4
    # A batch of 6 draws run i from SeedSequence(11).spawn(6)[i] (numpy).
    children = np.random.SeedSequence(11).spawn(n_runs)
    batch = [np.random.default_rng(ch).standard_normal((300, 2)) * [10.0, 4.0]
             for ch in children]
    np.testing.assert_array_equal(dist.samples(300, run=run), batch[run])
    # simulate(run=i) holds those samples, one per step at h = Ts = 1e-3.
    resp = simulate("bpidgsmc", disturbance=dist, run=run, t_final=0.2, step=1e-3)
    np.testing.assert_array_equal(pair(resp, "d"), batch[run][:201].T)
    other = simulate("bpidgsmc", disturbance=dist, run=run - 1, t_final=0.2, step=1e-3)
    np.testing.assert_array_equal(pair(other, "d"), batch[run - 1][:201].T)


def test_held_disturbance_changes_every_sample_time():
    # sample_time = 4 steps: each sample is held for 4 steps (zero-order hold).
    dist = Disturbance(seed=5, sample_time=4e-3)
    resp = simulate("bpidgsmc", disturbance=dist, t_final=0.1, step=1e-3)
    samples = dist.samples(30)
    np.testing.assert_array_equal(pair(resp, "d"), samples[np.arange(101) // 4].T)


# -- 6. adaptive estimates stay bounded --------------------------------------------------
def test_adaptive_estimates_bounded_over_the_paper_scenario():
    design = ControllerDesign()  # nbpidgsmfc, the paper's gains
    resp = simulate(design, t_final=20.0)  # paper's 10 randn held 1e-3, 20 time units
    assert not resp.diverged
    names = resp.state_labels
    w = resp.states[[i for i, n in enumerate(names) if n.startswith("w_hat")]]
    theta = resp.states[[i for i, n in enumerate(names) if n.startswith("theta_hat")]]
    assert w.shape == (2 * 81, 20001) and theta.shape == (6, 20001)
    assert np.all(np.isfinite(w)) and np.all(np.isfinite(theta))
    s = pair(resp, "s")
    # From the adaptive laws: W_ji' = F phi_j S_i with 0 < phi_j <= 1 and W(0) = 0, so
    # |W_ji(t)| <= F int_0^T |S_i|; theta_im' = gamma psi_im S_i with 0 < psi <= 1 (the
    # normalised basis), so |theta_im(t) - theta0_m| <= gamma int_0^T |S_i|. Integrals
    # by the trapezoid rule; 2 % for its error on a signal sampled ~2000 times per period.
    int_abs_s = np.trapezoid(np.abs(s), resp.time, axis=1)
    w_bound = 50.0 * int_abs_s * 1.02
    theta_bound = 10.0 * int_abs_s * 1.02
    for axis in range(2):
        assert np.max(np.abs(w[axis::2])) <= w_bound[axis]
        drift = theta[3 * axis:3 * axis + 3] - np.array([-100.0, 0.0, 100.0])[:, None]
        assert np.max(np.abs(drift)) <= theta_bound[axis]
    # The bounds themselves are finite: |S| stays bounded over the run.
    assert np.all(np.isfinite(int_abs_s))


# -- 7. divergence -----------------------------------------------------------------------
@pytest.mark.parametrize("engine", ["fast", "python-control"])
def test_unstable_design_is_reported_as_diverged(engine):
    # lambda1 = -300: 2 s^2 + (10 - 300) s + 10 has a root at +145, so the reduced
    # dynamics on the surface are unstable and |dq| passes the bound 1e3 quickly.
    design = ControllerDesign(kind="bpidgsmc", lambda1=-300.0)
    resp = simulate(design, t_final=2.0, engine=engine)
    assert resp.diverged
    assert not resp.success
    t_end = resp.time[-1]
    assert t_end < 2.0
    assert f"t = {t_end:.6g}" in resp.message
    assert any(name in resp.message for name in ("q[0]", "q[1]", "dq[0]", "dq[1]"))
    # Kept up to that point: the plant states are finite, the last outside the bound.
    assert np.all(np.isfinite(resp.states))
    assert np.max(np.abs(resp.states[:4, -1])) > 1e3
    assert np.all(np.abs(resp.states[:4, :-1]) <= 1e3)
    # Every signal before the last point is finite.
    assert np.all(np.isfinite(resp.y[:, :-1]))
    assert resp.time.size == resp.y.shape[1] == resp.states.shape[1]
    with pytest.raises(SimulationDiverged) as info:
        resp.check()
    assert info.value.exit_code == ExitCode.NEGATIVE == 1
    assert "diverged at t =" in str(info.value)


@numba.njit
def _push_law(t, xc, y, r, p, dxc, u, out):
    """A user's law that pushes both axes with the same huge force, p[0]."""
    u[0] = p[0]
    u[1] = p[0]
    dxc[0] = 0.0


def test_both_engines_name_the_same_signal_when_two_leave_the_bound_at_once():
    # u = 1e7 on both axes: after one step of h = 1e-3, dq_i ~ 1e7 h = 1e4 > 1e3 on both
    # axes at once (q_i ~ 1e7 h^2 / 2 = 5 stays inside). The two paths are documented to
    # be held to each other, so they must report the same first offending signal.
    ctrl = Controller(name="push", law=_push_law, parameters=np.array([1e7]),
                      initial_state=np.zeros(1))
    runs = [simulate(ctrl, disturbance=NONE, t_final=0.01, engine=engine)
            for engine in ("fast", "python-control")]
    for resp in runs:
        assert resp.diverged
        assert resp.time[-1] == pytest.approx(1e-3, rel=1e-12)
        assert np.all(np.abs(resp.states[2:4, -1]) > 1e3)
    np.testing.assert_allclose(runs[0].states, runs[1].states, rtol=1e-12)
    assert runs[0].message == runs[1].message


def test_completed_run_check_returns_itself():
    resp = simulate("bpidgsmc", disturbance=NONE, t_final=0.1)
    assert resp.check() is resp
    assert resp.message == "completed"


def test_large_disturbance_on_fuzzy_law_gives_a_response():
    # A constant d = 1000 drives |S| past ~146, where all three Gaussians of the fuzzy
    # basis underflow to 0 (exp(-((S - 10) / 5)^2) < 5e-324). The normalised basis is
    # still defined there (it tends to PM), so the run must return a response
    # (completed, or marked diverged), not raise.
    resp = simulate("nbpidgsmfc", disturbance=Disturbance(kind="constant", value=(1000.0, 0.0)),
                    t_final=2.0)
    assert isinstance(resp, ClosedLoopResponse)
    # It completes, finite, and the underflow region was reached (|S| > 146).
    assert not resp.diverged and np.all(np.isfinite(resp.y))
    assert np.abs(resp.signal("s[0]")).max() > 146


# -- 8. settings validation --------------------------------------------------------------
@pytest.mark.parametrize(("kwargs", "field"), [
    ({"t_final": 1.0005, "step": 1e-3}, "t_final"),
    ({"t_final": 0.0}, "t_final"),
    ({"step": -1e-3}, "step"),
    ({"method": "rk45"}, "method"),
    ({"engine": "scipy"}, "engine"),
    ({"transient": -1.0}, "transient"),
])
def test_settings_validation_names_the_field(kwargs, field):
    with pytest.raises(ParameterError) as info:
        SimulationSettings(**kwargs)
    assert info.value.field == field
    assert str(info.value).startswith(field)


def test_sample_time_not_a_multiple_of_the_step():
    with pytest.raises(ParameterError) as info:
        simulate("bpidgsmc", disturbance=Disturbance(sample_time=1.5e-3), t_final=0.1,
                 step=1e-3)
    assert info.value.field == "disturbance.sample_time"
    # A multiple is accepted: 3e-3 = 3 steps.
    assert SimulationSettings(step=1e-3).steps_per_sample(Disturbance(sample_time=3e-3)) == 3
    # A kind that does not hold samples is one sample per step, at any step.
    assert SimulationSettings(step=1.5e-3, t_final=0.3).steps_per_sample(NONE) == 1


def test_settings_through_keywords_and_object_agree():
    a = simulate("bpidgsmc", disturbance=NONE, t_final=0.05, step=5e-4, method="euler")
    b = simulate("bpidgsmc", disturbance=NONE,
                 settings=SimulationSettings(t_final=0.05, step=5e-4, method="euler"))
    np.testing.assert_array_equal(a.y, b.y)
    # t_final / step + 1 = 101 points.
    assert a.time.size == 101
    assert a.settings.method == "euler"


# -- 9. metrics on synthetic arrays ------------------------------------------------------
def test_metrics_of_a_sinusoidal_error():
    t = np.linspace(0.0, 4.0, 40001)
    amp = np.array([[0.3], [2.0]])
    w = 2 * np.pi  # period 1: [1, 4] holds three whole periods
    e = amp * np.sin(w * t)
    u = np.vstack([5.0 * np.ones_like(t), np.cos(w * t)])
    m = compute_metrics(t, e, u, transient=1.0)
    # rms of A sin over whole periods: A / sqrt(2) (the sample mean over 30001 points
    # including both ends differs by ~1/30001 relative).
    np.testing.assert_allclose(m["rms_error"], amp.ravel() / math.sqrt(2), rtol=1e-4)
    np.testing.assert_allclose(m["max_error"], amp.ravel(), rtol=1e-6)
    # integral of |A sin(2 pi t)| over 4 periods: 4 * 2 A / pi.
    np.testing.assert_allclose(m["iae"], 8 * amp.ravel() / np.pi, rtol=1e-6)
    # u = 5: rms 5, peak 5; u = cos: rms 1/sqrt(2) (4 whole periods), peak 1.
    np.testing.assert_allclose(m["control_rms"], [5.0, 1 / math.sqrt(2)], rtol=1e-4)
    np.testing.assert_allclose(m["control_peak"], [5.0, 1.0], rtol=1e-12)
    # Total variation of cos(2 pi t) is 4 per period; over [1, 4]: 12 / 3 s = 4 per unit
    # time. The constant has none.
    np.testing.assert_allclose(m["chattering_index"], [0.0, 4.0], rtol=1e-6, atol=1e-12)
    # Not given: the surface, dynamics and fuzzy metrics do not apply.
    assert m["reaching_time"] is None and m["surface_peak"] is None
    assert m["dynamics_estimate_rms_error"] is None and m["theta_drift"] is None


def test_metrics_total_variation_of_a_known_signal():
    # A square wave +-1 switching 10 times on t >= 0 (transient 0): variation 2 per jump,
    # 20 over 2 time units.
    t = np.linspace(0.0, 2.0, 2001)
    sq = np.where(np.floor(t * 5) % 2 == 0, 1.0, -1.0)
    jumps = np.count_nonzero(np.diff(sq))
    assert jumps == 10  # floor(5 t) changes at t = 0.2, 0.4, ..., 2.0
    m = compute_metrics(t, np.zeros((2, t.size)), np.vstack([sq, 3 * sq]), transient=0.0)
    np.testing.assert_allclose(m["chattering_index"], [2 * jumps / 2.0, 6 * jumps / 2.0],
                               rtol=1e-12)


def test_metrics_reaching_time_of_a_decaying_exponential():
    t = np.linspace(0.0, 5.0, 500001)
    s = np.vstack([10.0 * np.exp(-t), 10.0 * np.exp(-2 * t)])
    m = compute_metrics(t, np.zeros((2, t.size)), np.zeros((2, t.size)), surface=s,
                        surface_tolerance=1.0)
    # 10 e^{-t} = 1 at t = ln 10, 10 e^{-2t} = 1 at ln(10) / 2; first grid point after,
    # within one sample (1e-5).
    np.testing.assert_allclose(m["reaching_time"], [math.log(10), math.log(10) / 2],
                               rtol=0, atol=1e-5)
    np.testing.assert_allclose(m["surface_peak"], [10.0, 10.0], rtol=1e-15)
    # Never inside the band at the end: None; always inside: 0.
    grow = np.vstack([np.exp(t), 0.5 * np.ones_like(t)])
    m2 = compute_metrics(t, np.zeros((2, t.size)), np.zeros((2, t.size)), surface=grow)
    assert m2["reaching_time"] == [None, 0.0]


def test_metrics_dynamics_estimate_and_theta_drift():
    t = np.linspace(0.0, 8.0, 8001)
    gamma = np.vstack([np.sin(t), np.cos(t)])
    gamma_hat = gamma + np.array([[0.5], [-2.0]])  # constant estimation errors
    theta = np.vstack([np.outer([1.0, 2.0, 3.0], t), np.zeros((3, t.size))])
    m = compute_metrics(t, np.zeros((2, t.size)), np.zeros((2, t.size)), gamma=gamma,
                        gamma_hat=gamma_hat, theta_times=t, theta=theta, transient=1.0)
    # rms of a constant error c is |c|.
    np.testing.assert_allclose(m["dynamics_estimate_rms_error"], [0.5, 2.0], rtol=1e-12)
    # theta_im = m' t on axis 0: change over [0.75 T, T] = 3 * (8 - 6) = 6 at most; 0 on y.
    np.testing.assert_allclose(m["theta_drift"], [6.0, 0.0], rtol=1e-12, atol=1e-15)


def test_simulated_metrics_match_their_definitions():
    resp = simulate("nbpidgsmc", disturbance=NONE, t_final=2.0)
    t, e, u, s = resp.time, pair(resp, "e"), pair(resp, "u"), pair(resp, "s")
    steady = t >= 1.0  # default transient
    m = resp.metrics
    # Definitions of gyroctl.metrics written out with numpy on the response's signals.
    np.testing.assert_allclose(m["rms_error"], np.sqrt(np.mean(e[:, steady] ** 2, axis=1)),
                               rtol=1e-12)
    np.testing.assert_allclose(m["control_peak"], np.max(np.abs(u), axis=1), rtol=1e-15)
    np.testing.assert_allclose(m["surface_peak"], np.max(np.abs(s), axis=1), rtol=1e-15)
    diff = pair(resp, "gamma") - pair(resp, "gamma_hat")
    np.testing.assert_allclose(m["dynamics_estimate_rms_error"],
                               np.sqrt(np.mean(diff[:, steady] ** 2, axis=1)), rtol=1e-12)
    # The logged true Gamma is -M q' - K q of the plant.
    np.testing.assert_allclose(pair(resp, "gamma"),
                               gamma_of(PAPER_DIMENSIONLESS, pair(resp, "q"), pair(resp, "dq")),
                               rtol=1e-13, atol=1e-10)


def test_initial_state_is_the_loops_and_zero_is_another_controller():
    design = ControllerDesign(kind="nbpidgsmfc")
    loop = closed_loop(design)
    t = np.linspace(0.0, 0.5, 501)
    u = np.vstack([np.zeros((2, t.size)), np.full(t.size, PAPER_DIMENSIONLESS.omega_z)])
    opts = {"solve_ivp_kwargs": dict(rtol=1e-8, atol=1e-10, max_step=1e-2)}
    right = control.input_output_response(loop, t, u, initial_state(loop), **opts)
    wrong = control.input_output_response(loop, t, u, np.zeros(loop.nstates), **opts)
    sim = simulate(design, disturbance=NONE, t_final=0.5, step=H)
    q = [right.outputs[right.output_labels.index(n)] for n in ("q[0]", "q[1]")]
    q0 = [wrong.outputs[wrong.output_labels.index(n)] for n in ("q[0]", "q[1]")]
    # From initial_state: simulate's trajectory to the integrators' agreement (the
    # tolerance of the test above). From X0 = 0 the fuzzy term starts at theta = 0:
    # another controller, off by far more.
    np.testing.assert_allclose(pair(sim, "q"), q, rtol=0, atol=2e-6)
    assert np.abs(pair(sim, "q") - np.array(q0)).max() > 1e-3
    with pytest.raises(ParameterError, match="x0"):
        initial_state(loop, x0=(0.1, 0.0, 0.0, 0.0))
    with pytest.raises(ParameterError, match="loop"):
        initial_state(control.ss(-1.0, 1.0, 1.0, 0.0))
