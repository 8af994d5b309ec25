"""gyroctl rate: the rate sensor's datasheet on short records.

Expected values: the scale factor 1 of an exact readout, the -3 dB point of a moving
average of the readout's window (|sin(x)/x| = 1/sqrt(2)), the single-axis closed form
of the thermomechanical ARW, sqrt(4 k_B T d) / (2 m A omega), and the issue's
criterion: the simulated ARW within a factor 1.5 of the predicted one.
"""

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from gyroctl import PAPER_PARAMETERS, as_dimensionless
from gyroctl.config import parse_config
from gyroctl.noise import thermomechanical_psd
from gyroctl.sources import Reference
from gyroctl.studies.rate import DATASHEET_KEYS, DEG, datasheet, predicted_arw

SHORT = {"record": 3000.0, "model_record": 1e5, "sweep_points": 3,
         "bandwidth_frequencies": [0.15, 0.5, 8.0]}


def test_predicted_arw_is_the_closed_form_for_one_driven_axis():
    # With only the drive axis moving (A_y = 0) the least-squares readout is the
    # demodulation of the sense axis: N = sqrt(4 k_B T d) / (2 m A omega).
    plant = as_dimensionless(PAPER_PARAMETERS)
    s = thermomechanical_psd(plant)
    n = predicted_arw(s, Reference(amplitude=(1.0, 0.0)))
    sc = plant.scales
    d = plant.d_yy * sc.mass * sc.omega0
    closed = (math.sqrt(4 * 1.380649e-23 * 300.0 * d)
              / (2 * sc.mass * sc.q0 * 6.17 * sc.omega0))  # rad/s per sqrt(Hz)
    assert n * math.sqrt(sc.omega0) == pytest.approx(closed, rel=1e-12)
    # Both axes driven (the paper's reference): smaller by omega_x / |omega|.
    both = predicted_arw(s, Reference())
    assert both / n == pytest.approx(6.17 / math.hypot(6.17, 5.11), rel=1e-12)


@pytest.mark.slow
def test_readout_datasheet():
    sheet = datasheet(parse_config({"controller": {"kind": "bpidgsmc"}, "datasheet": SHORT}))
    v = sheet.values
    for key in DATASHEET_KEYS:
        assert v[key] is None or isinstance(v[key], float), key
    # The readout holds to rounding: scale factor 1, no nonlinearity, no bias.
    assert v["scale_factor"] == pytest.approx(1.0, abs=1e-12)
    assert v["scale_factor_nonlinearity_ppm"] < 1e-6
    assert abs(v["bias"]) < 1e-12
    # Its window is a moving average of T_w = 10: |sin(x)/x| = 1/sqrt(2) at
    # x = omega T_w / 2 gives 0.278 (the weights |phi|^2 vary a little: 2 %).
    x = brentq(lambda x: abs(math.sin(x) / x) - 2**-0.5, 0.5, 2.0)
    assert v["bandwidth"] == pytest.approx(2 * x / 10.0, rel=0.02)
    # The criterion: simulated and predicted ARW within a factor 1.5
    # (measured 0.90 on this record).
    assert 1 / 1.5 < v["arw"] / v["arw_predicted"] < 1.5
    assert v["arw_deg_sqrt_h"] == pytest.approx(v["arw"] * math.sqrt(1000.0) * DEG * 60)
    assert v["rate_random_walk"] is None and "not visible" in v["rate_random_walk_source"]
    assert "upper bound" in v["bias_instability_source"]  # white noise only


@pytest.mark.slow
def test_adaptive_smc_datasheet_and_the_command(run_cli, tmp_path):
    (tmp_path / "rate.toml").write_text(
        '[controller]\nkind = "adaptive_smc"\n[datasheet]\nrecord = 3000.0\n'
        "model_record = 1e5\nsweep_points = 3\nbandwidth_frequencies = [0.1, 2.0, 5.0]\n")
    proc = run_cli("rate", "--config", "rate.toml", "--out", "out", "--json")
    assert proc.returncode == 0, proc.stderr
    sheet = json.loads(proc.stdout)
    out = tmp_path / "out"
    for name in ("datasheet.json", "datasheet.md", "allan.csv", "allan.png",
                 "scale_factor.png", "bandwidth.png", "estimate.png", "run.json"):
        assert (out / name).stat().st_size > 0, name
    assert sheet["output"] == "omega_z_hat"
    # Measured 1.30 (the estimator's own chattering adds to the noise): within 1.5.
    assert 1 / 1.5 < sheet["arw"] / sheet["arw_predicted"] < 1.5
    assert sheet["scale_factor"] == pytest.approx(1.0, abs=1e-5)
    assert sheet["bandwidth_hz"] == pytest.approx(sheet["bandwidth"] * 1000 / (2 * np.pi))
    # Progress on stderr, one line per reported stage.
    assert "rate: noise record" in proc.stderr and "100 %" in proc.stderr
    # A record that is not a whole number of steps: exit 2, named, nothing written.
    (tmp_path / "bad.toml").write_text("[datasheet]\nrecord = 100.0005\n")
    proc = run_cli("rate", "--config", "bad.toml", "--out", "bad")
    assert proc.returncode == 2 and "datasheet.record" in proc.stderr
    assert not (tmp_path / "bad").exists()


def test_progress_lines_are_throttled_and_end_at_100_percent():
    import io

    from gyroctl.progress import Progress

    out = io.StringIO()
    p = Progress("job", 4, stream=out, interval=3600.0)
    for _ in range(4):
        p.step("stage")
    lines = out.getvalue().splitlines()
    # The first step reports (nothing shown yet), the rest wait for the interval but
    # for the last, which always shows.
    assert lines[0].startswith("job: stage 1/4 (25 %") and len(lines) == 2
    assert "4/4 (100 %" in lines[-1] and "left" not in lines[-1]
    p.start(10.0)
    p.step("half", 5.0)
    assert "(50 %" in out.getvalue().splitlines()[-1]
