"""Benchmark of the fast engine against python-control and two hand-written yardsticks.

Scenario: the paper's NBPIDGSMFC loop (Sec. IV), t_final = 20, RK4, step 1e-3,
gaussian disturbance (std 10 per axis, held 1e-3, seed 0). Everything is measured
side by side in this one process (medians of repeated runs where a figure is short),
except what must start cold (compilation, ``gyroctl reproduce``) and the 1,000-run
batches (in a child process, so that their peak memory is their own).

The two yardsticks below, a vectorised numpy RK4 and a compiled single-function RK4
of the same closed loop, are measuring instruments: the only other copies of the
laws allowed (tests/test_bench.py holds them to the engine).

Run: ``python analysis/bench_simulation.py --json`` (about 5 minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import control
import numba
import numpy as np

from gyroctl.engine import run_loop
from gyroctl.laws import ControllerDesign
from gyroctl.laws import paper as C
from gyroctl.parameters import PAPER_DIMENSIONLESS
from gyroctl.sources import Disturbance, Reference
from gyroctl.systems import closed_loop

T_FINAL = 20.0
STEP = 1e-3
BATCH_RUNS = 1000


def scenario(t_final: float = T_FINAL):
    """The benchmark's loop: design, controller, plant, reference, disturbance samples."""
    design = ControllerDesign(kind="nbpidgsmfc")
    reference = Reference()
    controller = design.controller(np.zeros(4), reference)
    n_steps = round(t_final / STEP)
    samples = Disturbance().samples(n_steps + 1, 0)
    return design, controller, PAPER_DIMENSIONLESS, reference, samples, n_steps


# -- yardstick 1: vectorised numpy RK4 (a hand-written copy of the laws) ---------------
def numpy_fused(controller, plant, reference, samples, n_steps, h=STEP):
    """RK4 of the NBPIDGSMFC loop in vectorised numpy. Returns q, shape (n_steps+1, 2)."""
    p = controller.parameters
    c1, l1, l2, k = p[C.P_C1], p[C.P_LAMBDA1], p[C.P_LAMBDA2], p[C.P_K]
    f0 = p[C.P_F0:C.P_F0 + 2]
    delta, rate_w, rate_t = p[C.P_DELTA], p[C.P_F], p[C.P_GAMMA]
    g = int(p[C.P_RBF_GRID])
    axis = p[C.P_RBF_AXIS:C.P_RBF_AXIS + g]
    scale = p[C.P_RBF_SCALE:C.P_RBF_SCALE + 4]
    inv_w2 = 1.0 / p[C.P_RBF_WIDTH] ** 2
    fc = p[C.P_FUZZY_CENTRES:C.P_FUZZY_CENTRES + 3]
    fw = p[C.P_FUZZY_WIDTH]
    K, M = plant.stiffness, plant.damping_coriolis()
    amp, freq = np.asarray(reference.amplitude), np.asarray(reference.frequency)
    nw = 2 * g**4

    def rhs(t, x, d):
        q, dq, ie = x[0:2], x[2:4], x[4:6]
        W = x[6:6 + nw].reshape(-1, 2)
        th = x[6 + nw:].reshape(2, 3)
        s, c = np.sin(freq * t), np.cos(freq * t)
        qd, dqd, ddqd = amp * s, amp * freq * c, -amp * freq**2 * s
        e, de = q - qd, dq - dqd
        f = f0 * math.exp(-k * t)
        S = 2 * de + (c1 + l1) * e + l2 * ie - f
        e1e2 = float(e @ (de + c1 * e))
        z = np.concatenate([q, dq]) / scale
        fac = np.exp(-((z[:, None] - axis[None, :]) ** 2) * inv_w2)
        phi = np.multiply.outer(np.multiply.outer(np.multiply.outer(fac[0], fac[1]), fac[2]),
                                fac[3]).ravel()
        gh = phi @ W
        mu = np.exp(-(((S[:, None] - fc[None, :]) / fw) ** 2))
        psi = mu / mu.sum(axis=1, keepdims=True)
        hh = np.sum(th * psi, axis=1)
        sing = e1e2 / (S @ S + delta**2)
        u = -gh + ddqd - 0.5 * ((c1 + l1) * de + l2 * e + k * f + S * sing + hh)
        ddq = u + d - M @ dq - K @ q
        return np.concatenate([dq, ddq, e, (rate_w * np.outer(phi, S)).ravel(),
                               (rate_t * psi * S[:, None]).ravel()])

    x = np.concatenate([np.zeros(4), controller.initial_state])
    out = np.empty((n_steps + 1, 2))
    out[0] = x[0:2]
    for i in range(n_steps):
        t, d = i * h, samples[i]
        k1 = rhs(t, x, d)
        k2 = rhs(t + h / 2, x + h / 2 * k1, d)
        k3 = rhs(t + h / 2, x + h / 2 * k2, d)
        k4 = rhs(t + h, x + h * k3, d)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[i + 1] = x[0:2]
    return out


