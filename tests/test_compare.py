"""gyroctl compare: common random numbers, intervals, the table and the files.

Expected values: each row's mean recomputed here from single runs of
``gyroctl.simulate`` with the same run indices (the common random numbers), and the
interval from scipy's Student-t distribution.
"""

import json

import numpy as np
import pytest
from scipy import stats

from gyroctl.config import parse_config
from gyroctl.simulation import simulate
from gyroctl.studies.compare import compare, interval

SHORT = {"simulation": {"t_final": 2.0}}


def test_interval_is_the_student_t_interval():
    v = [1.0, 2.0, 4.0, 7.0]
    mean, low, high = interval(v)
    # scipy: t.interval(0.95, n - 1, loc=mean, scale=s / sqrt(n)).
    expected = stats.t.interval(0.95, 3, loc=np.mean(v), scale=stats.sem(v))
    assert mean == pytest.approx(3.5, rel=1e-15)
    assert (low, high) == pytest.approx(expected, rel=1e-12)
    assert interval([2.0]) == (2.0, None, None)
    assert interval([np.nan]) == (None, None, None)


def test_every_controller_sees_the_same_draws():
    config = parse_config(SHORT, kinds=("bpidgsmc", "pid"))
    result = compare(config, ("bpidgsmc", "pid"), runs=3, checks=False)
    for row, kind in zip(result.rows, ("bpidgsmc", "pid"), strict=True):
        assert row["controller"] == kind and row["runs"] == 3
        # Run i of the comparison is simulate(..., run=i): the same seeds for all.
        rms = [simulate(kind, t_final=2.0, run=i).metrics["rms_error"][0] for i in range(3)]
        assert row["rms_error_x_mean"] == pytest.approx(np.mean(rms), rel=1e-12)
        assert row["max_error_x"] == max(simulate(kind, t_final=2.0, run=i)
                                         .metrics["max_error"][0] for i in range(3))


def test_compare_command_writes_the_table_and_figures(run_cli, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[simulation]\nt_final = 2.0\n")
    user = tmp_path / "mine.py"
    user.write_text(
        "import control\nimport numpy as np\n"
        "def out(t, x, u, params):\n"
        "    return 900 * (u[2:4] - u[0:2]) + 60 * (u[6:8] - u[4:6]) + u[8:10]\n"
        "PD = control.nlsys(None, out, inputs=['q[0]', 'q[1]', 'qd[0]', 'qd[1]', "
        "'dq[0]', 'dq[1]', 'dqd[0]', 'dqd[1]', 'ddqd[0]', 'ddqd[1]'], "
        "outputs=['u[0]', 'u[1]'], name='my_pd')\n")
    proc = run_cli("compare", "--config", str(cfg), "--kinds", "bpidgsmc,lqr",
                   "--controller", f"{user}:PD", "--runs", "2", "--out", "cmp", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert [r["controller"] for r in out["controllers"]] == ["bpidgsmc", "lqr", "my_pd"]
    assert out["controllers"][2]["engine"] == "python-control"
    folder = tmp_path / "cmp"
    for name in ("comparison.csv", "comparison.json", "comparison.md", "errors.png",
                 "controls.png", "rms_error.png", "run.json"):
        assert (folder / name).exists(), name
    rows = (folder / "comparison.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert header[0] == "controller" and "rms_error_x_low" in header
    # One number per cell: every cell after the first three parses as a number or is
    # empty (null), or is the verdict column.
    verdict = header.index("check_gains")
    for line in rows[1:]:
        for j, cell in enumerate(line.split(",")):
            if j >= 4 and j != verdict and cell:
                float(cell)
    bad = run_cli("compare", "--controller", "nofile.py:X", "--out", "cmp2")
    assert bad.returncode == 2 and "nofile.py" in bad.stderr


def test_compare_reads_the_rate_of_every_controller():
    # The readout is on in compare: run 0's readout against the true rate, after the
    # window (here 1 time unit), recomputed from a single simulate with the readout.
    from gyroctl.readout import Readout

    config = parse_config({"simulation": {"t_final": 3.0}, "readout": {"window": 1.0}},
                          kinds=("pid", "adaptive_smc"))
    result = compare(config, ("pid", "adaptive_smc"), runs=2, checks=False)
    for row, kind in zip(result.rows, ("pid", "adaptive_smc"), strict=True):
        resp = simulate(kind, t_final=3.0, readout=Readout(window=1.0))
        late = resp.time >= 1.0
        err = resp.signal("omega_z_readout")[late] - resp.signal("omega_z")[late]
        assert row["rate_readout_rms_error"] == pytest.approx(
            np.sqrt(np.mean(err**2)), rel=1e-12)
    # Only a kind with an online estimate has the estimate's error.
    assert result.rows[0]["rate_estimate_rms_error"] is None
    assert result.rows[1]["rate_estimate_rms_error"] > 0
