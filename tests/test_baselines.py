"""The baseline controllers (PID, SMC, LQR): registered kinds like the paper's.

Expected values: the issue's target (rms error <= 0.05 per axis on the default
scenario), characteristic polynomials in closed form, an LQR gain computed here with
scipy's Riccati solver, and the Jacobian of each compiled law by finite differences.
"""

import numpy as np
import pytest
import scipy.linalg as sl

from gyroctl import PAPER_DIMENSIONLESS, ParameterError
from gyroctl.analysis import linear_controller, linear_loop
from gyroctl.laws import ControllerDesign, registry
from gyroctl.simulation import simulate
from gyroctl.sources import Disturbance, Reference

BASELINES = ("pid", "smc", "lqr")


@pytest.mark.parametrize("kind", BASELINES)
def test_baselines_track_the_paper_reference_within_the_target(kind):
    # The target of the issue that adds them: rms error after the transient <= 0.05 on
    # each axis, with the paper's reference and disturbance (10 randn, held 1e-3).
    resp = simulate(kind)
    assert not resp.diverged
    assert max(resp.metrics["rms_error"]) <= 0.05
    # The same loop on python-control's interconnection: the same law and RK4.
    short = {"t_final": 0.5, "transient": 0.25}
    fast = simulate(kind, **short)
    pc = simulate(kind, engine="python-control", **short)
    np.testing.assert_allclose(fast.y, pc.y, rtol=0, atol=1e-9)


def test_keys_of_other_kinds_are_refused():
    with pytest.raises(ParameterError, match="rho"):
        ControllerDesign(kind="pid", rho=50.0)
    with pytest.raises(ParameterError, match="kp"):
        ControllerDesign(kind="lqr", kp=1.0)
    assert ControllerDesign(kind="smc", eta=60.0, boundary_layer=0.5).eta == 60.0


@pytest.mark.parametrize(("kind", "changes"), [
    ("pid", {}), ("pid", {"kp": 900.0, "derivative_filter": 5e-3}),
    ("smc", {"boundary_layer": 0.5}), ("lqr", {}), ("lqr", {"r_weight": 10.0}),
])
def test_linear_controller_is_the_jacobian_of_the_law(kind, changes):
    design = ControllerDesign(kind=kind, **changes)
    impl = registry.get(kind)
    p = design.pack(np.zeros(4), Reference(amplitude=(0.0, 0.0)))  # zero reference
    x0 = design.initial_state()
    n = x0.size

    def u_of(z):
        xc = x0 + z[:n]
        dxc, u, out = np.zeros(n), np.zeros(2), np.zeros(len(impl.output_names))
        impl.law(0.0, xc, np.ascontiguousarray(z[n:]), np.zeros(6), p, dxc, u, out)
        return u

    # Central differences; inside the SMC's boundary layer at these small states.
    h = 1e-6
    jac = np.column_stack([(u_of(h * e) - u_of(-h * e)) / (2 * h) for e in np.eye(n + 4)])
    k = linear_controller(design)
    expected = np.hstack([k.C, k.D])
    np.testing.assert_allclose(jac, expected, rtol=1e-6, atol=1e-6 * np.abs(expected).max())


def test_pid_loop_poles_are_the_closed_form():
    # With the nominal model cancelled, each axis obeys e'' = -kp e - ki int(e) - kd D,
    # D = s / (Tf s + 1) e: Tf s^4 + s^3 + (kp Tf + kd) s^2 + (kp + ki Tf) s + ki = 0.
    design = ControllerDesign(kind="pid")
    kp, ki, kd, tf = design.kp, design.ki, design.kd, design.derivative_filter
    roots = np.roots([tf, 1.0, kp * tf + kd, kp + ki * tf, ki])
    expected = np.sort_complex(np.concatenate([roots, roots]))
    poles = linear_loop(design).poles
    # Compare the polynomials, not sorted roots (double conjugate pairs sort unstably).
    np.testing.assert_allclose(np.poly(poles).real, np.poly(expected).real, rtol=1e-9)
    # The rule: a triple pole at -20 as Tf -> 0 (kp = 3 a^2, ki = a^3, kd = 3 a).
    assert (kp, ki, kd) == (3 * 20.0**2, 20.0**3, 3 * 20.0)


def test_lqr_gain_is_the_riccati_solution():
    design = ControllerDesign(kind="lqr")
    p = PAPER_DIMENSIONLESS
    eye, zero = np.eye(2), np.zeros((2, 2))
    a = np.block([[zero, eye, zero], [zero, zero, eye],
                  [zero, -p.stiffness, -p.damping_coriolis()]])
    b = np.vstack([zero, zero, eye])
    q = np.diag(np.repeat(design.q_weights, 2))
    from gyroctl.laws.lqr import lqr_gain

    gain = lqr_gain(design, p)
    # Optimality, checked independently of any Riccati solver: the cost matrix P of
    # the closed loop, from its Lyapunov equation (A - BK)'P + P(A - BK) + Q + K'RK = 0,
    # must give back the gain, K = R^-1 B'P (the stationarity condition of LQR).
    acl = a - b @ gain
    riccati = sl.solve_continuous_lyapunov(acl.T, -(q + gain.T @ (design.r_weight * eye)
                                                      @ gain))
    np.testing.assert_allclose(b.T @ riccati / design.r_weight, gain, rtol=1e-7)
    # python-control's lqr (slycot) on this badly scaled problem is within 3 %.
    import control

    np.testing.assert_allclose(control.lqr(a, b, q, design.r_weight * eye)[0], gain,
                               rtol=0.03)
    # The loop on the plant it was designed for has the poles of A - B K (each once)
    # and the plant's integrators are the controller's: 6 poles in all.
    poles = linear_loop(design).poles
    np.testing.assert_allclose(np.poly(poles).real, np.poly(np.linalg.eigvals(acl)).real,
                               rtol=1e-9)
    assert poles.real.max() < -8  # the documented range: -8.5 to -19.4


def test_smc_slides_and_the_error_decays_at_the_slope():
    # No disturbance, exact model: s' = -eta sat(s / phi). From s(0) = -qd'(0) = -6.17
    # (x axis), s reaches the layer |s| = phi at t1 = (6.17 - phi) / eta (linear
    # descent at rate eta), then decays as exp(-(eta / phi) (t - t1)).
    design = ControllerDesign(kind="smc", boundary_layer=0.5)
    resp = simulate(design, disturbance=Disturbance(kind="none"), t_final=2.0)
    s = resp.signal("s[0]")
    t = resp.time
    t1 = (6.17 - 0.5) / design.eta
    before = t < t1 - 0.01
    # RK4 at h = 1e-3 integrates the linear descent exactly up to rounding.
    np.testing.assert_allclose(s[before], -6.17 + design.eta * t[before], atol=1e-9)
    after = t > t1 + 0.01
    expected = -0.5 * np.exp(-(design.eta / 0.5) * (t[after] - t1))
    np.testing.assert_allclose(s[after], expected, atol=1e-6)
