"""The rate as a signal: profiles, both engines, the design rate, adaptive SMC's estimate.

Expected values: the profiles' closed forms (and numpy's ``interp`` for a table), an
independent ``solve_ivp`` of Eq. (4) with a time-varying rate, the two engines against
each other, and the targets of the issue that introduced the estimator (within 1 % of
the true rate from t = 50, for constant rates in [0.02, 0.2]).
"""

import csv
import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gyroctl import PAPER_DIMENSIONLESS, ParameterError
from gyroctl.laws import Controller, ControllerDesign
from gyroctl.simulation import simulate
from gyroctl.sources import Disturbance, RateProfile

NONE = Disturbance(kind="none")
P = PAPER_DIMENSIONLESS


def with_rate(omega_z):
    return dataclasses.replace(P, omega_z=omega_z)


def test_profiles_are_their_closed_forms(tmp_path):
    t = np.linspace(0.0, 40.0, 401)
    base = 0.1
    # Closed forms of the [rate] kinds (docs: RateProfile).
    step = RateProfile(kind="step", amplitude=0.05, start=25.0).evaluate(t, base)
    np.testing.assert_allclose(step, np.where(t >= 25.0, 0.15, 0.1), rtol=0, atol=1e-15)
    sine = RateProfile(kind="sinusoid", amplitude=0.03, frequency=0.4, phase=0.2)
    np.testing.assert_allclose(sine.evaluate(t, base), base + 0.03 * np.sin(0.4 * t + 0.2),
                               rtol=0, atol=1e-15)
    ramp = RateProfile(kind="ramp", slope=2e-3, start=10.0).evaluate(t, base)
    np.testing.assert_allclose(ramp, base + 2e-3 * np.maximum(t - 10.0, 0.0), rtol=0,
                               atol=1e-15)
    assert np.all(RateProfile().evaluate(t, base) == base)
    # A table: numpy's interp (linear, held beyond the ends), with a header row.
    path = tmp_path / "rate.csv"
    times, values = [2.0, 5.0, 7.5, 30.0], [0.0, 0.2, 0.05, 0.1]
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["t", "omega_z"])
        writer.writerows(zip(times, values, strict=True))
    table = RateProfile(kind="table", file=str(path)).evaluate(t, base)
    np.testing.assert_allclose(table, np.interp(t, times, values), rtol=0, atol=1e-15)


@pytest.mark.parametrize("rows, reason", [
    ("t,omega_z\n0,0.1\n", "at least 2 rows"),
    ("0,0.1\n2,0.2\n1,0.3\n", "row 3 of the data"),
    ("0,0.1\n1,abc\n", "row 2: 1,abc"),
    ("0,0.1\n1,nan\n", "finite"),
])
def test_bad_tables_name_the_file_and_the_row(tmp_path, rows, reason):
    path = tmp_path / "rate.csv"
    path.write_text(rows)
    with pytest.raises(ParameterError, match="file = ") as info:
        RateProfile(kind="table", file=str(path))
    assert reason in str(info.value)
    with pytest.raises(ParameterError, match="readable CSV"):
        RateProfile(kind="table", file=str(tmp_path / "missing.csv"))


def _zero_law(t, xc, y, r, p, dxc, u, out):
    u[0] = 0.0
    u[1] = 0.0


