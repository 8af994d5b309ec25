"""The main job, the reproduction of Sec. IV: its metrics against an independent
computation, and its verdicts against the criteria they state.

The independent computation is a plain-Python RK4 loop of BPIDGSMC written here from
the boxed law of docs/theory.md Section 4 and the plant of Eq. (4), with the paper's
disturbance drawn here from numpy's SeedSequence; nothing of gyroctl's laws, engine or
sources is used by it.
"""

import json
import math

import numpy as np
import pytest

from gyroctl.app.cli import main
from gyroctl.config import load_config
from gyroctl.parameters import PAPER_DIMENSIONLESS
from gyroctl.studies.reproduce import reproduce


@pytest.fixture(scope="module")
def rep():
    return reproduce(load_config())


def bpidgsmc_plain(t_final=20.0, h=1e-3, seed=0, std=10.0):
    """RK4 of the paper's BPIDGSMC loop, from the formulas, in plain Python floats.

    Returns the tracking errors e_x, e_y at every step, shape (2, n + 1).
    """
    p = PAPER_DIMENSIONLESS
    wx2, wy2, wxy, dxx, dyy, dxy, wz = (p.omega_x_sq, p.omega_y_sq, p.omega_xy, p.d_xx,
                                        p.d_yy, p.d_xy, p.omega_z)
    c1, l1, l2, k, rho, delta = 10.0, 100.0, 10.0, 100.0, 100.0, 0.1  # Sec. IV; delta 0.1
    a, w = (1.0, 1.0), (6.17, 5.11)  # x_d = sin(6.17 t), y_d = sin(5.11 t)
    n = round(t_final / h)
    # d = 10 randn per axis, one sample per step held over it, run 0 of seed 0.
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    dist = rng.standard_normal((n + 1, 2)) * std
    # S(0) = 0: f0 = 2 e1'(0) + (c1 + l1) e1(0) = -2 qd'(0) from rest (theory Section 3).
    f0 = (-2 * a[0] * w[0], -2 * a[1] * w[1])

    def rhs(t, x, d):
        q0, q1, v0, v1, i0, i1 = x
        qd = (a[0] * math.sin(w[0] * t), a[1] * math.sin(w[1] * t))
        dqd = (a[0] * w[0] * math.cos(w[0] * t), a[1] * w[1] * math.cos(w[1] * t))
        ddqd = (-a[0] * w[0] ** 2 * math.sin(w[0] * t), -a[1] * w[1] ** 2 * math.sin(w[1] * t))
        e = (q0 - qd[0], q1 - qd[1])
        de = (v0 - dqd[0], v1 - dqd[1])
        f = (f0[0] * math.exp(-k * t), f0[1] * math.exp(-k * t))
        s = (2 * de[0] + (c1 + l1) * e[0] + l2 * i0 - f[0],
             2 * de[1] + (c1 + l1) * e[1] + l2 * i1 - f[1])
        e1e2 = e[0] * (de[0] + c1 * e[0]) + e[1] * (de[1] + c1 * e[1])
        norm = math.hypot(*s)
        # Gamma(X) = -(D + 2 Omega) q' - K q, Omega = [[0, -wz], [wz, 0]] (Eq. (4)).
        gam = (-(dxx * v0 + (dxy - 2 * wz) * v1) - (wx2 * q0 + wxy * q1),
               -((dxy + 2 * wz) * v0 + dyy * v1) - (wxy * q0 + wy2 * q1))
        u = []
        for i in range(2):
            usw = rho * s[i] / norm if norm > 0 else 0.0
            u.append(-gam[i] + ddqd[i] - 0.5 * ((c1 + l1) * de[i] + l2 * e[i] + k * f[i]
                                                + s[i] * e1e2 / (norm**2 + delta**2)
                                                + usw))
        return (v0, v1, u[0] + d[0] + gam[0], u[1] + d[1] + gam[1], e[0], e[1])

    x = (0.0,) * 6
    err = np.empty((2, n + 1))
    for j in range(n + 1):
        t = j * h
        err[:, j] = (x[0] - a[0] * math.sin(w[0] * t), x[1] - a[1] * math.sin(w[1] * t))
        if j == n:
            break
        d = dist[j]
        k1 = rhs(t, x, d)
        k2 = rhs(t + h / 2, tuple(xi + h / 2 * ki for xi, ki in zip(x, k1, strict=True)), d)
        k3 = rhs(t + h / 2, tuple(xi + h / 2 * ki for xi, ki in zip(x, k2, strict=True)), d)
        k4 = rhs(t + h, tuple(xi + h * ki for xi, ki in zip(x, k3, strict=True)), d)
        x = tuple(xi + h / 6 * (p1 + 2 * p2 + 2 * p3 + p4)
                  for xi, p1, p2, p3, p4 in zip(x, k1, k2, k3, k4, strict=True))
    return err


