"""Sampled-data controllers: both engines, the hold and the delay, the converters,
the O(T) quasi-sliding band, and the limit of a sample time equal to the step.

Expected values: the engines against each other; the law evaluated here on the logged
state (the delay); a converter's closed form; the order 1 of a sign-type law's band
under sample-and-hold (Utkin, Guldner and Shi 1999, Ch. 9) and the figures measured
for BPIDGSMC in the issue that asked for it (0.099, 0.214, 0.394, 0.981).
"""

import numpy as np
import pytest

from gyroctl import ParameterError
from gyroctl.engine import _quantise
from gyroctl.laws import ControllerDesign
from gyroctl.readout import Readout
from gyroctl.sampling import Sampling
from gyroctl.simulation import simulate
from gyroctl.sources import Disturbance
from gyroctl.systems import controller_nlsys

NONE = Disturbance(kind="none")


@pytest.mark.parametrize("sampling", [
    Sampling(sample_time=4e-3),
    Sampling(sample_time=3e-3, delay=1, adc_bits=16, dac_bits=14),
    Sampling(sample_time=4e-3, controller_rule="zoh", measurement="position")])
def test_both_engines_agree_on_a_sampled_loop(sampling):
    # The same multi-rate stepping in compiled code and on python-control's systems:
    # the issue asks 1e-9 on a smooth law (measured: equal, bitwise).
    design = ControllerDesign(kind="nbpidgsmc", boundary_layer=1.0)
    kw = dict(sampling=sampling, t_final=0.6, transient=0.3, readout=Readout(window=0.2))
    fast = simulate(design, **kw)
    slow = simulate(design, engine="python-control", **kw)
    np.testing.assert_allclose(fast.states[:4], slow.states[:4], rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.controller_states, slow.controller_states, rtol=0,
                               atol=1e-9)
    np.testing.assert_allclose(fast.signal("omega_z_readout"),
                               slow.signal("omega_z_readout"), rtol=0, atol=1e-9)


def test_the_hold_and_the_delay():
    # LQR sampled every 5 steps with one sample of delay: the u held over sample j is
    # the law's output at sample j - 1, evaluated here on the logged state.
    design = ControllerDesign(kind="lqr")
    resp = simulate(design, sampling=Sampling(sample_time=5e-3, delay=1), t_final=0.2,
                    transient=0.1, disturbance=NONE)
    law = controller_nlsys(design)
    u = np.vstack([resp.signal("u[0]"), resp.signal("u[1]")])
    ref = np.vstack([resp.signal(n) for n in ("qd[0]", "qd[1]", "dqd[0]", "dqd[1]",
                                              "ddqd[0]", "ddqd[1]")])
    for j in range(1, 30):
        k_prev, k = 5 * (j - 1), 5 * j
        inputs = np.concatenate([resp.states[:4, k_prev], ref[:, k_prev]])
        expected = law.output(resp.time[k_prev], resp.controller_states[:, k_prev],
                              inputs)[0:2]
        for step in range(k, k + 5):  # held over the whole sample
            np.testing.assert_allclose(u[:, step], expected, rtol=1e-12, atol=1e-9)
    assert np.all(u[:, 0:5] == 0.0)  # nothing computed yet: u = 0 for the first sample


def test_converters():
    # Mid-tread, saturating: a 3-bit converter over [-1, 1] has steps of 0.25.
    assert _quantise(0.3, 3.0, 1.0) == 0.25
    assert _quantise(-0.13, 3.0, 1.0) == -0.25
    assert _quantise(7.0, 3.0, 1.0) == 1.0
    assert _quantise(0.3, 0.0, 1.0) == 0.3  # 0 bits: no converter
    # A 10-bit ADC on the positions changes the run; 24 bits hardly does.
    base = simulate("lqr", disturbance=NONE, t_final=1.0, transient=0.5,
                    sampling=Sampling())
    coarse = simulate("lqr", disturbance=NONE, t_final=1.0, transient=0.5,
                      sampling=Sampling(adc_bits=10))
    fine = simulate("lqr", disturbance=NONE, t_final=1.0, transient=0.5,
                    sampling=Sampling(adc_bits=24))
    d_coarse = np.abs(coarse.states[:2] - base.states[:2]).max()
    d_fine = np.abs(fine.states[:2] - base.states[:2]).max()
    assert d_coarse > 1e3 * d_fine > 0