def test_the_plant_sees_the_time_varying_rate():
    # Free plant (u = 0) from q = [1, 0]: the Coriolis term -2 Omega(t) q' drives the
    # sense axis. Independent: solve_ivp of Eq. (4) with omega_z(t) written here.
    rate = RateProfile(kind="sinusoid", amplitude=0.5, frequency=3.0)
    free = Controller("free", _zero_law, np.zeros(0), np.zeros(0))
    x0 = (1.0, 0.0, 0.0, 0.0)
    k, d = P.stiffness, P.damping

    def rhs(t, x):
        wz = P.omega_z + 0.5 * np.sin(3.0 * t)
        dq = x[2:4]
        coriolis = 2.0 * wz * np.array([-dq[1], dq[0]])
        return np.concatenate([dq, -(d @ dq) - coriolis - k @ x[0:2]])

    errors = []
    for h in (1e-3, 5e-4):
        resp = simulate(free, rate=rate, disturbance=NONE, t_final=2.0, transient=1.0,
                        x0=x0, step=h)
        sol = solve_ivp(rhs, (0.0, 2.0), x0, t_eval=resp.time, rtol=1e-12, atol=1e-13,
                        method="DOP853")
        errors.append(np.abs(resp.states[:4] - sol.y).max())
    # RK4's global error on modes near 19 and 23 rad per unit: 1.1e-6 at h = 1e-3
    # (measured), and fourth order: halving h divides it by 2^4 = 16 (measured 16.0).
    # A rate held over each step would make the method first order (ratio 2).
    assert errors[0] < 2e-6
    assert 14.0 < errors[0] / errors[1] < 18.0
    still = simulate(free, disturbance=NONE, t_final=2.0, transient=1.0, x0=x0, step=5e-4)
    assert np.abs(still.states[1] - sol.y[1]).max() > 1e-2  # the rate matters here
    np.testing.assert_allclose(resp.signal("omega_z"), rate.evaluate(resp.time, P.omega_z),
                               rtol=0, atol=0)


@pytest.mark.parametrize("kind", ["nbpidgsmc", "adaptive_smc"])
def test_both_engines_agree_on_a_time_varying_rate(kind, tmp_path):
    # The same RK4 with the rate evaluated at every stage: the issue asks 1e-9.
    path = tmp_path / "rate.csv"
    path.write_text("0,0.1\n0.7,0.3\n1.2,-0.1\n3,0.1\n")
    design = ControllerDesign(kind=kind, boundary_layer=1.0)
    for rate in (RateProfile(kind="sinusoid", amplitude=0.05, frequency=2.0),
                 RateProfile(kind="table", file=str(path))):
        fast = simulate(design, rate=rate, t_final=1.5, transient=1.0)
        slow = simulate(design, rate=rate, t_final=1.5, transient=1.0,
                        engine="python-control")
        np.testing.assert_allclose(fast.states[:4], slow.states[:4], rtol=0, atol=1e-9)
        np.testing.assert_allclose(fast.controller_states, slow.controller_states, rtol=1e-9,
                                   atol=1e-9)


def test_the_design_rate_rule():
    sine = RateProfile(kind="sinusoid", amplitude=0.05)
    design = ControllerDesign(kind="bpidgsmc")
    # The paper's assumption: the true constant rate (the model's own omega_z) ...
    assert design.for_rate(RateProfile()).nominal(with_rate(0.13)).omega_z == 0.13
    # ... but 0 under a non-constant profile, where the controller cannot know it.
    assert design.for_rate(sine).nominal(P).omega_z == 0.0
    given = ControllerDesign(kind="bpidgsmc", design_rate=0.07)
    assert given.for_rate(sine).nominal(P).omega_z == 0.07
    assert given.nominal(P).omega_z == 0.07
    # simulate applies the rule: the same run as design_rate = 0 given explicitly.
    a = simulate("bpidgsmc", rate=sine, t_final=1.5, transient=1.0)
    b = simulate(ControllerDesign(kind="bpidgsmc", design_rate=0.0), rate=sine,
                 t_final=1.5, transient=1.0)
    c = simulate(ControllerDesign(kind="bpidgsmc", design_rate=0.1), rate=sine,
                 t_final=1.5, transient=1.0)
    np.testing.assert_array_equal(a.states, b.states)
    assert np.abs(a.states[:2] - c.states[:2]).max() > 1e-6
    # adaptive_smc uses no rate from its model: the key is refused.
    with pytest.raises(ParameterError, match="design_rate"):
        ControllerDesign(kind="adaptive_smc", design_rate=0.1)


