"""Batches: the same run alone and in a batch, per-run variation, trajectories."""

import numpy as np
import pytest

from gyroctl.batch import simulate_batch
from gyroctl.errors import ParameterError
from gyroctl.laws import ControllerDesign
from gyroctl.parameters import PAPER_DIMENSIONLESS
from gyroctl.simulation import SimulationSettings, simulate
from gyroctl.sources import Disturbance

# Most runs here are short: they check trajectories, not the steady-state metrics, so
# the warning that t_final <= transient leaves those null is expected (its own test is
# test_short_horizon_warns_and_nulls_the_steady_state_metrics).
pytestmark = pytest.mark.filterwarnings("ignore:t_final = .* <= transient:UserWarning")

SHORT = SimulationSettings(t_final=2.0)


def test_run_alone_equals_run_in_batch_whatever_the_workers():
    design = ControllerDesign(kind="nbpidgsmfc")
    # Independent reference: the single-run path with the same run index.
    alone = [simulate(design, settings=SHORT, run=i).metrics for i in range(4)]
    for workers in (1, 2):
        batch = simulate_batch(design, 4, settings=SHORT, workers=workers)
        for i in range(4):
            for key in ("rms_error", "chattering_index", "theta_drift", "surface_peak"):
                # Same arithmetic in the same order: identical to the last bit.
                assert batch.metrics[i][key] == alone[i][key], (workers, i, key)
    assert not np.any(batch.diverged)


def test_runs_differ_in_seed_plant_gain_and_initial_state():
    design = ControllerDesign(kind="bpidgsmc")
    plants = [PAPER_DIMENSIONLESS, PAPER_DIMENSIONLESS.replace(omega_x_sq=400.0)]
    designs = [design, design.replace(rho=50.0)]
    x0s = np.array([[0.0, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0]])
    batch = simulate_batch(designs, 2, plants=plants, x0s=x0s, settings=SHORT)
    # Each run equals the single run with the same plant, gains, initial state and run index.
    for i in range(2):
        alone = simulate(designs[i], plant=plants[i], x0=x0s[i], settings=SHORT, run=i)
        assert batch.metrics[i]["rms_error"] == alone.metrics["rms_error"]
    assert batch.metrics[0]["rms_error"] != batch.metrics[1]["rms_error"]


def test_metric_array_and_trajectories():
    batch = simulate_batch(ControllerDesign(kind="bpidgsmc"), 3, settings=SHORT,
                           trajectories=True, decimate=100,
                           disturbance=Disturbance(kind="gaussian", seed=7))
    rms = batch.metric("rms_error")
    assert rms.shape == (3, 2) and np.all(np.isfinite(rms))
    assert np.all(np.isnan(batch.metric("theta_drift")))  # no fuzzy parameters
    # 2.0 / 1e-3 = 2000 steps; every 100th kept, ends included: 21 points.
    assert batch.time.shape == (21,)
    assert batch.trajectories["e"].shape == (3, 2, 21)
    # The kept error at t = 0 is q(0) - qd(0) = 0 (zero state, qd(0) = sin(0)).
    np.testing.assert_array_equal(batch.trajectories["e"][:, :, 0], 0.0)
    with pytest.raises(KeyError):
        batch.metric("nope")


def test_divergence_is_recorded_per_run():
    good = ControllerDesign(kind="bpidgsmc")
    bad = good.replace(lambda1=-300.0)
    batch = simulate_batch([good, bad], 2, settings=SimulationSettings(t_final=5.0))
    assert list(batch.diverged) == [False, True]
    assert batch.messages[0] == "completed"
    assert "diverged at t = " in batch.messages[1]


def test_bad_arguments_name_the_field():
    with pytest.raises(ParameterError, match="n_runs"):
        simulate_batch(ControllerDesign(), 0)
    with pytest.raises(ParameterError, match="plants"):
        simulate_batch(ControllerDesign(), 3, plants=[PAPER_DIMENSIONLESS] * 2)
    with pytest.raises(ParameterError, match="x0s"):
        simulate_batch(ControllerDesign(), 2, x0s=np.zeros((3, 4)))


def test_a_batch_takes_noise_and_sampling_as_simulate_does():
    # Run i of a batch with [noise] and [sampling] is simulate(..., run=i) with them:
    # both go through the one engine dispatch (gyroctl.simulation.run_engine).
    from gyroctl import PAPER_PARAMETERS, as_dimensionless
    from gyroctl.noise import NoiseModel
    from gyroctl.sampling import Sampling
    from gyroctl.simulation import simulate

    plant = as_dimensionless(PAPER_PARAMETERS)
    kw = dict(settings=SimulationSettings(t_final=1.0, transient=0.5),
              noise=NoiseModel(flicker_psd=1e-8, velocity_psd=1e-6),
              sampling=Sampling(sample_time=2e-3, delay=1))
    batch = simulate_batch("bpidgsmc", 2, plants=plant, **kw)
    for i in range(2):
        alone = simulate("bpidgsmc", plant=plant, run=i, **kw)
        assert batch.metrics[i] == alone.metrics
    assert batch.metrics[0] != batch.metrics[1]  # each run its own noise stream
