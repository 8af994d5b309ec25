"""The command line: JSON output, exit codes, error messages."""

import json
import math
import subprocess
import sys

import pytest

from gyroctl.parameters import PhysicalParameters


def _reject(constant):
    raise ValueError(f"non-strict JSON constant {constant}")


def test_model_json_default(run_cli):
    proc = run_cli("model", "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout, parse_constant=_reject)
    # Printed values of the paper, Sec. IV.
    d = report["dimensionless"]
    assert round(d["omega_x_sq"], 1) == 355.3 and round(d["omega_xy"], 2) == 70.99
    assert set(d) == {"omega_x_sq", "omega_y_sq", "omega_xy", "d_xx", "d_yy", "d_xy", "omega_z"}
    names = [m["name"] for m in report["modes"]]
    assert names == ["drive", "sense"]
    for mode in report["modes"]:
        assert {"name", "natural_frequency", "damping_ratio", "quality_factor",
                "frequency_hz"} <= set(mode)
        # f [Hz] = wn omega0 / (2 pi), omega0 = 1000 rad/s.
        assert mode["frequency_hz"] == pytest.approx(
            mode["natural_frequency"] * 1000 / (2 * math.pi))
    assert report["units"] == {"time_unit_s": 0.001, "length_unit_m": 1e-6,
                               "force_unit_n": pytest.approx(1.8e-7)}


def test_model_json_other_physical_set(run_cli, tmp_path):
    # An illustrative device (not from a publication): heavier mass, uncoupled axes,
    # no rotation, so each mode has the closed form wn = sqrt(k / (m omega0^2)).
    cfg = tmp_path / "other.toml"
    cfg.write_text(
        "[gyroscope]\nmass = 5.0e-9\nk_xx = 20.0\nk_yy = 31.25\nk_xy = 0.0\n"
        "d_xx = 1.0e-8\nd_yy = 2.0e-8\nd_xy = 0.0\nomega_z = 0.0\nq0 = 1.0e-6\n"
        "omega0 = 1.0e4\n"
    )
    proc = run_cli("model", "--config", str(cfg), "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout, parse_constant=_reject)
    m_w02 = 5.0e-9 * 1.0e8
    drive, sense = report["modes"]
    assert drive["natural_frequency"] == pytest.approx(math.sqrt(20.0 / m_w02), rel=1e-12)
    assert sense["natural_frequency"] == pytest.approx(math.sqrt(31.25 / m_w02), rel=1e-12)
    # zeta = d* / (2 wn) with d* = d / (m omega0).
    assert drive["damping_ratio"] == pytest.approx(
        1.0e-8 / (5.0e-9 * 1.0e4) / (2 * math.sqrt(20.0 / m_w02)), rel=1e-9)
    assert drive["frequency_hz"] == pytest.approx(math.sqrt(20.0 / 5.0e-9) / (2 * math.pi))


def test_model_json_dimensionless_gives_null_si_keys(run_cli, tmp_path):
    cfg = tmp_path / "d.toml"
    cfg.write_text("[gyroscope.dimensionless]\nomega_x_sq = 400.0\n")
    proc = run_cli("model", "--config", str(cfg), "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout, parse_constant=_reject)
    assert report["source"] == "dimensionless"
    assert report["mode_split_hz"] is None
    assert all(v is None for v in report["units"].values())
    assert all(m["frequency_hz"] is None for m in report["modes"])


def test_model_table(run_cli):
    proc = run_cli("model")
    assert proc.returncode == 0
    assert "drive" in proc.stdout and "sense" in proc.stdout


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[gyroscope]\nmass = -1.0\n", "gyroscope.mass = -1.0: must be > 0"),
        ("[gyroscope]\nmas = 1.0\n", "gyroscope.mas: unknown key"),
        ("[gyroscope\n", "invalid TOML"),
    ],
)
def test_user_errors_exit_2_with_one_line(run_cli, tmp_path, text, needle):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    proc = run_cli("model", "--config", str(cfg), "--json")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert needle in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr


def test_missing_config_file_exits_2(run_cli):
    proc = run_cli("model", "--config", "does-not-exist.toml")
    assert proc.returncode == 2
    assert "does-not-exist.toml" in proc.stderr and "no such file" in proc.stderr


@pytest.mark.slow
def test_bad_arguments_exit_2_with_one_line(run_cli):
    proc = run_cli("model", "--bogus")
    assert proc.returncode == 2
    assert "--bogus" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    proc = run_cli("no-such-command")
    assert proc.returncode == 2


@pytest.mark.slow
def test_config_command_output_is_a_valid_config(run_cli, tmp_path):
    proc = run_cli("config")
    assert proc.returncode == 0
    cfg = tmp_path / "default.toml"
    cfg.write_text(proc.stdout)
    proc = run_cli("model", "--config", str(cfg), "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout, parse_constant=_reject)
    default = json.loads(run_cli("model", "--json").stdout)
    assert report == default


def test_version(run_cli):
    proc = run_cli("--version")
    assert proc.returncode == 0
    assert proc.stdout.startswith("gyroctl ")


def test_physical_parameters_of_the_cli_example_are_valid():
    # The illustrative set used above is itself valid (sanity of the test input).
    PhysicalParameters(5.0e-9, 20.0, 31.25, 0.0, 1.0e-8, 2.0e-8, 0.0, 0.0, 1.0e-6, 1.0e4)


def test_simulate_writes_trajectory_metrics_and_run_record(run_cli, tmp_path):
    cfg = tmp_path / "short.toml"
    cfg.write_text("[controller]\nkind = \"bpidgsmc\"\n[simulation]\nt_final = 1.5\n")
    proc = run_cli("simulate", "--config", str(cfg), "--out", "out")
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    for col in ("t", "q[0]", "q[1]", "qd[0]", "qd[1]", "u[0]", "u[1]", "s[0]", "s[1]"):
        assert col in header
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) == 1 + 1501  # header + t = 0, 0.001, ..., 1.5
    metrics = json.loads((out / "metrics.json").read_text(), parse_constant=_reject)
    assert metrics["diverged"] is False and metrics["step"] == 0.001
    # Physical scales known (default [gyroscope]): metres = q0 * dimensionless.
    assert metrics["rms_error_m"][0] == pytest.approx(metrics["rms_error"][0] * 1e-6)
    run = json.loads((out / "run.json").read_text(), parse_constant=_reject)
    assert run["engine"] == "fast" and run["method"] == "rk4"
    assert run["config"]["controller"]["kind"] == "bpidgsmc"


def test_simulate_divergence_exits_1_and_keeps_the_run(run_cli, tmp_path):
    # lambda1 = -300 makes the surface dynamics unstable: the run must stop at the bound.
    cfg = tmp_path / "unstable.toml"
    cfg.write_text("[controller]\nkind = \"bpidgsmc\"\nlambda1 = -300.0\n"
                   "[simulation]\nt_final = 5.0\n")
    proc = run_cli("simulate", "--config", str(cfg), "--out", "out")
    assert proc.returncode == 1, proc.stderr
    assert "diverged at t = " in proc.stderr and "Traceback" not in proc.stderr
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text(),
                         parse_constant=_reject)
    assert metrics["diverged"] is True
    assert (tmp_path / "out" / "trajectory.csv").exists()