@pytest.mark.parametrize("omega_z", [0.02, 0.05, 0.1, 0.2])
def test_adaptive_smc_estimates_the_rate_within_one_percent(omega_z):
    # The target: from omega_z_hat(0) = 0, on the paper's reference, no disturbance,
    # within 1 % of the true rate from t = 50 to the end (measured: 6e-4 relative at
    # 0.02, 6e-5 at 0.2).
    resp = simulate("adaptive_smc", plant=with_rate(omega_z), disturbance=NONE,
                    t_final=100.0)
    est = resp.signal("omega_z_hat")
    assert est[0] == 0.0
    late = resp.time >= 50.0
    assert np.abs(est[late] - omega_z).max() <= 0.01 * omega_z
    assert max(resp.metrics["rms_error"]) < 1e-4  # it tracks while it learns


def test_adaptive_smc_follows_a_slow_sinusoidal_rate():
    # A forgetting estimator lags a ramp-like rate by about slope / beta0: here
    # 0.05 * 0.05 / 0.5 = 5e-3 (measured 6.3e-3); 1.5 times that bounds it.
    rate = RateProfile(kind="sinusoid", amplitude=0.05, frequency=0.05)
    resp = simulate("adaptive_smc", rate=rate, disturbance=NONE, t_final=100.0)
    late = resp.time >= 50.0
    err = np.abs(resp.signal("omega_z_hat") - resp.signal("omega_z"))[late]
    lag = 0.05 * 0.05 / ControllerDesign(kind="adaptive_smc").forgetting
    assert err.max() <= 1.5 * lag
    # Without forgetting the estimate averages: it cannot follow (error > 2x as large).
    frozen = simulate(ControllerDesign(kind="adaptive_smc", forgetting=0.0), rate=rate,
                      disturbance=NONE, t_final=100.0)
    err0 = np.abs(frozen.signal("omega_z_hat") - frozen.signal("omega_z"))[late]
    assert err0.max() > 2 * err.max()


def test_adaptive_smc_keeps_p_symmetric_and_positive():
    # P' = beta P - P W^T W P keeps P symmetric (same products for (i, j) and (j, i))
    # and positive definite, with ||P||_F at most the bound k0 = covariance_bound.
    design = ControllerDesign(kind="adaptive_smc")
    resp = simulate(design, disturbance=NONE, t_final=20.0)
    n = 7
    p_final = resp.controller_states[n:n + n * n, -1].reshape(n, n)
    np.testing.assert_array_equal(p_final, p_final.T)
    assert np.linalg.eigvalsh(p_final).min() > 0
    assert math.sqrt((p_final**2).sum()) <= design.covariance_bound


