"""Long runs, streamed: the metrics on every step whatever is kept (``output_step``).

Expected values: :func:`gyroctl.metrics.compute_metrics` on the full arrays of the
same run (an independent computation of the same definitions), and the run kept at
every step against the run kept every tenth step.
"""

import numpy as np
import pytest

from gyroctl import ParameterError
from gyroctl.laws import ControllerDesign
from gyroctl.metrics import compute_metrics
from gyroctl.readout import Readout
from gyroctl.simulation import SimulationSettings, simulate
from gyroctl.sources import Disturbance


def _pairs(signal, resp, prefix):
    names = (f"{prefix}[0]", f"{prefix}[1]")
    if not all(n in resp.output_labels for n in names):
        return None
    return np.vstack([signal(n) for n in names])


def posthoc(resp, kind, surface_tolerance=1.0):
    """compute_metrics on the response's arrays (every step kept)."""
    design = ControllerDesign(kind=kind)
    gamma_hat = _pairs(resp.signal, resp, "gamma_hat") if design.has_rbf else None
    theta = None
    if kind == "nbpidgsmfc":
        rows = [i for i, n in enumerate(resp.state_labels) if n.startswith("theta_hat")]
        theta = resp.states[rows]
    return compute_metrics(
        resp.time, _pairs(resp.signal, resp, "e"), _pairs(resp.signal, resp, "u"),
        surface=_pairs(resp.signal, resp, "s"),
        gamma=_pairs(resp.signal, resp, "gamma") if gamma_hat is not None else None,
        gamma_hat=gamma_hat, theta_times=resp.time if theta is not None else None,
        theta=theta, transient=resp.settings.transient,
        surface_tolerance=surface_tolerance)


def assert_same_metrics(a, b, rtol):
    assert set(a) == set(b)
    for key in a:
        if a[key] is None or b[key] is None:
            assert a[key] is b[key], key
            continue
        for x, y in zip(a[key], b[key], strict=True):
            if x is None or y is None:
                assert x is y, key
            else:
                assert x == pytest.approx(y, rel=rtol, abs=1e-300), key


@pytest.mark.parametrize("kind", ["bpidgsmc", "nbpidgsmc", "nbpidgsmfc", "pid",
                                  "adaptive_smc"])
def test_streamed_metrics_are_the_definitions(kind):
    # The fast engine sums and compares on every step in the kernel; compute_metrics
    # takes the same definitions on the full arrays. They differ only by the order of
    # the floating-point sums (measured: 5e-15 relative at most).
    resp = simulate(kind, t_final=4.0)
    assert_same_metrics(resp.metrics, posthoc(resp, kind), rtol=1e-12)


def test_streamed_metrics_of_a_diverged_run():
    # An unstable design: the streamed figures are those of the points before the
    # divergence, as compute_metrics gives them on the kept arrays.
    bad = ControllerDesign(kind="bpidgsmc", lambda1=-50.0)
    resp = simulate(bad, t_final=5.0, transient=0.5)
    assert resp.diverged
    assert_same_metrics(resp.metrics, posthoc(resp, "bpidgsmc"), rtol=1e-12)


@pytest.mark.parametrize("engine", ["fast", "python-control"])
def test_output_step_keeps_fewer_points_and_the_same_metrics(engine):
    design = ControllerDesign(kind="nbpidgsmc", boundary_layer=1.0)
    t_final = 2.0 if engine == "fast" else 0.5
    every = simulate(design, t_final=t_final, transient=0.2, engine=engine,
                     readout=Readout(window=0.2))
    tenth = simulate(design, t_final=t_final, transient=0.2, engine=engine,
                     readout=Readout(window=0.2), output_step=1e-2)
    # The metrics are taken on every step either way: the same numbers, bitwise.
    assert tenth.metrics == every.metrics
    # The kept points are every tenth step of the full run, the last included.
    np.testing.assert_array_equal(tenth.time, every.time[::10])
    np.testing.assert_array_equal(tenth.states[:4], every.states[:4, ::10])
    for name in ("u[0]", "s[1]", "gamma_hat[0]", "omega_z_readout", "d[0]"):
        np.testing.assert_array_equal(tenth.signal(name), every.signal(name)[::10])
    assert tenth.controller_states.shape[1] == tenth.time.size


def test_both_engines_agree_at_an_output_step():
    design = ControllerDesign(kind="nbpidgsmc", boundary_layer=1.0)
    kw = dict(t_final=0.5, transient=0.2, output_step=5e-3)
    fast = simulate(design, **kw)
    slow = simulate(design, engine="python-control", **kw)
    np.testing.assert_allclose(fast.states[:4], slow.states[:4], rtol=0, atol=1e-9)
    assert_same_metrics(fast.metrics, slow.metrics, rtol=1e-9)