def test_the_band_of_hard_switching_grows_as_the_sample_time():
    # BPIDGSMC, boundary_layer = 0, no disturbance: surface_band for holds of 1, 2, 4
    # and 8 steps. Measured in the issue: 0.099, 0.214, 0.394, 0.981 (an order of
    # about 1.1); here 0.103, 0.214, 0.441, 1.05. Theory: order 1.
    bands = []
    times = (1e-3, 2e-3, 4e-3, 8e-3)
    for t_s in times:
        resp = simulate("bpidgsmc", disturbance=NONE, t_final=20.0,
                        sampling=Sampling(sample_time=t_s))
        bands.append(max(resp.metrics["surface_band"]))
    np.testing.assert_allclose(bands, [0.099, 0.214, 0.394, 0.981], rtol=0.15)
    order = np.polyfit(np.log(times), np.log(bands), 1)[0]
    assert 0.9 < order < 1.3


def test_a_sample_time_of_one_step_approaches_the_continuous_loop():
    # Sampling at the step replaces RK4's four law evaluations by one held value and
    # the controller's RK4 by Euler: a first-order difference in h. Measured for LQR:
    # 1.06e-3 at h = 1e-3 and half of it (ratio 2.00) at 5e-4.
    design = ControllerDesign(kind="lqr")
    diffs = []
    for h in (1e-3, 5e-4):
        kw = dict(disturbance=NONE, t_final=2.0, transient=1.0, step=h)
        cont = simulate(design, **kw)
        samp = simulate(design, sampling=Sampling(sample_time=h), **kw)
        diffs.append(np.abs(cont.states[:2] - samp.states[:2]).max())
    assert diffs[0] < 1.5e-3
    assert 1.8 < diffs[0] / diffs[1] < 2.2


def test_sampling_errors_are_named(run_cli, tmp_path):
    with pytest.raises(ParameterError, match="sample_time"):
        Sampling(sample_time=2.5e-3).steps(None, 1e-3)
    with pytest.raises(ParameterError, match="delay"):
        Sampling(delay=2)
    (tmp_path / "s.toml").write_text("[sampling]\nsample_time = 4.5e-3\n")
    proc = run_cli("simulate", "--config", "s.toml", "--out", "out")
    assert proc.returncode == 2 and "sampling.sample_time" in proc.stderr


def test_sample_sweep_study_and_command(run_cli, tmp_path):
    import json

    from gyroctl.config import parse_config
    from gyroctl.studies.sampling import sample_sweep

    config = parse_config({"disturbance": {"kind": "none"},
                           "sampling": {"tracking_target": 1e-4}}, kinds=("bpidgsmc",))
    sweep = sample_sweep(config, ("bpidgsmc",), sample_times=(1e-3, 2e-3, 4e-3, 8e-3),
                         adc_bits=(8,), delays=(1,))
    times = [r for r in sweep.rows if r["sweep"] == "sample_time"]
    # Each row is simulate's own figure for that sample time.
    for r in times:
        resp = simulate("bpidgsmc", disturbance=NONE,
                        sampling=Sampling(sample_time=r["sample_time"],
                                          tracking_target=1e-4))
        assert r["surface_band"] == max(resp.metrics["surface_band"])
        assert r["sample_rate_hz"] == pytest.approx(1000.0 / r["sample_time"])
    s = sweep.summary["bpidgsmc"]
    assert s["hard_switching"] and 0.9 < s["surface_band_order"] < 1.3
    meets = [r["sample_time"] for r in times if r["rms_error"] <= 1e-4]
    assert s["largest_sample_time"] == (max(meets) if meets else None)
    assert [r["sweep"] for r in sweep.rows][-2:] == ["adc_bits", "delay"]

    (tmp_path / "c.toml").write_text('[controller]\nkind = "bpidgsmc"\n'
                                     '[simulation]\nt_final = 3.0\n')
    proc = run_cli("sample-sweep", "--config", "c.toml", "--sample-times", "1e-3,2e-3",
                   "--out", "out", "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert len(report["runs"]) == 2
    for name in ("sweep.csv", "sweep.json", "sweep.md", "sample_sweep.png",
                 "run.json"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    proc = run_cli("sample-sweep", "--sample-times", "1e-3,abc", "--out", "bad")
    assert proc.returncode == 2 and "--sample-times" in proc.stderr
    proc = run_cli("sample-sweep", "--sample-times", "1.5e-3", "--out", "bad")
    assert proc.returncode == 2 and "sample_time" in proc.stderr
    assert not (tmp_path / "bad").exists()


def test_observers_are_the_textbook_gains():
    import scipy.linalg

    from gyroctl import PAPER_DIMENSIONLESS as P
    from gyroctl.sampling import observer_design

    c = np.hstack([np.eye(2), np.zeros((2, 2))])
    t_s = 2e-3
    # Kalman: P from scipy's discrete Riccati solver (independent of control.dlqe);
    # the current-form gain M = P C^T (C P C^T + R)^-1.
    kal = observer_design(Sampling(measurement="position"), P, t_s)
    q, r = Sampling().kalman_weights
    p = scipy.linalg.solve_discrete_are(kal.ad.T, c.T, q * kal.bd @ kal.bd.T,
                                        r * np.eye(2))
    np.testing.assert_allclose(kal.gain, p @ c.T @ np.linalg.inv(c @ p @ c.T + r * np.eye(2)),
                               rtol=1e-6, atol=1e-12)
    # The zoh model: Ad = expm(A T) (closed form of the zero-order hold).
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-P.stiffness, -P.damping_coriolis()]])
    np.testing.assert_allclose(kal.ad, scipy.linalg.expm(a * t_s), rtol=1e-12, atol=1e-14)
    # Luenberger: the predictor's poles Ad - Ad M C are exp(s T).
    smp = Sampling(measurement="position", observer="luenberger")
    lue = observer_design(smp, P, t_s)
    poles = np.linalg.eigvals(lue.ad - lue.ad @ lue.gain @ c)
    np.testing.assert_allclose(np.sort(poles.real), np.sort(np.exp(np.array(
        smp.observer_poles) * t_s)), rtol=1e-9)
    # Differentiator: alpha = 1 - exp(-w_f T).
    dif = observer_design(Sampling(measurement="position", observer="differentiator"), P, t_s)
    assert dif.alpha == pytest.approx(1 - np.exp(-300.0 * t_s), rel=1e-15)
    assert observer_design(Sampling(), P, t_s).mode == 0


