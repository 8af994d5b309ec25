"""Benchmark of long, streamed runs: memory against length, cost per simulated second.

1. Memory. The same loop (BPIDGSMC, the paper's reference and disturbance, RK4 at
   1e-3) over 1e5 and 1e7 steps, each keeping 1,000 points (``output_step`` = the
   horizon / 1000), each in a child process of its own so that its peak resident
   memory is its own; the peak traced by ``tracemalloc`` during the run is printed
   too. With streaming the two peaks agree: the memory does not grow with the length.
   ``--long`` adds a 1e8-step run (about 2 minutes).
2. Cost per simulated physical second. One physical second of the paper's device is
   1,000 dimensionless time units (omega0 = 1000 rad/s), 1e6 steps at 1e-3: the wall
   time of such a run of each built-in kind (after a warm-up that compiles it),
   keeping 1,000 points.

Run: ``python analysis/bench_streaming.py --json`` (about 2 minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

KINDS = ("bpidgsmc", "nbpidgsmc", "nbpidgsmfc", "pid", "smc", "lqr", "adaptive_smc")

_CHILD = """
import json, resource, sys, time, tracemalloc
import gyroctl
n_steps = int(sys.argv[1])
t_final = n_steps * 1e-3
gyroctl.simulate("bpidgsmc", t_final=2.0)  # compile (or load) the kernel first
tracemalloc.start()
start = time.perf_counter()
resp = gyroctl.simulate("bpidgsmc", t_final=t_final, output_step=t_final / 1000)
wall = time.perf_counter() - start
traced = tracemalloc.get_traced_memory()[1]
print(json.dumps({"steps": n_steps, "kept_points": int(resp.time.size),
                  "wall_s": wall, "traced_peak_mib": traced / 2**20,
                  "max_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "rms_error": resp.metrics["rms_error"]}))
"""


def memory(n_steps: int) -> dict:
    """Run the streamed loop of ``n_steps`` steps in a child process."""
    out = subprocess.run([sys.executable, "-c", _CHILD, str(n_steps)], check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout)


def cost_per_second(kind: str) -> dict:
    """Wall time of 1,000 time units (one physical second) of ``kind``."""
    import gyroctl

    gyroctl.simulate(kind, t_final=2.0)  # compile
    start = time.perf_counter()
    resp = gyroctl.simulate(kind, t_final=1000.0, output_step=1.0)
    wall = time.perf_counter() - start
    return {"kind": kind, "wall_s_per_simulated_s": wall,
            "steps_per_s": 1e6 / wall, "diverged": bool(resp.diverged)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument("--long", action="store_true", help="add a 1e8-step run")
    args = parser.parse_args(argv)
    lengths = [100_000, 10_000_000] + ([100_000_000] if args.long else [])
    report = {"memory": [], "cost": []}
    for n in lengths:
        print(f"memory: {n:.0e} steps ...", file=sys.stderr, flush=True)
        report["memory"].append(memory(n))
    for kind in KINDS:
        print(f"cost per simulated second: {kind} ...", file=sys.stderr, flush=True)
        report["cost"].append(cost_per_second(kind))
    small, big = report["memory"][0], report["memory"][1]
    report["rss_ratio_1e7_vs_1e5"] = big["max_rss_mib"] / small["max_rss_mib"]
    report["traced_ratio_1e7_vs_1e5"] = big["traced_peak_mib"] / small["traced_peak_mib"]
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for m in report["memory"]:
            print(f"{m['steps']:>11,} steps: {m['wall_s']:7.2f} s, peak RSS "
                  f"{m['max_rss_mib']:.0f} MiB, traced peak {m['traced_peak_mib']:.2f} MiB")
        for c in report["cost"]:
            print(f"{c['kind']:<13} {c['wall_s_per_simulated_s']:6.2f} s per simulated "
                  f"second ({c['steps_per_s']:,.0f} steps/s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