def test_output_step_must_be_a_multiple_of_the_step(run_cli, tmp_path):
    with pytest.raises(ParameterError, match=r"output_step = 0\.0015"):
        SimulationSettings(output_step=1.5e-3)
    (tmp_path / "bad.toml").write_text("[simulation]\noutput_step = 2.5e-3\n")
    proc = run_cli("simulate", "--config", "bad.toml", "--out", "out")
    assert proc.returncode == 2 and "simulation.output_step" in proc.stderr
    assert not (tmp_path / "out").exists()
    # The default keeps every step; a given output_step keeps fewer.
    assert SimulationSettings().output_every == 1
    assert SimulationSettings(output_step=0.1).output_every == 100


def test_a_long_run_keeps_only_what_it_is_asked(tmp_path):
    # 1e6 steps kept every 1e4: 101 points, the metrics still over every step.
    resp = simulate("bpidgsmc", t_final=1000.0, output_step=10.0, transient=1.0,
                    disturbance=Disturbance(kind="none"))
    assert resp.time.size == 101 and resp.time[-1] == pytest.approx(1000.0)
    assert resp.metrics["rms_error"][0] < 1e-3


def test_segments_do_not_change_a_run(monkeypatch):
    # The engine runs a segment of steps per call, drawing the disturbance a segment
    # at a time; cutting the run at other places gives the same run, bitwise (a
    # sample held for 3 steps straddles the cuts at 1000 steps).
    import gyroctl.engine as engine
    from gyroctl.noise import NoiseModel
    from gyroctl.sampling import Sampling

    design = ControllerDesign(kind="nbpidgsmfc")
    cases = [
        dict(output_step=7e-3, readout=Readout(window=0.5)),
        # Noise (added to the disturbance per step) and a sampled controller with a
        # delay and an observer carry their state across the cuts too.
        dict(output_step=7e-3, readout=Readout(window=0.5),
             noise=NoiseModel(flicker_psd=1e-8, position_psd=1e-10, seed=3),
             sampling=Sampling(sample_time=2e-3, delay=1, measurement="position")),
    ]
    for case in cases:
        kw = dict(t_final=3.0, transient=1.0, disturbance=Disturbance(sample_time=3e-3),
                  **case)
        monkeypatch.setattr(engine, "_SEGMENT", 1 << 16)
        whole = simulate(design, **kw)
        for segment in (1000, 997):  # 997: cuts inside a disturbance sample and a
            monkeypatch.setattr(engine, "_SEGMENT", segment)  # controller sample
            cut = simulate(design, **kw)
            assert cut.metrics == whole.metrics
            np.testing.assert_array_equal(cut.y, whole.y)
            np.testing.assert_array_equal(cut.controller_states, whole.controller_states)


@pytest.mark.parametrize("disturbance", [
    Disturbance(), Disturbance(kind="sinusoid", amplitude=(1.0, 2.0), frequency=(3.0, 4.0)),
    Disturbance(kind="constant", value=(0.5, -1.0)), Disturbance(kind="none")])
def test_a_stream_draws_the_samples_of_one_call(disturbance):
    # numpy's generators draw the same numbers in chunks as in one call: the stream's
    # overlapping ranges join into samples(n, run).
    full = disturbance.samples(1000, 3)
    stream = disturbance.stream(3)
    parts = [stream.get(0, 301), stream.get(300, 601), stream.get(600, 1000)]
    np.testing.assert_array_equal(np.vstack([parts[0][:300], parts[1][:300], parts[2]]),
                                  full)
    np.testing.assert_array_equal(parts[1][0], parts[0][300])  # the overlap is the same


def test_surface_band_is_the_peak_after_the_transient():
    # By hand: |S| peaks at 5 before the transient and at 0.3 / 0.7 after it.
    t = np.linspace(0.0, 2.0, 201)
    s = np.vstack([np.where(t < 1.0, 5.0, 0.3 * np.sin(7 * t) ** 2),
                   np.where(t < 1.0, 5.0, -0.7 * np.cos(3 * t) ** 2)])
    zero = np.zeros((2, t.size))
    m = compute_metrics(t, zero, zero, surface=s, transient=1.0)
    expected = [np.abs(s[0, t >= 1.0]).max(), np.abs(s[1, t >= 1.0]).max()]
    assert m["surface_band"] == expected and m["surface_peak"] == [5.0, 5.0]


def test_run_loop_takes_the_samples_its_docstring_asks():
    # n_steps // steps_per_sample + 1 samples suffice, also when n_steps is not a
    # multiple of steps_per_sample (1000 steps held 3 at a time: 334 samples).
    from gyroctl.engine import run_loop
    from gyroctl.parameters import PAPER_DIMENSIONLESS
    from gyroctl.sources import Reference

    ctrl = ControllerDesign(kind="bpidgsmc").controller()
    raw = run_loop(ctrl, PAPER_DIMENSIONLESS.as_array(), np.zeros(4),
                   Reference().as_array(), np.zeros((1000 // 3 + 1, 2)),
                   steps_per_sample=3, step=1e-3, n_steps=1000)
    assert raw.t.size == 1001 and not raw.diverged
