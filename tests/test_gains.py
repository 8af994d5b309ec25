"""Gain checks on the linearised loops, and the check-gains / gain-map commands."""

import json

import control
import numpy as np
import pytest

from gyroctl.analysis import (
    hinf_bound_check,
    linear_loop,
    robust_stability_check,
    run_checks,
    surface_decay_check,
)
from gyroctl.analysis.uncertainty import UncertainBox
from gyroctl.app.cli import main
from gyroctl.config import load_config
from gyroctl.laws import ControllerDesign
from gyroctl.spec import PAPER_KINDS as KINDS


def _reject(constant):
    raise ValueError(f"non-strict JSON constant {constant}")


@pytest.mark.parametrize("kind", KINDS)
def test_hinf_bound_agrees_with_python_control_on_the_nominal_loops(kind):
    design = ControllerDesign(kind=kind)
    res = hinf_bound_check(design, boundary_layer=1.0)
    assert res.feasible
    loop = linear_loop(design, boundary_layer=1.0)
    # Independent: python-control's H-infinity norm (slycot). Measured agreement 3.7e-6
    # relative (the certified bound sits just above the norm).
    expected = control.norm(loop.disturbance_to_error(), p="inf")
    assert res.value == pytest.approx(expected, rel=2e-5)
    assert res.value >= expected * (1 - 1e-9)  # a bound, not below the norm


def test_robust_stability_is_bounded_by_the_slowest_vertex():
    design = ControllerDesign(kind="bpidgsmc")
    box = UncertainBox(k_xx=0.05, k_yy=0.05, k_xy=0.05, d_xx=0.2, d_yy=0.2, d_xy=0.2)
    res = robust_stability_check(design, box, boundary_layer=1.0)
    assert res.feasible
    # A common P certifies every vertex, so its rate cannot beat the slowest vertex's
    # spectral abscissa (computed independently from the eigenvalues).
    slowest = min(-max(np.linalg.eigvals(linear_loop(design, box.parameters(v),
                                                     boundary_layer=1.0).closed_loop.A).real)
                  for v in box.vertices())
    assert 0 < res.value <= slowest * (1 + 1e-9)
    assert "sufficient, not necessary" in res.message


def test_unstable_gains_are_never_feasible():
    design = ControllerDesign(kind="bpidgsmc", lambda1=-300.0)
    assert surface_decay_check(design, 0.0).status == "infeasible"
    assert robust_stability_check(design, UncertainBox()).status == "infeasible"
    assert hinf_bound_check(design).status == "infeasible"


def test_solver_failure_is_a_solver_error():
    res = surface_decay_check(ControllerDesign(), 0.05, solvers=("NOT_A_SOLVER",))
    assert res.status == "solver_error"


def test_paper_gains_default_report():
    report = run_checks(load_config())
    by = {c.name: c for c in report.checks}
    assert by["surface_decay"].feasible and by["hinf_bound"].feasible
    # Closed form: the slow surface pole of 2 s^2 + 110 s + 10 is -0.0910599.
    slow = -max(np.roots([2.0, 110.0, 10.0]).real)
    assert by["surface_decay"].value == pytest.approx(slow, rel=1e-12)
    # NBPIDGSMFC: the band of the ideal fuzzy term against the 3-sigma bound 30 is
    # 5.5076 (closed form, docs/theory.md Section 10) > the tolerance 1.
    assert by["fuzzy_band"].status == "infeasible"
    assert by["fuzzy_band"].value == pytest.approx(5.507576191648964, rel=1e-9)
    assert not report.feasible


@pytest.mark.slow
def test_check_gains_cli_json_and_exit_codes(run_cli, tmp_path):
    proc = run_cli("check-gains", "--json")
    assert proc.returncode == 1, proc.stderr  # the fuzzy band 5.5 exceeds its tolerance 1
    out = json.loads(proc.stdout, parse_constant=_reject)
    assert out["feasible"] is False and out["verdict"] == "infeasible"
    assert [c["name"] for c in out["checks"]] == ["surface_decay", "robust_stability",
                                                  "hinf_bound", "fuzzy_band"]
    # Without disturbance and approximation error the band is 0: every check passes.
    cfg = tmp_path / "quiet.toml"
    cfg.write_text('[disturbance]\nkind = "none"\n[lmi]\napproximation_bound = 0.0\n')
    proc = run_cli("check-gains", "--config", str(cfg), "--json")
    assert proc.returncode == 0, proc.stdout
    assert json.loads(proc.stdout)["verdict"] == "feasible"
    for c in out["checks"]:
        assert set(c) >= {"name", "status", "value", "solver"}
    cfg = tmp_path / "b.toml"
    cfg.write_text('[controller]\nkind = "bpidgsmc"\n')
    proc = run_cli("check-gains", "--config", str(cfg), "--json")
    # BPIDGSMC: rho = 100 > 2 * 30 sqrt(2) = 84.9 (3-sigma bound): every check feasible.
    assert proc.returncode == 0, proc.stdout
    cfg.write_text("[lmi]\ndecay_rate = 1e4\n")
    proc = run_cli("check-gains", "--config", str(cfg), "--json")
    assert proc.returncode == 1
    checks = {c["name"]: c for c in json.loads(proc.stdout)["checks"]}
    assert checks["surface_decay"]["status"] == "infeasible"
    cfg.write_text("[lmi]\ndecay_rate = -1.0\n")
    proc = run_cli("check-gains", "--config", str(cfg))
    assert proc.returncode == 2 and "lmi.decay_rate = -1.0" in proc.stderr