@pytest.mark.slow
def test_simulate_refuses_non_empty_out_and_bad_values(run_cli, tmp_path):
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "keep").write_text("x")
    proc = run_cli("simulate", "--out", "busy")
    assert proc.returncode == 2 and "not empty" in proc.stderr
    assert (tmp_path / "busy" / "keep").read_text() == "x"
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[simulation]\nstep = 0.003\nt_final = 1.0\n")
    proc = run_cli("simulate", "--config", str(cfg), "--out", "o")
    assert proc.returncode == 2
    assert "simulation.t_final = 1.0" in proc.stderr
    cfg.write_text("[controller]\nrho = -5.0\n")
    proc = run_cli("simulate", "--config", str(cfg), "--out", "o")
    assert proc.returncode == 2 and "controller.rho = -5.0: must be >= 0" in proc.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_reproduce_writes_the_figures_metrics_and_report(run_cli, tmp_path):
    proc = run_cli("reproduce", "--out", "rep")
    assert proc.returncode == 0, proc.stderr
    rep = tmp_path / "rep"
    for n in range(4, 12):
        assert list(rep.glob(f"fig{n:02d}_*.png")), n
    metrics = json.loads((rep / "metrics.json").read_text(), parse_constant=_reject)
    assert set(metrics) >= {"bpidgsmc", "nbpidgsmc", "nbpidgsmfc", "adjusted"}
    assert set(metrics["adjusted"]["changes"]) == {"nbpidgsmc", "nbpidgsmfc"}
    report = (rep / "report.md").read_text()
    assert "Fig. 9" in report and "adjusted" in report and "h = 0.001" in report