def test_rate_config_and_trajectory_csv(run_cli, tmp_path):
    (tmp_path / "rate.csv").write_text("t,omega_z\n0,0.05\n10,0.15\n")
    (tmp_path / "run.toml").write_text(
        '[controller]\nkind = "adaptive_smc"\n[disturbance]\nkind = "none"\n'
        '[rate]\nkind = "table"\nfile = "rate.csv"\n[simulation]\nt_final = 2.0\n')
    proc = run_cli("simulate", "--config", "run.toml", "--out", "out")
    assert proc.returncode == 0, proc.stderr
    with (tmp_path / "out" / "trajectory.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    # The estimate's column starts at 0; the true rate's follows the table (relative to
    # the config file): 0.05 + 0.01 t.
    assert float(rows[0]["omega_z_hat"]) == 0.0
    assert float(rows[-1]["omega_z"]) == pytest.approx(0.05 + 0.01 * 2.0, abs=1e-12)
    # A key the rate kind does not use, and a table without a file: exit 2, named.
    (tmp_path / "bad.toml").write_text('[rate]\nkind = "constant"\nslope = 0.1\n')
    proc = run_cli("simulate", "--config", "bad.toml", "--out", "o2")
    assert proc.returncode == 2 and "rate.slope" in proc.stderr
    (tmp_path / "bad2.toml").write_text('[rate]\nkind = "table"\n')
    proc = run_cli("simulate", "--config", "bad2.toml", "--out", "o3")
    assert proc.returncode == 2 and "rate.file" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr


KINDS = ("bpidgsmc", "nbpidgsmc", "nbpidgsmfc", "pid", "smc", "lqr", "adaptive_smc")


@pytest.mark.parametrize("kind", KINDS)
def test_the_readout_reads_the_rate_under_every_kind(kind):
    from gyroctl.readout import Readout

    # No disturbance: Eq. (4) over each step, with the means the integrator applied,
    # holds to rounding, so the readout is the true rate whatever the law does within
    # a step (measured: 2e-15 off at most, after the first window).
    resp = simulate(kind, disturbance=NONE, t_final=25.0, readout=Readout())
    est = resp.signal("omega_z_readout")
    assert est[0] == 0.0
    late = resp.time >= 15.0
    assert np.abs(est[late] - P.omega_z).max() < 1e-12


def test_readout_noise_is_the_least_squares_variance():
    from gyroctl.readout import Readout

    # A white disturbance of std sigma held per step enters each step's equation as
    # d_k, so a window's estimate has the variance sigma^2 / sum |phi_k|^2 (ordinary
    # least squares). Normalised by it, the errors of 100 disjoint windows have unit
    # standard deviation: within [0.8, 1.2], about 3 standard errors of a
    # 100-sample std (1 / sqrt(200) = 0.07).
    sigma, window = 10.0, 1.0
    resp = simulate("lqr", disturbance=Disturbance(std=(sigma, sigma)), t_final=101.0,
                    readout=Readout(window=window))
    h = resp.settings.step
    dq = resp.states[2:4]
    dq_mean = 0.5 * (dq[:, 1:] + dq[:, :-1])
    phi2 = 4.0 * (dq_mean**2).sum(axis=0)
    width = round(window / h)
    ends = np.arange(1, 101) * width + width  # windows [end - width, end), after t = 1
    z = [(resp.signal("omega_z_readout")[k] - P.omega_z) * math.sqrt(phi2[k - width:k].sum())
         / sigma for k in ends]
    assert 0.8 < np.std(z) < 1.2
    assert abs(np.mean(z)) < 3 * 0.1  # unbiased: 3 standard errors of the mean


def test_the_readout_on_both_engines_and_only_when_asked():
    from gyroctl.readout import Readout

    design = ControllerDesign(kind="bpidgsmc", boundary_layer=1.0)
    rate = RateProfile(kind="step", amplitude=0.1, start=0.5)
    a = simulate(design, t_final=1.5, transient=1.0, readout=Readout(window=0.5), rate=rate)
    b = simulate(design, t_final=1.5, transient=1.0, readout=Readout(window=0.5), rate=rate,
                 engine="python-control")
    # The same applied control (the RK4 mean of the stages) on both: rounding.
    np.testing.assert_allclose(a.signal("omega_z_readout"), b.signal("omega_z_readout"),
                               rtol=0, atol=1e-12)
    assert "omega_z_readout" not in simulate(design, t_final=1.5, transient=1.0).output_labels


def test_readout_table_switches_it_on(run_cli, tmp_path):
    (tmp_path / "r.toml").write_text('[readout]\n[simulation]\nt_final = 2.0\n')
    proc = run_cli("simulate", "--config", "r.toml", "--out", "out")
    assert proc.returncode == 0, proc.stderr
    header = (tmp_path / "out" / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert "omega_z_readout" in header
    proc = run_cli("simulate", "--config", "r.toml", "--out", "out2")
    from gyroctl.config import load_config, to_toml

    text = to_toml(load_config(tmp_path / "r.toml"))
    assert "[readout]" in text  # written back: its presence is the setting
    assert "[readout]" not in to_toml(load_config())
