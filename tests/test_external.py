"""Any python-control system as the controller: names, the engine rule, agreement.

The reference computation is an RK4 loop of the same law and plant written here in
numpy (Eq. (4) of the paper for the plant), sharing no code with gyroctl.
"""

import control
import numpy as np
import pytest

from gyroctl import PAPER_DIMENSIONLESS, ParameterError
from gyroctl.analysis import analyze_loop, system_loop
from gyroctl.batch import simulate_batch
from gyroctl.laws import Controller
from gyroctl.simulation import simulate
from gyroctl.sources import Disturbance
from gyroctl.systems import LOOP_SIGNALS, closed_loop, initial_state

NONE = Disturbance(kind="none")
LAM, ETA, PHI = 20.0, 45.0, 0.5  # the user's surface slope, gain, boundary layer
P = PAPER_DIMENSIONLESS
K, M = P.stiffness, P.damping_coriolis()
INPUTS = ["q[0]", "q[1]", "dq[0]", "dq[1]", "qd[0]", "qd[1]", "dqd[0]", "dqd[1]",
          "ddqd[0]", "ddqd[1]"]


def user_smc(q, dq, qd, dqd, ddqd):
    """A memoryless boundary-layer SMC with the paper's model: u = qd'' + M q' + K q
    - LAM e' - ETA sat((e' + LAM e) / PHI)."""
    e, de = q - qd, dq - dqd
    s = de + LAM * e
    return ddqd + M @ dq + K @ q - LAM * de - ETA * np.clip(s / PHI, -1, 1), s


def _out(t, x, u, params):
    q, dq, qd, dqd, ddqd = u[0:2], u[2:4], u[4:6], u[6:8], u[8:10]
    uu, s = user_smc(q, dq, qd, dqd, ddqd)
    return np.concatenate([uu, s])


def make_user_system(**names):
    kw = {"inputs": INPUTS, "outputs": ["u[0]", "u[1]", "s_user[0]", "s_user[1]"],
          "name": "user_smc", **names}
    return control.nlsys(None, _out, **kw)


