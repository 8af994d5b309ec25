"""Noise: the thermomechanical force, the flicker drift, measurement noise, the streams.

Expected values: the fluctuation-dissipation PSD 4 k_B T D (Callen and Welton 1951)
in the paper's units, the held-sample variance S / (2 h) of a one-sided density, the
flicker's flat Allan deviation sqrt(2 ln 2 h_-1) (IEEE Std 952, Annex C), and the two
engines against each other.
"""

import dataclasses
import math

import numpy as np
import pytest

from gyroctl import PAPER_DIMENSIONLESS, PAPER_PARAMETERS, ParameterError, as_dimensionless
from gyroctl.allan import allan_deviation
from gyroctl.laws import ControllerDesign
from gyroctl.noise import BOLTZMANN, NoiseModel, thermomechanical_psd
from gyroctl.simulation import simulate
from gyroctl.sources import Disturbance

PHYSICAL = as_dimensionless(PAPER_PARAMETERS)
NONE = Disturbance(kind="none")


def test_thermomechanical_psd_is_four_kt_d_in_the_papers_units():
    # 4 k_B T D [N^2/Hz] over (force unit)^2 per (1/time unit): (m w0^2 q0)^2 / w0.
    # By hand for d_xx = 1.8e-6 N s/m (Sec. IV), m = 1.8e-7 kg, w0 = 1e3, q0 = 1e-6.
    s = thermomechanical_psd(PHYSICAL, 300.0)
    expected = 4 * 1.380649e-23 * 300.0 * 1.8e-6 / ((1.8e-7 * 1e6 * 1e-6) ** 2 / 1e3)
    assert s[0, 0] == pytest.approx(expected, rel=1e-12)
    assert s[0, 1] == pytest.approx(expected * 0.2, rel=1e-12)  # d_xy / d_xx = 0.2
    assert BOLTZMANN == 1.380649e-23  # SI, exact
    unscaled = dataclasses.replace(PAPER_DIMENSIONLESS, scales=None)
    with pytest.raises(ParameterError, match=r"noise\.thermomechanical"):
        thermomechanical_psd(unscaled)
    # On by default for a physical device (known scales) only.
    assert NoiseModel().thermomechanical_on(PHYSICAL)
    assert not NoiseModel().thermomechanical_on(unscaled)


def test_held_samples_have_variance_s_over_2h():
    # A one-sided density S held for h: covariance S / (2 h). 4e5 samples estimate a
    # variance to 1 / sqrt(2e5) = 0.22 % (one standard error); 5 of them bound it.
    h, n = 1e-3, 400_000
    stream = NoiseModel(position_psd=2e-9, velocity_psd=3e-7).stream(PHYSICAL, h, n)
    x = stream.get(0, n)
    cov = np.cov(x[:, 0:2].T)
    expected = thermomechanical_psd(PHYSICAL) / (2 * h)
    np.testing.assert_allclose(cov, expected, rtol=5 * 0.0023 * 2)
    np.testing.assert_allclose(x[:, 3:7].var(axis=0), [1e-6, 1e-6, 1.5e-4, 1.5e-4],
                               rtol=5 * 0.0023)
    assert np.all(x[:, 2] == 0.0)  # no flicker asked


def test_the_flicker_drift_has_a_flat_allan_deviation():
    # h_-1 / f gives sigma(tau) = sqrt(2 ln 2 h_-1) at every tau inside the band of
    # the Gauss-Markov bank; 20 % holds the points with at least 100 clusters.
    h, n, level = 1e-3, 2_000_000, 1e-10
    drift = NoiseModel(flicker_psd=level, thermomechanical=False).stream(
        PHYSICAL, h, n).get(0, n)[:, 2]
    taus, adev = allan_deviation(drift, h)
    mid = (taus >= 4 * h) & (n * h / taus >= 100)
    np.testing.assert_allclose(adev[mid], math.sqrt(2 * math.log(2) * level), rtol=0.2)


def test_streams_join_and_runs_differ():
    model = NoiseModel(flicker_psd=1e-10, velocity_psd=1e-6)
    a = model.stream(PHYSICAL, 1e-3, 10_000, run=2)
    parts = np.vstack([a.get(0, 5000)[:4999], a.get(4999, 10_000)])
    np.testing.assert_array_equal(parts, model.stream(PHYSICAL, 1e-3, 10_000, 2).get(0, 10_000))
    other = model.stream(PHYSICAL, 1e-3, 10_000, run=3).get(0, 10)
    assert not np.array_equal(other, parts[:10])


def test_both_engines_agree_with_noise():
    design = ControllerDesign(kind="nbpidgsmc", boundary_layer=1.0)
    noise = NoiseModel(flicker_psd=1e-8)
    kw = dict(plant=PHYSICAL, noise=noise, disturbance=NONE, t_final=0.6, transient=0.3)
    fast = simulate(design, **kw)
    slow = simulate(design, engine="python-control", **kw)
    np.testing.assert_allclose(fast.states[:4], slow.states[:4], rtol=0, atol=1e-12)
    # The force noise is in the total force d.
    assert fast.signal("d[0]").std() > 0
    with pytest.raises(ParameterError, match=r"noise\.position_psd"):
        simulate(design, engine="python-control", noise=NoiseModel(position_psd=1e-9),
                 plant=PHYSICAL, t_final=0.1, transient=0.05)


def test_measurement_noise_reaches_the_controller_only():
    # Position noise enters the law's input: the control changes; the plant's true
    # state is what the error metrics use.
    quiet = simulate("lqr", disturbance=NONE, t_final=2.0)
    noisy = simulate("lqr", disturbance=NONE, t_final=2.0,
                     noise=NoiseModel(position_psd=1e-6, thermomechanical=False))
    assert noisy.metrics["chattering_index"][0] > 5 * quiet.metrics["chattering_index"][0]
    # The same seed, the same noise; another seed, another.
    again = simulate("lqr", disturbance=NONE, t_final=2.0,
                     noise=NoiseModel(position_psd=1e-6, thermomechanical=False))
    np.testing.assert_array_equal(again.states, noisy.states)
    other = simulate("lqr", disturbance=NONE, t_final=2.0,
                     noise=NoiseModel(position_psd=1e-6, thermomechanical=False, seed=1))
    assert not np.array_equal(other.states, noisy.states)
    assert dataclasses.is_dataclass(NoiseModel())


def test_noise_table_switches_noise_on_in_the_config(run_cli, tmp_path):
    # [noise] present: the run is noisy (here by the Brownian force of the physical
    # device); a dimensionless device cannot have it, and says so (exit 2).
    (tmp_path / "n.toml").write_text('[disturbance]\nkind = "none"\n[noise]\n'
                                     '[simulation]\nt_final = 1.0\ntransient = 0.5\n')
    assert run_cli("simulate", "--config", "n.toml", "--out", "a").returncode == 0
    (tmp_path / "q.toml").write_text('[disturbance]\nkind = "none"\n'
                                     '[simulation]\nt_final = 1.0\ntransient = 0.5\n')
    assert run_cli("simulate", "--config", "q.toml", "--out", "b").returncode == 0
    noisy = (tmp_path / "a" / "trajectory.csv").read_text().splitlines()[5]
    quiet = (tmp_path / "b" / "trajectory.csv").read_text().splitlines()[5]
    assert noisy != quiet
    (tmp_path / "d.toml").write_text("[gyroscope.dimensionless]\n[noise]\n"
                                     "thermomechanical = true\n")
    proc = run_cli("simulate", "--config", "d.toml", "--out", "c")
    assert proc.returncode == 2 and "noise.thermomechanical" in proc.stderr