def test_bpidgsmc_metrics_of_the_report_equal_an_independent_loop(rep):
    err = bpidgsmc_plain()
    t = np.arange(err.shape[1]) * 1e-3
    steady = t >= 1.0  # the transient of [simulation]
    rms = np.sqrt(np.mean(err[:, steady] ** 2, axis=1))
    peak = np.abs(err[:, steady]).max(axis=1)
    resp = rep.runs["bpidgsmc"]
    m = resp.metrics
    # Same formulas, operations in another order: the trajectories agree to 3e-10
    # (measured) under the hard switching over 20 time units, the rms error (5e-5) to
    # 3e-9 relative and its peak to 1e-11: tolerances a factor 30 to 100 above.
    e = np.vstack([resp.signal("e[0]"), resp.signal("e[1]")])
    np.testing.assert_allclose(e, err, rtol=0, atol=3e-8)
    np.testing.assert_allclose(m["rms_error"], rms, rtol=1e-7)
    np.testing.assert_allclose(m["max_error"], peak, rtol=1e-9)
    # The whole-horizon rms differs (the first time unit counts there): the window is
    # the one the report states.
    assert not np.allclose(np.sqrt(np.mean(err**2, axis=1)), rms, rtol=1e-3)


def _recomputed_verdicts(runs, reference_amplitude=1.0):
    """Each claim's criterion (as the report states it), applied to the metrics."""
    fc, fixed = runs["nbpidgsmfc"], runs["nbpidgsmc"]
    m = fc.metrics
    gamma = np.vstack([fc.signal("gamma[0]"), fc.signal("gamma[1]")])
    steady = fc.time >= 1.0
    rms_gamma = np.sqrt(np.mean(gamma[:, steady] ** 2, axis=1))
    return {
        "tracking": all(v <= 0.01 * reference_amplitude for v in m["rms_error"]),
        "chattering": all(a <= 0.5 * b for a, b in zip(
            m["chattering_index"], fixed.metrics["chattering_index"], strict=True)),
        "surface": m["reaching_time"] is not None
        and all(r is not None and r <= 1.0 for r in m["reaching_time"]),
        "estimate": all(e <= 0.10 * g for e, g in zip(m["dynamics_estimate_rms_error"],
                                                      rms_gamma, strict=True)),
        # max |theta0| = 100 for the paper's theta0 = (-100, 0, 100) and 200 adjusted.
        "theta": all(d <= 0.01 * float(np.abs(fc.controller_states[-6:, 0]).max())
                     for d in m["theta_drift"]),
    }


def test_every_verdict_follows_from_its_criterion(rep, tmp_path):
    paper = _recomputed_verdicts(rep.runs)
    adjusted = _recomputed_verdicts(rep.adjusted)
    for v in rep.verdicts:
        assert v["holds"] is paper[v["key"]], v["key"]
        assert v["holds_adjusted"] is adjusted[v["key"]], v["key"]
    # What the command writes says the same: metrics.json and report.md.
    assert main(["reproduce", "--out", str(tmp_path / "rep")]) == 0
    written = json.loads((tmp_path / "rep" / "metrics.json").read_text())
    report = (tmp_path / "rep" / "report.md").read_text()
    rows = [ln for ln in report.splitlines() if ln.startswith("| Fig.")]
    assert len(rows) == len(written["claims"]) == 5
    for claim, row in zip(written["claims"], rows, strict=True):
        assert claim["holds"] is paper[claim["key"]]
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert len(cells) == 5  # claim, figure, criterion, paper's values, adjusted
        assert cells[3].startswith("holds") is paper[claim["key"]]
        assert cells[4].startswith("holds") is adjusted[claim["key"]]