@pytest.mark.slow
def test_gain_map_cli_and_check_gains_agree_at_a_grid_point(run_cli, tmp_path, capsys):
    cfg = tmp_path / "m.toml"
    base = ('[controller]\nkind = "bpidgsmc"\n[lmi.map]\nx_gain = "rho"\n'
            'x_range = [50.0, 150.0]\ny_gain = "lambda2"\ny_range = [1.0, 20.0]\n'
            "resolution = [3, 2]\n")
    cfg.write_text(base)
    proc = run_cli("gain-map", "--config", str(cfg), "--out", "map")
    assert proc.returncode == 0, proc.stderr
    rows = [r.split(",") for r in (tmp_path / "map" / "gain_map.csv").read_text().splitlines()]
    assert rows[0] == ["rho", "lambda2", "status",
                       "surface_decay_status", "surface_decay_value",
                       "robust_stability_status", "robust_stability_value",
                       "hinf_bound_status", "hinf_bound_value",
                       "switching_gain_status", "switching_gain_value"]
    assert len(rows) == 1 + 6
    cells = [dict(zip(rows[0], r, strict=True)) for r in rows[1:]]
    first = cells[0]
    # rho = 50, lambda2 = 1: surface pole of 2 s^2 + 110 s + 1 (closed form), below the
    # required 0.05; and rho - 2 * 30 sqrt(2) = 50 - 84.85 < 0 (closed form).
    slow = -max(np.roots([2.0, 110.0, 1.0]).real)
    assert float(first["surface_decay_value"]) == pytest.approx(slow, rel=1e-12)
    assert first["surface_decay_status"] == "infeasible"
    assert float(first["switching_gain_value"]) == pytest.approx(50 - 60 * np.sqrt(2),
                                                                 rel=1e-12)
    # rho = 50, lambda2 = 20: the surface decays (pole 0.183) but rho is too small, so
    # the point is infeasible: every check counts, not only the surface.
    mixed = next(c for c in cells if c["rho"] == "50.0" and c["lambda2"] == "20.0")
    assert mixed["surface_decay_status"] == "feasible"
    assert mixed["switching_gain_status"] == "infeasible" and mixed["status"] == "infeasible"
    # The status is feasible exactly where every check is.
    for c in cells:
        each = [c[f"{n}_status"] for n in ("surface_decay", "robust_stability",
                                           "hinf_bound", "switching_gain")]
        assert (c["status"] == "feasible") == all(e == "feasible" for e in each)
    assert (tmp_path / "map" / "gain_map.png").exists()
    # At grid points of either verdict, the map's status is check-gains' verdict with
    # those gains, and check-gains exits 0 exactly where the map says feasible.
    feasible = next(r for r in rows[1:] if r[2] == "feasible")
    for row in (rows[1], feasible):
        point = tmp_path / f"p{row[0]}-{row[1]}.toml"
        point.write_text(f'[controller]\nkind = "bpidgsmc"\nlambda1 = {row[0]}\n'
                         f"lambda2 = {row[1]}\n")
        code = main(["check-gains", "--config", str(point), "--json"])
        assert json.loads(capsys.readouterr().out)["verdict"] == row[2]
        assert code == (0 if row[2] == "feasible" else 1)
    cfg.write_text('[lmi.map]\nx_gain = "lambda9"\n')
    proc = run_cli("gain-map", "--config", str(cfg), "--out", "map2")
    assert proc.returncode == 2 and "lmi.map.x_gain" in proc.stderr


def test_gain_map_gains_are_validated():
    from gyroctl.analysis import gain_map
    from gyroctl.errors import ParameterError

    with pytest.raises(ParameterError, match="y_gain"):
        gain_map(ControllerDesign(), "lambda1", [1.0], "lambda1", [2.0])
    with pytest.raises(ParameterError, match="rho"):
        gain_map(ControllerDesign(kind="nbpidgsmfc"), "rho", [1.0], "lambda1", [2.0])