@pytest.mark.parametrize("observer", ["kalman", "luenberger", "differentiator"])
def test_position_only_loops_on_both_engines(observer):
    smp = Sampling(sample_time=2e-3, measurement="position", observer=observer,
                   adc_bits=16, delay=1)
    design = ControllerDesign(kind="nbpidgsmc", boundary_layer=1.0)
    fast = simulate(design, sampling=smp, t_final=0.6, transient=0.3)
    slow = simulate(design, sampling=smp, t_final=0.6, transient=0.3,
                    engine="python-control")
    # The same gain and arithmetic: measured 8e-14.
    np.testing.assert_allclose(fast.states[:4], slow.states[:4], rtol=0, atol=1e-9)


def test_an_observer_tracks_about_as_well_as_the_full_state():
    # BPIDGSMC sampled every 2 steps, no disturbance: with positions only and a Kalman
    # filter the rms error is within 10 % of the full-state one (measured 0.96);
    # a filtered differentiator is worse (measured 9.5 times).
    full = simulate("bpidgsmc", disturbance=NONE, sampling=Sampling(sample_time=2e-3))
    kal = simulate("bpidgsmc", disturbance=NONE, sampling=Sampling(
        sample_time=2e-3, measurement="position"))
    dif = simulate("bpidgsmc", disturbance=NONE, sampling=Sampling(
        sample_time=2e-3, measurement="position", observer="differentiator"))
    ratio = max(kal.metrics["rms_error"]) / max(full.metrics["rms_error"])
    assert 0.9 < ratio < 1.1
    assert max(dif.metrics["rms_error"]) > 3 * max(kal.metrics["rms_error"])


@pytest.mark.parametrize("sampling", [
    Sampling(sample_time=5e-3), Sampling(sample_time=5e-3, delay=1),
    Sampling(sample_time=5e-3, measurement="position"),
    Sampling(sample_time=5e-3, measurement="position", observer="differentiator",
             delay=1)])
