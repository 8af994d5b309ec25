"""Plant models: state space, nonlinear system, linearisation, modes, interoperation."""

import math
import warnings

import control
import matplotlib.pyplot as plt
import numpy as np
import pytest

from gyroctl import (
    PAPER_DIMENSIONLESS,
    PAPER_PARAMETERS,
    DimensionlessParameters,
    gyroscope_nlsys,
    gyroscope_statespace,
    modal_analysis,
)


def test_statespace_signal_names():
    G = gyroscope_statespace()
    assert G.state_labels == ["q[0]", "q[1]", "dq[0]", "dq[1]"]
    assert G.input_labels == ["u[0]", "u[1]", "d[0]", "d[1]"]
    assert G.output_labels == ["q[0]", "q[1]", "dq[0]", "dq[1]"]


def test_statespace_matrices_from_eq4():
    p = PAPER_DIMENSIONLESS
    G = gyroscope_statespace(p)
    # Eq. (4) written out by hand: xdd = u + d - [d_xx, d_xy - 2 Oz] qd - [wx2, wxy] q.
    wx2, wy2, wxy, dxx, dyy, dxy, wz = 355.30555555555554, 532.8888888888889, \
        70.99444444444444, 0.01, 0.01, 0.002, 0.1
    A = np.array([
        [0, 0, 1, 0],
        [0, 0, 0, 1],
        [-wx2, -wxy, -dxx, -(dxy - 2 * wz)],
        [-wxy, -wy2, -(dxy + 2 * wz), -dyy],
    ])
    np.testing.assert_allclose(G.A, A, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(G.B[2:, :2], np.eye(2))
    np.testing.assert_array_equal(G.B[2:, 2:], np.eye(2))


def test_physical_and_dimensionless_give_same_model():
    a = gyroscope_statespace(PAPER_PARAMETERS)
    b = gyroscope_statespace(PAPER_DIMENSIONLESS)
    np.testing.assert_array_equal(a.A, b.A)


@pytest.mark.parametrize("omega_z", [0.0, 0.1, -0.7])
def test_linearised_nonlinear_plant_matches_statespace(omega_z):
    G = gyroscope_statespace(omega_z=omega_z)
    N = gyroscope_nlsys()
    lin = control.linearize(N, np.zeros(4), [0, 0, 0, 0, omega_z])
    # The issue asks for agreement to 1e-9; linearize uses finite differences on a
    # function that is linear in x for fixed omega_z, so only rounding remains.
    np.testing.assert_allclose(lin.A, G.A, atol=1e-9, rtol=0)
    np.testing.assert_allclose(lin.B[:, :4], G.B, atol=1e-9, rtol=0)
    # At the zero state the Coriolis term -2 Omega q' has no first-order effect of omega_z.
    np.testing.assert_allclose(lin.B[:, 4], 0.0, atol=1e-9)


def test_nonlinear_plant_with_constant_rate_matches_linear_response():
    # Independent path: python-control's linear forced response of the StateSpace.
    t = np.linspace(0, 5, 2001)
    u = np.vstack([np.sin(3 * t), np.cos(2 * t), 0 * t, 0.5 + 0 * t])
    G = gyroscope_statespace()
    lin = control.forced_response(G, t, u)
    N = gyroscope_nlsys()
    wz = np.full_like(t, PAPER_DIMENSIONLESS.omega_z)
    nl = control.input_output_response(
        N, t, np.vstack([u, wz]), solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12}
    )
    # Integrator tolerances 1e-10 relative: positions of order 1e-2 agree to ~1e-8.
    np.testing.assert_allclose(nl.outputs, lin.outputs, atol=1e-7)


def test_nonlinear_plant_params_can_be_overridden():
    N = gyroscope_nlsys()
    x = np.array([1.0, 0.0, 0.0, 0.0])
    base = N.dynamics(0, x, [0, 0, 0, 0, 0])
    stiffer = N.dynamics(0, x, [0, 0, 0, 0, 0], params={"omega_x_sq": 400.0})
    assert base[2] == pytest.approx(-PAPER_DIMENSIONLESS.omega_x_sq)
    assert stiffer[2] == pytest.approx(-400.0)


def test_modal_report_matches_eigenvalues_of_A():
    G = gyroscope_statespace()
    eig = np.linalg.eigvals(G.A)
    modal = modal_analysis()
    reported = sorted(abs(z) for m in modal.modes for z in m.eigenvalues)
    np.testing.assert_allclose(reported, sorted(abs(eig)), rtol=1e-12)
    for mode in modal.modes:
        lam = mode.eigenvalues[0]
        assert mode.natural_frequency == pytest.approx(abs(lam), rel=1e-12)
        assert mode.damping_ratio == pytest.approx(-lam.real / abs(lam), rel=1e-12)
        assert mode.quality_factor == pytest.approx(1 / (2 * mode.damping_ratio), rel=1e-12)