# -- yardstick 2: one compiled function, the laws fused in by hand ---------------------
# Offsets into p, bound once from the layout (numba compiles them in as constants).
_C1, _L1, _L2, _K, _F0 = C.P_C1, C.P_LAMBDA1, C.P_LAMBDA2, C.P_K, C.P_F0
_GRID, _WIDTH, _SCALE, _AXIS = C.P_RBF_GRID, C.P_RBF_WIDTH, C.P_RBF_SCALE, C.P_RBF_AXIS
_RATE_W, _RATE_T, _DELTA = C.P_F, C.P_GAMMA, C.P_DELTA
_CENTRES, _FWIDTH = C.P_FUZZY_CENTRES, C.P_FUZZY_WIDTH


@numba.njit(cache=False)  # compiled before timing; the test loads this file as another module
def _fused_rhs(t, x, d, p, pl, ref, dx, fac):
    c1, l1, l2, k = p[_C1], p[_L1], p[_L2], p[_K]
    g = int(p[_GRID])
    inv_w2 = 1.0 / (p[_WIDTH] * p[_WIDTH])
    decay = math.exp(-k * t)
    qd0 = ref[0] * math.sin(ref[2] * t)
    qd1 = ref[1] * math.sin(ref[3] * t)
    dqd0 = ref[0] * ref[2] * math.cos(ref[2] * t)
    dqd1 = ref[1] * ref[3] * math.cos(ref[3] * t)
    e0, e1 = x[0] - qd0, x[1] - qd1
    de0, de1 = x[2] - dqd0, x[3] - dqd1
    f0, f1 = p[_F0] * decay, p[_F0 + 1] * decay
    s0 = 2.0 * de0 + (c1 + l1) * e0 + l2 * x[4] - f0
    s1 = 2.0 * de1 + (c1 + l1) * e1 + l2 * x[5] - f1
    e1e2 = e0 * (de0 + c1 * e0) + e1 * (de1 + c1 * e1)
    z = (x[0] / p[_SCALE], x[1] / p[_SCALE + 1], x[2] / p[_SCALE + 2], x[3] / p[_SCALE + 3])
    for a in range(g):
        c = p[_AXIS + a]
        for i in range(4):
            fac[i * g + a] = math.exp(-((z[i] - c) ** 2) * inv_w2)
    g0 = 0.0
    g1 = 0.0
    w = 6
    for i0 in range(g):
        for i1 in range(g):
            for i2 in range(g):
                for i3 in range(g):
                    phi = fac[i0] * fac[g + i1] * fac[2 * g + i2] * fac[3 * g + i3]
                    g0 += x[w] * phi
                    g1 += x[w + 1] * phi
                    dx[w] = p[_RATE_W] * phi * s0
                    dx[w + 1] = p[_RATE_W] * phi * s1
                    w += 2
    hh = np.empty(2)
    for axis in range(2):
        s = s0 if axis == 0 else s1
        m0 = math.exp(-(((s - p[_CENTRES]) / p[_FWIDTH]) ** 2))
        m1 = math.exp(-(((s - p[_CENTRES + 1]) / p[_FWIDTH]) ** 2))
        m2 = math.exp(-(((s - p[_CENTRES + 2]) / p[_FWIDTH]) ** 2))
        tot = m0 + m1 + m2
        o = w + 3 * axis
        hh[axis] = (x[o] * m0 + x[o + 1] * m1 + x[o + 2] * m2) / tot
        dx[o] = p[_RATE_T] * s * m0 / tot
        dx[o + 1] = p[_RATE_T] * s * m1 / tot
        dx[o + 2] = p[_RATE_T] * s * m2 / tot
    sing = e1e2 / (s0 * s0 + s1 * s1 + p[_DELTA] * p[_DELTA])
    ddqd0 = -ref[0] * ref[2] * ref[2] * math.sin(ref[2] * t)
    ddqd1 = -ref[1] * ref[3] * ref[3] * math.sin(ref[3] * t)
    u0 = -g0 + ddqd0 - 0.5 * ((c1 + l1) * de0 + l2 * e0 + k * f0 + s0 * sing + hh[0])
    u1 = -g1 + ddqd1 - 0.5 * ((c1 + l1) * de1 + l2 * e1 + k * f1 + s1 * sing + hh[1])
    dx[0] = x[2]
    dx[1] = x[3]
    dx[2] = u0 + d[0] - (pl[3] * x[2] + (pl[5] - 2 * pl[6]) * x[3]) - (pl[0] * x[0] + pl[2] * x[1])
    dx[3] = u1 + d[1] - ((pl[5] + 2 * pl[6]) * x[2] + pl[4] * x[3]) - (pl[2] * x[0] + pl[1] * x[1])
    dx[4] = e0
    dx[5] = e1