def test_the_linear_sampled_loop_is_the_engines_loop(sampling):
    # LQR is linear and its feedforward vanishes on a zero reference: the engine's
    # sampled run from x0 is the discrete closed loop's free response, to RK4's
    # accuracy against the exact zoh (measured 9e-11 on 0.1).
    from gyroctl.analysis.sampled import sampled_loop
    from gyroctl.sources import Reference

    design = ControllerDesign(kind="lqr")
    x0 = np.array([0.1, -0.05, 0.0, 0.0])
    loop = sampled_loop(design, sampling)
    resp = simulate(design, reference=Reference(amplitude=(0.0, 0.0)), disturbance=NONE,
                    sampling=sampling, x0=tuple(x0), t_final=0.5, transient=0.2)
    z = np.zeros(loop.closed_loop.A.shape[0])
    z[0:4] = x0
    if sampling.measurement == "position":  # the estimator's initial state
        z[4:6] = x0[0:2] if sampling.observer == "kalman" else 0.0
        if sampling.observer == "differentiator":
            z[6:8] = x0[0:2]
    free = [z[0:2].copy()]
    for _ in range(100):
        z = loop.closed_loop.A @ z
        free.append(z[0:2].copy())
    np.testing.assert_allclose(np.array(free).T, resp.states[0:2, ::5][:, :101], rtol=0,
                               atol=1e-9)


def test_sampled_margins_approach_the_continuous_ones():
    from gyroctl.analysis import analyze_loop, linear_loop
    from gyroctl.analysis.sampled import analyze_sampled_loop, sampled_loop

    design = ControllerDesign(kind="bpidgsmc", boundary_layer=1.0)
    continuous = analyze_loop(linear_loop(design)).disk.alpha
    margins = [analyze_sampled_loop(sampled_loop(design, Sampling(sample_time=t)))
               ["disk_margin"] for t in (1e-4, 1e-3, 4e-3)]
    # T -> 0: within 0.5 % at 1e-4 (measured 0.3 %); the hold costs margin as T grows.
    assert margins[0] == pytest.approx(continuous, rel=5e-3)
    assert margins[0] > margins[1] > margins[2]
    # A sample of delay costs more; an observer (an LQG loop) costs some.
    delayed = analyze_sampled_loop(sampled_loop(design, Sampling(sample_time=4e-3, delay=1)))
    assert delayed["disk_margin"] < 0.5 * margins[2]
    observed = analyze_sampled_loop(sampled_loop(design, Sampling(
        sample_time=1e-3, measurement="position")))
    assert observed["disk_margin"] < margins[1]
    # Forward Euler of PID's derivative filter (pole -500) at T = 4e-3 sits on the
    # unit circle, |1 - 500 T| = 1: not stable.
    pid = analyze_sampled_loop(sampled_loop("pid", Sampling(sample_time=4e-3)))
    assert not pid["stable"] and pid["disk_margin"] is None


def test_the_zoh_rule_is_the_zero_order_hold_equivalent():
    # controller_rule = "zoh": the controller's equations integrated by RK4 on held
    # inputs converge to its exact zoh discretisation (control.sample_system 'zoh')
    # at fourth order in h (measured 1.1e-6 at h = 5e-4, 6.3e-8 at 2.5e-4: PID's
    # derivative filter, pole -500, is the stiff part); forward Euler is another loop.
    from gyroctl.analysis.sampled import sampled_loop
    from gyroctl.sources import Reference

    design = ControllerDesign(kind="pid")
    x0 = np.array([0.1, -0.05, 0.0, 0.0])
    zoh = Sampling(sample_time=2e-3, controller_rule="zoh")
    loop = sampled_loop(design, zoh)
    errors, runs = [], {}
    for h in (5e-4, 2.5e-4):
        resp = simulate(design, reference=Reference(amplitude=(0.0, 0.0)),
                        disturbance=NONE, sampling=zoh, x0=tuple(x0), t_final=0.4,
                        transient=0.2, step=h)
        z = np.zeros(loop.closed_loop.A.shape[0])
        z[0:4] = x0
        free = [z[0:2].copy()]
        for _ in range(200):
            z = loop.closed_loop.A @ z
            free.append(z[0:2].copy())
        every = round(2e-3 / h)
        errors.append(np.abs(np.array(free).T - resp.states[0:2, ::every][:, :201]).max())
        runs[h] = resp
    assert errors[1] < 2e-7 and errors[0] / errors[1] > 12
    euler = simulate(design, reference=Reference(amplitude=(0.0, 0.0)), disturbance=NONE,
                     sampling=Sampling(sample_time=2e-3), x0=tuple(x0), t_final=0.4,
                     transient=0.2, step=2.5e-4)
    assert np.abs(euler.states[0:2] - runs[2.5e-4].states[0:2]).max() > 1e-3