def rk4_reference(t_final=2.0, h=1e-3):
    """RK4 of the plant q'' = u - M q' - K q under the user's law, no disturbance."""
    a, w = np.array([1.0, 1.0]), np.array([6.17, 5.11])

    def rhs(t, x):
        q, dq = x[0:2], x[2:4]
        u, _ = user_smc(q, dq, a * np.sin(w * t), a * w * np.cos(w * t),
                        -a * w**2 * np.sin(w * t))
        return np.concatenate([dq, u - M @ dq - K @ q])

    n = round(t_final / h)
    x = np.zeros(4)
    qs = [x[0:2].copy()]
    for k in range(n):
        t = k * h
        k1 = rhs(t, x)
        k2 = rhs(t + h / 2, x + h / 2 * k1)
        k3 = rhs(t + h / 2, x + h / 2 * k2)
        k4 = rhs(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        qs.append(x[0:2].copy())
    return np.array(qs).T


def test_a_plain_nlsys_is_a_controller_and_matches_an_independent_loop():
    ctrl = make_user_system()
    resp = simulate(ctrl, engine="python-control", disturbance=NONE, t_final=2.0,
                    step=1e-3, method="rk4", transient=0.5)
    q = np.vstack([resp.signal("q[0]"), resp.signal("q[1]")])
    # Same law, same RK4 and step: agreement to rounding (the issue asks 1e-6).
    np.testing.assert_allclose(q, rk4_reference(), rtol=0, atol=1e-9)
    # Extra outputs are kept as signals, and no engine named means python-control.
    assert "s_user[0]" in resp.output_labels
    assert simulate(ctrl, disturbance=NONE, t_final=0.1,
                    transient=0.05).settings.engine == "python-control"
    loop = closed_loop(ctrl)
    assert "s_user[1]" in loop.output_labels and initial_state(loop).size == 4


def test_a_state_space_controller_equals_the_same_compiled_law():
    # u = kp (qd - q) + kd (dqd - dq) + ddqd, static: a StateSpace with a D matrix only.
    kp, kd = 900.0, 60.0
    d = np.zeros((2, 10))
    for i in range(2):
        d[i, i], d[i, 2 + i], d[i, 4 + i], d[i, 6 + i], d[i, 8 + i] = -kp, -kd, kp, kd, 1.0
    lti = control.ss(np.zeros((0, 0)), np.zeros((0, 10)), np.zeros((2, 0)), d,
                     inputs=INPUTS, outputs=["u[0]", "u[1]"], name="pd")

    import numba

    @numba.njit
    def pd_law(t, xc, y, r, p, dxc, u, out):
        for i in range(2):
            u[i] = p[0] * (r[i] - y[i]) + p[1] * (r[2 + i] - y[2 + i]) + r[4 + i]

    compiled = Controller("pd", pd_law, np.array([kp, kd]), np.zeros(0))
    a = simulate(lti, disturbance=NONE, t_final=1.0, transient=0.5)
    b = simulate(compiled, disturbance=NONE, t_final=1.0, transient=0.5)
    np.testing.assert_allclose(a.signal("q[0]"), b.signal("q[0]"), rtol=0, atol=1e-12)


def test_names_are_checked_and_the_fast_engine_is_refused():
    with pytest.raises(ParameterError, match=r"update_names\(inputs="):
        simulate(control.ss(-1.0, [[1.0, 0.0]], [[1.0], [1.0]], 0.0))  # u[i] in, y[i] out
    with pytest.raises(ParameterError, match="controller input = 'q\\[7\\]'"):
        simulate(make_user_system(inputs=[*INPUTS[:-1], "q[7]"]))
    with pytest.raises(ParameterError, match="controller output = 'u\\[1\\]'"):
        simulate(make_user_system(outputs=["u[0]", "v", "s_user[0]", "s_user[1]"]))
    with pytest.raises(ParameterError, match="engine = 'fast'"):
        simulate(make_user_system(), engine="fast", t_final=0.1, transient=0.05)
    with pytest.raises(ParameterError, match="simulate_batch runs the fast engine"):
        simulate_batch(make_user_system(), 2)
    assert "omega_z" in LOOP_SIGNALS


def test_linear_analysis_of_a_users_systems():
    # Nonlinear: control.linearize at zero. Inside the boundary layer the law is
    # u = M q' + K q - LAM q' - (ETA/PHI)(q' + LAM q), so each axis closes as
    # s^2 + (LAM + ETA/PHI) s + LAM ETA/PHI (closed form: the model cancels).
    loop = system_loop(make_user_system())
    kappa = ETA / PHI
    roots = np.roots([1.0, LAM + kappa, LAM * kappa])
    np.testing.assert_allclose(np.poly(loop.poles).real,
                               np.poly(np.concatenate([roots, roots])).real, rtol=1e-9)
    assert loop.kind == "user_smc" and "control.linearize" in loop.linearisation
    assert analyze_loop(loop).stable
    # LTI, D only: u = -kp q - kd q' about a zero reference. The closed loop is
    # [[0, I], [-K - kp I, -M - kd I]] (numpy, from Eq. (4)).
    kp, kd = 900.0, 60.0
    d = np.zeros((2, 10))
    for i in range(2):
        d[i, i], d[i, 2 + i] = -kp, -kd
    lti = control.ss(np.zeros((0, 0)), np.zeros((0, 10)), np.zeros((2, 0)), d,
                     inputs=INPUTS, outputs=["u[0]", "u[1]"], name="pd")
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-K - kp * np.eye(2), -M - kd * np.eye(2)]])
    np.testing.assert_allclose(np.poly(system_loop(lti).poles).real,
                               np.poly(np.linalg.eigvals(a)).real, rtol=1e-9)