def test_modes_against_characteristic_polynomial():
    # Independent computation: roots of det(s^2 I + M s + K), expanded by hand.
    p = PAPER_DIMENSIONLESS
    K, M = p.stiffness, p.damping_coriolis()
    # det([[s^2 + m11 s + k11, m12 s + k12], [m21 s + k21, s^2 + m22 s + k22]])
    c4 = 1.0
    c3 = M[0, 0] + M[1, 1]
    c2 = K[0, 0] + K[1, 1] + M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    c1 = M[0, 0] * K[1, 1] + M[1, 1] * K[0, 0] - M[0, 1] * K[1, 0] - M[1, 0] * K[0, 1]
    c0 = K[0, 0] * K[1, 1] - K[0, 1] * K[1, 0]
    roots = np.roots([c4, c3, c2, c1, c0])
    wn = sorted({round(abs(r), 9) for r in roots})
    modal = modal_analysis()
    got = sorted(m.natural_frequency for m in modal.modes)
    np.testing.assert_allclose(got, wn, rtol=1e-8)
    # docs/theory.md Section 1: modes near 18 and 24, damping ratio about 2e-4, Q about 2000.
    assert 17 < got[0] < 19 and 23 < got[1] < 25
    for m in modal.modes:
        assert 1.5e-4 < m.damping_ratio < 3e-4
        assert 1500 < m.quality_factor < 2500


def test_single_axis_closed_form():
    # Uncoupled axes, no rotation: each axis is s^2 + d s + w^2, so wn = w and
    # zeta = d / (2 w) (closed form).
    p = DimensionlessParameters(400.0, 625.0, 0.0, 0.02, 0.05, 0.0, 0.0)
    modal = modal_analysis(p)
    assert modal.named_by == "shape"
    assert modal["drive"].natural_frequency == pytest.approx(20.0, rel=1e-12)
    assert modal["drive"].damping_ratio == pytest.approx(0.02 / 40.0, rel=1e-9)
    assert modal["sense"].natural_frequency == pytest.approx(25.0, rel=1e-12)
    assert modal["sense"].damping_ratio == pytest.approx(0.05 / 50.0, rel=1e-9)
    assert modal.mode_split == pytest.approx(5.0, rel=1e-12)
    assert modal["drive"].frequency_hz is None
    assert modal.mode_split_hz is None


def test_overdamped_axis_closed_form():
    # s^2 + 50 s + 400: real roots -10 and -40; wn = sqrt(400) = 20, zeta = 50 / 40.
    p = DimensionlessParameters(400.0, 625.0, 0.0, 50.0, 0.05, 0.0, 0.0)
    modal = modal_analysis(p)
    assert modal["drive"].natural_frequency == pytest.approx(20.0, rel=1e-12)
    assert modal["drive"].damping_ratio == pytest.approx(1.25, rel=1e-12)
    assert sorted(z.real for z in modal["drive"].eigenvalues) == pytest.approx([-40, -10])


def test_drive_is_the_x_mode_even_when_it_is_the_higher():
    # Swap the paper's stiffnesses: the x-dominated mode is now the faster one.
    p = PAPER_PARAMETERS.replace(k_xx=95.92, k_yy=63.955)
    modal = modal_analysis(p)
    assert modal.named_by == "shape"
    assert modal["drive"].x_fraction > 0.5 > modal["sense"].x_fraction
    assert modal["drive"].natural_frequency > modal["sense"].natural_frequency
    assert modal.mode_split < 0


def test_mode_matched_device_named_by_frequency():
    # Equal stiffness, no coupling: the Coriolis coupling makes circular modes.
    p = DimensionlessParameters(400.0, 400.0, 0.0, 0.01, 0.01, 0.0, 0.1)
    modal = modal_analysis(p)
    assert modal.named_by == "frequency"
    assert modal["drive"].natural_frequency < modal["sense"].natural_frequency
    # Closed form for the undamped gyroscope: wn = sqrt(w^2 + Oz^2) -/+ Oz.
    assert modal["drive"].natural_frequency == pytest.approx(math.sqrt(400.01) - 0.1, rel=1e-6)


def test_frequency_in_hz():
    modal = modal_analysis(PAPER_PARAMETERS)
    for m in modal.modes:
        # f = wn * omega0 / (2 pi) with omega0 = 1000 rad/s.
        assert m.frequency_hz == pytest.approx(m.natural_frequency * 1000 / (2 * math.pi))


def test_python_control_interoperation_without_warnings():
    G = gyroscope_statespace()
    Guq = G[["q[0]", "q[1]"], ["u[0]", "u[1]"]]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        omega = np.logspace(0, 2, 200)
        response = control.frequency_response(Guq, omega)
        plot = control.bode_plot(response)
        assert plot.lines.shape == (4, 2)  # (magnitude, phase) x 2 outputs rows, 2 input columns
        plt.close("all")
        # A PD controller around the plant: u = -Kp q - Kd dq.
        K = control.ss([], [], [], -np.hstack([np.eye(2) * 300.0, np.eye(2) * 30.0]),
                       inputs=["q[0]", "q[1]", "dq[0]", "dq[1]"], outputs=["u[0]", "u[1]"],
                       name="pd")
        loop = control.interconnect(
            [G, K], inputs=["d[0]", "d[1]"], outputs=["q[0]", "q[1]"], name="loop"
        )
        fb = control.feedback(Guq, np.eye(2) * 300.0)
    # Both closures place the same poles: d -> q with u = -Kp q - Kd dq.
    assert np.all(np.real(loop.poles()) < 0)
    assert fb.ninputs == 2
    # Static gain of the PD loop d -> q is (K + Kp I)^-1 (closed form at s = 0).
    expected = np.linalg.inv(PAPER_DIMENSIONLESS.stiffness + 300.0 * np.eye(2))
    np.testing.assert_allclose(loop.dcgain(), expected, rtol=1e-10)
