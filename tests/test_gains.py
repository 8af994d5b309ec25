"""Gain checks on the linearised loops, and the check-gains / gain-map commands."""

import json

import control
import numpy as np
import pytest

from gyroctl.config import load_config
from gyroctl.gains import (
    hinf_bound_check,
    robust_stability_check,
    run_checks,
    surface_decay_check,
)
from gyroctl.laws import ControllerDesign
from gyroctl.linear import linear_loop
from gyroctl.spec import PAPER_KINDS as KINDS
from gyroctl.uncertainty import UncertainBox


def _reject(constant):
    raise ValueError(f"non-strict JSON constant {constant}")


@pytest.mark.parametrize("kind", KINDS)
def test_hinf_bound_agrees_with_python_control_on_the_nominal_loops(kind):
    design = ControllerDesign(kind=kind)
    res = hinf_bound_check(design, boundary_layer=1.0)
    assert res.feasible
    loop = linear_loop(design, boundary_layer=1.0)
    # Independent: python-control's H-infinity norm (slycot); the issue asks for 1 %.
    expected = control.norm(loop.disturbance_to_error(), p="inf")
    assert res.value == pytest.approx(expected, rel=0.01)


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
    assert by["surface_decay"].value == pytest.approx(slow, rel=1e-3)
    # NBPIDGSMFC's fuzzy term cannot meet the sliding condition (docs, theory).
    assert by["switching_gain"].status == "infeasible"
    assert not report.feasible


def test_check_gains_cli_json_and_exit_codes(run_cli, tmp_path):
    proc = run_cli("check-gains", "--json")
    assert proc.returncode == 1, proc.stderr  # switching_gain infeasible for the fuzzy kind
    out = json.loads(proc.stdout, parse_constant=_reject)
    assert out["feasible"] is False
    assert [c["name"] for c in out["checks"]] == ["surface_decay", "robust_stability",
                                                  "hinf_bound", "switching_gain"]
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


def test_gain_map_cli(run_cli, tmp_path):
    cfg = tmp_path / "m.toml"
    cfg.write_text('[lmi.map]\nx_gain = "lambda1"\nx_range = [50.0, 150.0]\ny_gain = "lambda2"\n'
                   "y_range = [1.0, 20.0]\nresolution = [3, 2]\n")
    proc = run_cli("gain-map", "--config", str(cfg), "--out", "map")
    assert proc.returncode == 0, proc.stderr
    rows = (tmp_path / "map" / "gain_map.csv").read_text().splitlines()
    assert rows[0] == "lambda1,lambda2,status,surface_decay_rate,hinf_bound"
    assert len(rows) == 1 + 6
    first = rows[1].split(",")
    # lambda1 = 50, lambda2 = 1: surface pole of 2 s^2 + 60 s + 1 (closed form).
    slow = -max(np.roots([2.0, 60.0, 1.0]).real)
    assert float(first[3]) == pytest.approx(slow, rel=1e-3)
    assert first[2] == "infeasible"  # 0.0167 < decay_rate 0.05
    assert (tmp_path / "map" / "gain_map.png").exists()
    cfg.write_text('[lmi.map]\nx_gain = "lambda9"\n')
    proc = run_cli("gain-map", "--config", str(cfg), "--out", "map2")
    assert proc.returncode == 2 and "lmi.map.x_gain" in proc.stderr


def test_gain_map_gains_are_validated():
    from gyroctl.errors import ParameterError
    from gyroctl.gains import gain_map

    with pytest.raises(ParameterError, match="y_gain"):
        gain_map(ControllerDesign(), "lambda1", [1.0], "lambda1", [2.0], decay_rate=0.05)
    with pytest.raises(ParameterError, match="rho"):
        gain_map(ControllerDesign(kind="nbpidgsmfc"), "rho", [1.0], "lambda1", [2.0],
                 decay_rate=0.05)
