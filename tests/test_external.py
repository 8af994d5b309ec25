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
from gyroctl.simulation import SimulationSettings, simulate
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


def rk4_reference(t_final=2.0, h=1e-3, lag=None, gain=1.0):
    """RK4 of the plant q'' = u - M q' - K q under the user's law, no disturbance.

    With ``lag``, the law sees q[0] through the filter z' = lag (q[0] - z) (a fifth
    state); the plant receives ``gain`` u[0] (an actuator)."""
    a, w = np.array([1.0, 1.0]), np.array([6.17, 5.11])

    def rhs(t, x):
        q, dq = x[0:2], x[2:4]
        seen = q.copy()
        if lag is not None:
            seen[0] = x[4]
        u, _ = user_smc(seen, dq, a * np.sin(w * t), a * w * np.cos(w * t),
                        -a * w**2 * np.sin(w * t))
        u[0] *= gain
        dx = np.concatenate([dq, u - M @ dq - K @ q])
        if lag is not None:
            dx = np.append(dx, lag * (q[0] - x[4]))
        return dx

    n = round(t_final / h)
    x = np.zeros(4 if lag is None else 5)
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
    assert "omega_z" in LOOP_SIGNALS


def test_a_batch_of_python_control_systems_runs_in_processes():
    # Gaussian disturbance: run i of the batch is simulate(..., run=i), on processes.
    settings = SimulationSettings(t_final=0.3, transient=0.1)
    ctrl = make_user_system()
    batch = simulate_batch([ctrl, ctrl, "bpidgsmc"], 3, settings=settings, workers=2,
                           trajectories=True, decimate=10)
    for i in range(2):
        alone = simulate(ctrl, settings=settings, run=i)
        # Same arithmetic in another process: equal to rounding.
        np.testing.assert_allclose(batch.metric("rms_error")[i],
                                   alone.metrics["rms_error"], rtol=1e-12)
        np.testing.assert_allclose(batch.trajectories["q"][i, 0],
                                   alone.signal("q[0]")[::10], rtol=0, atol=1e-12)
    # The built-in kind in the same batch still runs on the fast engine.
    fast = simulate("bpidgsmc", settings=settings, run=2)
    np.testing.assert_allclose(batch.metric("rms_error")[2], fast.metrics["rms_error"],
                               rtol=1e-12)
    # The disturbance streams differ between runs (run i draws stream i).
    assert batch.metric("rms_error")[0, 0] != batch.metric("rms_error")[1, 0]
    # The processes' results come back whatever the number of workers.
    one = simulate_batch([ctrl, ctrl, "bpidgsmc"], 3, settings=settings, workers=1)
    np.testing.assert_array_equal(one.metric("rms_error"), batch.metric("rms_error"))


def test_blocks_are_placed_by_signal_name():
    # A measurement lag on q[0] (the controller sees the filtered position) and an
    # actuator of gain 0.8 on u[0] (the plant receives 0.8 u[0]): against the
    # independent RK4 loop with the same filter state and gain.
    lag = control.tf([200.0], [1.0, 200.0], inputs="q[0]", outputs="q[0]", name="lag")
    act = control.ss([], [], [], [[0.8]], inputs="u[0]", outputs="u[0]", name="act")
    resp = simulate(make_user_system(), blocks=[lag, act], disturbance=NONE, t_final=2.0,
                    transient=0.5)
    q = np.vstack([resp.signal("q[0]"), resp.signal("q[1]")])
    expected = rk4_reference(lag=200.0, gain=0.8)
    # Same law, same RK4 and step: rounding (the filter's state-space realisation
    # differs from z' = 200 (q - z) by a scaling of its state).
    np.testing.assert_allclose(q, expected, rtol=0, atol=1e-9)
    # The loop keeps the true signals under their names, the blocks' as block_signal.
    np.testing.assert_allclose(resp.signal("act_u[0]"), 0.8 * resp.signal("u[0]"),
                               rtol=1e-12)
    assert resp.settings.engine == "python-control"
    # A built-in kind takes blocks too (on the python-control engine).
    loop = closed_loop("bpidgsmc", blocks=[lag])
    assert loop.output_labels[-1] == "lag_q[0]" and loop.nstates == 4 + 2 + 1
    assert initial_state(loop).size == 7


def test_block_errors_name_the_signal():
    noisy = control.ss([], [], [], [[1.0, 1.0]], inputs=["q[0]", "n[0]"], outputs="q[0]",
                       name="noisy")
    # A block input that nothing provides is an input of the loop ...
    assert closed_loop("bpidgsmc", blocks=[noisy]).input_labels == [
        "d[0]", "d[1]", "omega_z", "n[0]"]
    # ... which simulate does not feed.
    with pytest.raises(ParameterError, match=r"block input = 'n\[0\]'"):
        simulate("bpidgsmc", blocks=[noisy], t_final=0.1, transient=0.05)
    with pytest.raises(ParameterError, match="block name = 'controller'"):
        closed_loop("bpidgsmc", blocks=[control.ss([], [], [], [[1.0]], inputs="q[0]",
                                                   outputs="q[0]", name="controller")])
    with pytest.raises(ParameterError, match=r"update_names\(inputs=\['q\[0\]'\]"):
        closed_loop("bpidgsmc", blocks=[control.tf([1.0], [1.0, 1.0])])
    with pytest.raises(ParameterError, match="engine = 'fast'"):
        simulate("bpidgsmc", blocks=[noisy], engine="fast", t_final=0.1, transient=0.05)
    # A user's controller may read a signal only a block provides.
    est = control.ss([], [], [], [[1.0]], inputs="dq[0]", outputs="v_meas[0]", name="est")
    user = make_user_system(inputs=[*INPUTS[:2], "v_meas[0]", *INPUTS[3:]])
    loop = closed_loop(user, blocks=[est])
    assert "controller.v_meas[0] <- est.v_meas[0]" in str(loop)
    assert loop.output_labels[-1] == "v_meas[0]"  # a new signal keeps its name
    with pytest.raises(ParameterError, match=r"controller input = 'v_meas\[0\]'"):
        closed_loop(user)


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