@numba.njit(cache=False)  # compiled before timing; the test loads this file as another module
def _fused_loop(x0, p, pl, ref, samples, n_steps, h):
    n = x0.size
    x = x0.copy()
    xt = np.empty(n)
    ks = np.empty((4, n))
    fac = np.empty(4 * int(p[_GRID]))
    out = np.empty((n_steps + 1, 2))
    out[0, 0] = x[0]
    out[0, 1] = x[1]
    for i in range(n_steps):
        t = i * h
        d = samples[i]
        for s in range(4):
            a = 0.0 if s == 0 else (h if s == 3 else 0.5 * h)
            for j in range(n):
                xt[j] = x[j] + (a * ks[s - 1, j] if s > 0 else 0.0)
            _fused_rhs(t + a, xt, d, p, pl, ref, ks[s], fac)
        for j in range(n):
            x[j] += h / 6.0 * (ks[0, j] + 2.0 * ks[1, j] + 2.0 * ks[2, j] + ks[3, j])
        out[i + 1, 0] = x[0]
        out[i + 1, 1] = x[1]
    return out


def compiled_fused(controller, plant, reference, samples, n_steps, h=STEP):
    """RK4 of the NBPIDGSMFC loop in one compiled function. Returns q, (n_steps+1, 2)."""
    x0 = np.concatenate([np.zeros(4), controller.initial_state])
    return _fused_loop(x0, controller.parameters, plant.as_array(), reference.as_array(),
                       samples, n_steps, h)


# -- the engine and python-control ----------------------------------------------------
def engine(controller, plant, reference, samples, n_steps, h=STEP):
    """The product engine; returns q, (n_steps+1, 2)."""
    raw = run_loop(controller, plant.as_array(), np.zeros(4), reference.as_array(), samples,
                   steps_per_sample=1, step=h, n_steps=n_steps, decimate=n_steps)
    return raw.plant_states[0:2].T


def python_control_rk4(controller, plant, reference, samples, n_steps, h=STEP):
    """The control.interconnect closed loop's right-hand side, stepped by the same RK4."""
    sys_ = closed_loop(controller, plant, reference)
    x = np.concatenate([np.zeros(4), controller.initial_state])
    out = np.empty((n_steps + 1, 2))
    out[0] = x[0:2]
    for i in range(n_steps):
        t = i * h
        u = np.array([samples[i, 0], samples[i, 1], plant.omega_z])
        k1 = sys_.dynamics(t, x, u)
        k2 = sys_.dynamics(t + h / 2, x + h / 2 * k1, u)
        k3 = sys_.dynamics(t + h / 2, x + h / 2 * k2, u)
        k4 = sys_.dynamics(t + h, x + h * k3, u)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[i + 1] = x[0:2]
    return out


def python_control_ivp(controller, plant, reference, samples, n_steps, h=STEP):
    """control.input_output_response as most users would call it (RK45, max_step = h)."""
    sys_ = closed_loop(controller, plant, reference)
    t = np.arange(n_steps + 1) * h
    u = np.vstack([samples[: n_steps + 1, 0], samples[: n_steps + 1, 1],
                   np.full(n_steps + 1, plant.omega_z)])
    x0 = np.concatenate([np.zeros(4), controller.initial_state])
    resp = control.input_output_response(sys_, t, u, x0, solve_ivp_method="RK45",
                                         solve_ivp_kwargs={"max_step": h})
    return resp


