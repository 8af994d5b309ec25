"""``gyroctl analyze``: files, strict JSON, exit codes, an unstable loop as a finding."""

import csv
import json
import math

import pytest

# A small box keeps each run to a few seconds: 4 random points plus the 2^2 vertices of
# the two free entries (k_xy and omega_z).
FAST = """
[uncertainty]
k_xx = 0.0
k_yy = 0.0
k_xy = 0.1
d_xx = 0.0
d_yy = 0.0
d_xy = 0.0
omega_z = [0.0, 0.3]
samples = 4
seed = 7
"""


def _reject(constant):
    raise ValueError(f"non-strict JSON constant {constant}")


def _walk(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _walk(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _walk(v)
    else:
        yield obj


@pytest.mark.slow
def test_analyze_writes_figures_json_and_samples(run_cli, tmp_path):
    cfg = tmp_path / "fast.toml"
    cfg.write_text(FAST)
    proc = run_cli("analyze", "--config", str(cfg), "--out", "out", "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout, parse_constant=_reject)
    out = tmp_path / "out"
    assert json.loads((out / "analysis.json").read_text(), parse_constant=_reject) == report
    for name in ("plant_bode.png", "singular_values.png", "disk_margins.png",
                 "pole_migration.png", "margin_distributions.png", "samples.csv", "run.json"):
        assert (out / name).stat().st_size > 0, name
    run = json.loads((out / "run.json").read_text())
    assert run["command"] == "analyze" and run["seed"] == 7

    plant = report["plant"]
    assert plant["hinf_norm"] > 0
    assert [m["name"] for m in plant["modes"]] == ["drive", "sense"]
    assert len(plant["peak_gains_db"]) == 2 and len(plant["peak_gains_db"][0]) == 2
    # The H-infinity norm is the largest singular value's peak, so at least the largest
    # entry's peak (|G_ij| <= sigma_max(G)), closed form of the 2-norm.
    assert 20 * math.log10(plant["hinf_norm"]) >= max(max(r) for r in plant["peak_gains_db"])

    assert set(report["loops"]) == {"bpidgsmc", "nbpidgsmc", "nbpidgsmfc"}
    for kind, loop in report["loops"].items():
        assert loop["stable"] is True, kind
        # The linearisation is stated (gyroctl.analysis.LINEARISATION).
        assert loop["linearisation"].startswith("regulation about qd = 0")
        for key in ("disk_margin", "disk_gain_margin_db", "disk_phase_margin_deg",
                    "sensitivity_peak", "hinf_d_to_e"):
            assert isinstance(loop[key], float), (kind, key)
        # Balanced disk margin: phase margin 2 atan(alpha / 2) (Seiler et al. 2020).
        assert loop["disk_phase_margin_deg"] == pytest.approx(
            math.degrees(2 * math.atan(loop["disk_margin"] / 2)), rel=1e-12)
        assert all(len(p) == 2 for p in loop["poles"])

    unc = report["uncertainty"]
    assert unc["samples"] == 4 + 4 and unc["vertices"] == 4
    assert unc["robustly_stable_sampled"] is True
    worst = unc["worst_case"]
    assert worst["loop"] in report["loops"]
    assert set(worst["parameters"]) == {"omega_x_sq", "omega_y_sq", "omega_xy", "d_xx",
                                        "d_yy", "d_xy", "omega_z"}
    with (out / "samples.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == unc["samples"]
    # The worst case is the smallest disk margin in the per-sample table.
    smallest = min(float(r[f"{k}_disk_margin"]) for r in rows for k in report["loops"])
    assert worst["disk_margin"] == pytest.approx(smallest, rel=1e-12)


def test_unstable_loop_is_a_finding_not_an_error(run_cli, tmp_path):
    # lambda1 = -300: 2 s^2 + (c1 + lambda1) s + lambda2 = 2 s^2 - 290 s + 10 has roots
    # in the right half plane (docs, Theory, Section 3), so every loop is unstable.
    cfg = tmp_path / "unstable.toml"
    cfg.write_text("[controller]\nlambda1 = -300.0\n" + FAST)
    proc = run_cli("analyze", "--config", str(cfg), "--out", "out", "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout, parse_constant=_reject)
    for kind, loop in report["loops"].items():
        assert loop["stable"] is False, kind
        for key in ("disk_margin", "disk_gain_margin_db", "disk_phase_margin_deg",
                    "sensitivity_peak", "hinf_d_to_e", "bandwidth"):
            assert loop[key] is None, (kind, key)
        assert max(p[0] for p in loop["poles"]) > 0
    unc = report["uncertainty"]
    assert unc["robustly_stable_sampled"] is False
    # An unstable sample counts as disk margin 0.
    assert unc["worst_case"]["disk_margin"] == 0.0 and unc["worst_case"]["stable"] is False
    assert not any(isinstance(v, float) and not math.isfinite(v) for v in _walk(report))


@pytest.mark.parametrize(("text", "needle"), [
    ("[uncertainty]\nk_xx = 1.5\n", "uncertainty.k_xx = 1.5: must be >= 0 and < 1"),
    # (1 - 0.9)^2 omega_x^2 omega_y^2 = 1893 < omega_xy^2 = 5040: K not positive definite
    # at the softest corner.
    ("[uncertainty]\nk_xx = 0.9\nk_yy = 0.9\n", "uncertainty.k_xy = 0.05: must keep the "
     "stiffness matrix positive definite"),
    ("[uncertainty]\nomega_z = [0.2, 0.1]\n", "uncertainty.omega_z"),
    ("[analysis]\nomega_z_sweep = [0.0, 1.0, 2.5]\n", "analysis.omega_z_sweep"),
    ("[analysis]\nomega_min = 10.0\nomega_max = 1.0\n", "analysis.omega_max = 1.0"),
    ("[analysis]\nboundary_layer = 0.0\n", "analysis.boundary_layer = 0.0: must be > 0"),
    ("[analysis]\npoints = 3\n", "analysis.points: unknown key"),
])
def test_user_errors_exit_2_naming_the_key(run_cli, tmp_path, text, needle):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    proc = run_cli("analyze", "--config", str(cfg), "--out", "out")
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_non_empty_out_is_refused(run_cli, tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "keep.txt").write_text("mine")
    proc = run_cli("analyze", "--out", "out")
    assert proc.returncode == 2
    assert "not empty" in proc.stderr
    assert (tmp_path / "out" / "keep.txt").read_text() == "mine"


@pytest.mark.slow
def test_analyze_takes_the_baselines(run_cli, tmp_path):
    import numpy as np

    from gyroctl import ControllerDesign

    cfg = tmp_path / "fast.toml"
    cfg.write_text(FAST)
    proc = run_cli("analyze", "--config", str(cfg), "--kinds", "pid,lqr", "--out", "out",
                   "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout, parse_constant=_reject)
    assert list(report["loops"]) == ["pid", "lqr"]
    # PID's nominal loop, closed form (docs/theory.md, baselines): per axis
    # Tf s^4 + s^3 + (kp Tf + kd) s^2 + (kp + ki Tf) s + ki = 0, twice: 8 poles.
    d = ControllerDesign(kind="pid")
    kp, ki, kd, tf = d.kp, d.ki, d.kd, d.derivative_filter
    roots = np.roots([tf, 1.0, kp * tf + kd, kp + ki * tf, ki])
    poles = np.array([complex(*p) for p in report["loops"]["pid"]["poles"]])
    assert poles.size == 8
    np.testing.assert_allclose(np.poly(poles).real, np.poly(np.r_[roots, roots]).real,
                               rtol=1e-9)
    with (tmp_path / "out" / "samples.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert {"pid_disk_margin", "lqr_disk_margin"} <= set(rows[0])
    assert report["uncertainty"]["samples"] == 8


def test_analyze_refuses_an_unknown_kind(run_cli, tmp_path):
    proc = run_cli("analyze", "--kinds", "bpidgsmc,foo", "--out", "out")
    # Exit 2 (usage/config error), naming the kind; nothing written.
    assert proc.returncode == 2 and '"foo"' in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_analyze_reports_the_sampled_loops_beside_the_continuous(run_cli, tmp_path):
    from gyroctl import ControllerDesign
    from gyroctl.analysis.sampled import analyze_sampled_loop, sampled_loop
    from gyroctl.sampling import Sampling

    cfg = tmp_path / "fast.toml"
    cfg.write_text(FAST + "\n[sampling]\nsample_time = 4e-3\ndelay = 1\n")
    proc = run_cli("analyze", "--config", str(cfg), "--kinds", "lqr", "--out", "out",
                   "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout, parse_constant=_reject)
    direct = analyze_sampled_loop(sampled_loop(ControllerDesign(kind="lqr"),
                                               Sampling(sample_time=4e-3, delay=1)))
    assert report["sampled"]["lqr"]["disk_margin"] == pytest.approx(direct["disk_margin"],
                                                                     rel=1e-9)
    assert report["sampled"]["lqr"]["disk_margin"] < report["loops"]["lqr"]["disk_margin"]
    # Without [sampling], no sampled loops.
    cfg.write_text(FAST)
    proc = run_cli("analyze", "--config", str(cfg), "--kinds", "lqr", "--out", "o2",
                   "--json")
    assert json.loads(proc.stdout)["sampled"] is None
