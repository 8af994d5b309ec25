"""Uncertain parameter boxes, seeded samples, vertices and worst cases (the analysis)."""

import itertools
import json
import math

import numpy as np
import pytest

from gyroctl import analysis as ln
from gyroctl.analysis.uncertainty import UncertainBox, evaluate_uncertainty
from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign
from gyroctl.parameters import DIMENSIONLESS_FIELDS, PAPER_DIMENSIONLESS
from gyroctl.spec import PAPER_KINDS as KINDS

P = PAPER_DIMENSIONLESS


def test_default_box_bounds_and_vertices():
    box = UncertainBox()
    b = box.bounds()
    # Relative half-widths 0.05 (stiffness) and 0.2 (damping) of the paper's values,
    # omega_z absolute [0.05, 0.15] (the defaults, stated in the docstring).
    assert b[0] == pytest.approx([P.omega_x_sq * 0.95, P.omega_x_sq * 1.05], rel=1e-15)
    assert b[5] == pytest.approx([P.d_xy * 0.8, P.d_xy * 1.2], rel=1e-15)
    assert b[6].tolist() == [0.05, 0.15]
    v = box.vertices()
    # 7 free entries: 2^7 corners, all distinct, each entry at one of its two bounds.
    assert v.shape == (128, 7)
    assert len({tuple(row) for row in v}) == 128
    for i in range(7):
        assert set(v[:, i]) == set(b[i])
    # The same set as itertools.product over the bounds (independent enumeration).
    expected = {tuple(c) for c in itertools.product(*[tuple(r) for r in b])}
    assert {tuple(row) for row in v} == expected


def test_zero_widths_reduce_the_vertices():
    box = UncertainBox(k_xx=0.0, k_yy=0.0, d_xx=0.0, d_yy=0.0, d_xy=0.0)
    # Free entries: omega_xy and omega_z, so 2^2 corners.
    assert box.vertices().shape == (4, 7)


def test_samples_are_seeded_and_inside_the_box():
    box = UncertainBox()
    a = box.sample(50, seed=3)
    assert np.array_equal(a, box.sample(50, seed=3))
    assert not np.array_equal(a, box.sample(50, seed=4))
    b = box.bounds()
    assert np.all(a >= b[:, 0]) and np.all(a <= b[:, 1])
    # The convention: uniform draws of numpy's default generator from SeedSequence(seed).
    u = np.random.default_rng(np.random.SeedSequence(3)).random((50, 7))
    assert np.allclose(a, b[:, 0] + (b[:, 1] - b[:, 0]) * u, rtol=1e-15)
    assert box.parameters(a[0]).as_array() == pytest.approx(a[0], rel=1e-15)
    assert box.names == DIMENSIONLESS_FIELDS


@pytest.mark.parametrize(("changes", "key"), [
    ({"k_xx": 1.0}, "k_xx"),
    ({"d_yy": -0.1}, "d_yy"),
    ({"omega_z": (0.2, 0.1)}, "omega_z"),
    # (1 - 0.9)^2 355.3 * 532.9 = 1893 < 70.99^2 = 5040: not positive definite at the
    # softest corner even without widening omega_xy.
    ({"k_xx": 0.9, "k_yy": 0.9, "k_xy": 0.0}, "k_xy"),
    # (1 - 0.8)^2 0.01^2 = 4e-6 = 0.002^2: widening d_xy at all makes D indefinite.
    ({"d_xx": 0.8, "d_yy": 0.8, "d_xy": 0.1}, "d_xy"),
])
def test_non_physical_boxes_are_refused_naming_the_key(changes, key):
    with pytest.raises(ParameterError) as err:
        UncertainBox(**changes)
    assert err.value.field == key


def test_the_corner_check_is_exact():
    # The limit of k_xy for k_xx = k_yy = 0.8: (1 + r)^2 omega_xy^2 = 0.04 wx^2 wy^2,
    # closed form (r = 0.226). Just below it every vertex is a valid (positive definite) plant;
    # just above it the box is refused.
    limit = math.sqrt(0.04 * P.omega_x_sq * P.omega_y_sq) / P.omega_xy - 1.0
    assert 0 < limit < 1
    box = UncertainBox(k_xx=0.8, k_yy=0.8, k_xy=limit * (1 - 1e-9))
    for v in box.vertices():
        box.parameters(v)  # DimensionlessParameters validates K and D itself
    with pytest.raises(ParameterError, match="k_xy"):
        UncertainBox(k_xx=0.8, k_yy=0.8, k_xy=limit * (1 + 1e-9))


def test_evaluation_worst_case_agrees_with_the_nominal_analysis():
    box = UncertainBox(k_xx=0.0, k_yy=0.0, d_xx=0.0, d_yy=0.0, d_xy=0.0, k_xy=0.2,
                       omega_z=(0.0, 0.5))
    res = evaluate_uncertainty(ControllerDesign(), box, samples=3, seed=1, boundary_layer=1.0)
    assert res.count == 3 + 4
    assert res.origin == ("random",) * 3 + ("vertex",) * 4
    assert res.robustly_stable_sampled
    worst = res.worst_case()
    dm = {k: res.disk_margin[k] for k in KINDS}
    assert worst["disk_margin"] == min(v.min() for v in dm.values())
    assert worst["loop"] in KINDS and worst["stable"] is True
    # Independent of the coarse sample grid: the full analysis (50 points per decade,
    # refined around the plant's and the loop's poles) of the worst plant.
    plant = box.parameters(res.points[worst["index"]])
    design = ControllerDesign(kind=worst["loop"])
    full = ln.analyze_loop(ln.linear_loop(design, plant, boundary_layer=1.0))
    # The sample grid's refinement bound: 1e-5 relative (docstring of disk_margin).
    assert worst["disk_margin"] == pytest.approx(full.disk.alpha, rel=1e-5)
    assert worst["parameters"]["omega_z"] == pytest.approx(plant.omega_z)
    json.dumps(res.as_dict(), allow_nan=False)
    header, cols = res.table()
    assert len(header) == len(cols) == 2 + 7 + 4 * len(KINDS)


def test_unstable_design_is_the_worst_case_with_zero_margin():
    # lambda1 = -300: unstable for every plant (Theory, Section 3: 2 s^2 - 290 s + 10).
    design = ControllerDesign(lambda1=-300.0)
    box = UncertainBox(k_xx=0.0, k_yy=0.0, k_xy=0.0, d_xx=0.0, d_yy=0.0, d_xy=0.1)
    res = evaluate_uncertainty(design, box, samples=2, boundary_layer=1.0)
    assert not res.robustly_stable_sampled
    assert all(not s.any() for s in res.stable.values())
    worst = res.worst_case()
    # Convention: an unstable sample counts as disk margin 0; ties go to the first loop
    # and the first sample.
    assert worst == {**worst, "loop": "bpidgsmc", "disk_margin": 0.0, "stable": False,
                     "index": 0, "origin": "random"}
    summary = res.as_dict()
    for loop in summary["loops"].values():
        assert loop["disk_margin_min"] is None and loop["hinf_d_to_e_max"] is None
        assert loop["spectral_abscissa_max"] > 0
    json.dumps(summary, allow_nan=False)


def test_negative_sample_count_is_refused():
    with pytest.raises(ParameterError, match="samples"):
        evaluate_uncertainty(ControllerDesign(), samples=-1, boundary_layer=1.0)