def test_simulate_si_metrics_are_null_without_physical_scales(run_cli, tmp_path):
    # Units convention: keys ending in _m, _n, _s are SI and null for a dimensionless
    # config (the physical scales are unknown).
    cfg = tmp_path / "d.toml"
    cfg.write_text('[gyroscope.dimensionless]\nomega_z = 0.1\n[controller]\nkind = "bpidgsmc"\n'
                   "[simulation]\nt_final = 1.5\n")
    proc = run_cli("simulate", "--config", str(cfg), "--out", "out")
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text(),
                         parse_constant=_reject)
    si = [k for k in metrics if k.endswith(("_m", "_n", "_s", "_hz"))]
    assert set(si) == {"rms_error_m", "max_error_m", "control_rms_n", "control_peak_n",
                       "reaching_time_s"}
    assert all(metrics[k] is None for k in si)
    assert metrics["rms_error"] is not None


@pytest.mark.slow
def test_out_must_name_a_folder_and_huge_runs_are_refused(run_cli, tmp_path):
    proc = run_cli("simulate", "--out", ".")
    assert proc.returncode == 2 and "not the current folder" in proc.stderr
    cfg = tmp_path / "big.toml"
    cfg.write_text("[simulation]\nt_final = 1e6\n")
    proc = run_cli("simulate", "--config", str(cfg), "--out", "o")
    assert proc.returncode == 2 and "simulation.t_final = 1000000.0" in proc.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_the_installed_command_runs_as_a_process(run_process, tmp_path):
    # The entry point a shell runs: python -m gyroctl (the console script calls the same
    # main). Exit codes and streams as in-process: 0 and the version on stdout; a bad
    # value exits 2 with one line on stderr naming the key.
    proc = run_process("--version")
    assert proc.returncode == 0 and proc.stdout.startswith("gyroctl ")
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[simulation]\nstep = -1.0\n")
    proc = run_process("simulate", "--config", str(cfg), "--out", "o")
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "simulation.step = -1.0" in proc.stderr


def test_the_library_never_imports_the_application():
    # Import every library module in a fresh interpreter: gyroctl.app must stay out of
    # sys.modules (the application imports the library, never the reverse).
    import pkgutil

    import gyroctl

    names = [m.name for m in pkgutil.walk_packages(gyroctl.__path__, "gyroctl.")
             if not m.name.startswith("gyroctl.app") and m.name != "gyroctl.__main__"]
    code = ("import importlib, sys\n"
            f"for n in {names!r}:\n    importlib.import_module(n)\n"
            "print(sorted(m for m in sys.modules if m.startswith('gyroctl.app')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=300)
    assert out.stdout.strip() == "[]"
    assert len(names) > 30  # every module of the library was imported