def _timed(fn, repeats=1):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


_BATCH_CHILD = """
import json, resource, sys, time
from gyroctl.batch import simulate_batch
from gyroctl.laws import ControllerDesign
n = int(sys.argv[1])
design = ControllerDesign(kind="nbpidgsmfc")
simulate_batch(design, 4)  # warm
out = {}
for key, workers in (("batch_1_worker_s", 1), ("batch_s", None)):
    start = time.perf_counter()
    res = simulate_batch(design, n, workers=workers)
    out[key] = time.perf_counter() - start
out["batch_diverged"] = int(res.diverged.sum())
out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""

_COLD_CHILD = """
import time
start = time.perf_counter()
import numpy as np
from gyroctl.simulation import simulate
simulate("nbpidgsmfc", t_final=0.01)
print(time.perf_counter() - start)
"""


def _child(code, *args, env=None):
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          env=env, check=True)
    return proc.stdout.strip().splitlines()[-1]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--batch-runs", type=int, default=BATCH_RUNS)
    args = parser.parse_args(argv)
    _, ctrl, plant, ref, samples, n = scenario()
    res = {"scenario": "nbpidgsmfc, t_final 20, rk4, step 1e-3, gaussian std 10 held 1e-3",
           "cpu_count": os.cpu_count()}

    engine(ctrl, plant, ref, samples, 10)  # warm: load from cache
    compiled_fused(ctrl, plant, ref, samples, 10)
    res["engine_single_s"], q_engine = _timed(lambda: engine(ctrl, plant, ref, samples, n), 7)
    res["compiled_fused_single_s"], q_fused = _timed(
        lambda: compiled_fused(ctrl, plant, ref, samples, n), 7)
    res["numpy_fused_single_s"], q_numpy = _timed(
        lambda: numpy_fused(ctrl, plant, ref, samples, n))
    res["python_control_single_s"], q_pc = _timed(
        lambda: python_control_rk4(ctrl, plant, ref, samples, n))
    res["python_control_ivp_s"], ivp = _timed(
        lambda: python_control_ivp(ctrl, plant, ref, samples, n))
    res["python_control_ivp_success"] = bool(ivp.success)
    res["max_abs_diff_vs_python_control"] = float(np.max(np.abs(q_engine - q_pc)))
    res["max_abs_diff_vs_compiled_fused"] = float(np.max(np.abs(q_engine - q_fused)))
    res["max_abs_diff_vs_numpy_fused"] = float(np.max(np.abs(q_engine - q_numpy)))
    res["speedup_vs_python_control"] = res["python_control_single_s"] / res["engine_single_s"]
    res["speedup_vs_numpy_fused"] = res["numpy_fused_single_s"] / res["engine_single_s"]
    res["engine_vs_compiled_fused"] = res["engine_single_s"] / res["compiled_fused_single_s"]

    batch = json.loads(_child(_BATCH_CHILD, str(args.batch_runs)))
    res["batch_runs"] = args.batch_runs
    res.update(batch)
    workers = os.cpu_count() or 1
    res["batch_parallel_efficiency"] = batch["batch_1_worker_s"] / batch["batch_s"] / workers

    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as work:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, MPLBACKEND="Agg")
        cold = float(_child(_COLD_CHILD, env=env))
        warm = float(_child(_COLD_CHILD, env=env))
        res["compile_s"] = cold - warm
        res["import_and_first_run_cold_s"] = cold
        res["import_and_first_run_warm_s"] = warm
        with tempfile.TemporaryDirectory() as cache2:
            env2 = dict(env, NUMBA_CACHE_DIR=cache2)
            for key, folder in (("reproduce_cold_s", "a"), ("reproduce_warm_s", "b")):
                start = time.perf_counter()
                subprocess.run([sys.executable, "-m", "gyroctl", "reproduce", "--out",
                                os.path.join(work, folder)], env=env2, check=True,
                               capture_output=True)
                res[key] = time.perf_counter() - start
    res["bench_peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        for key, value in res.items():
            print(f"{key:36s} {value}")


if __name__ == "__main__":
    main()
