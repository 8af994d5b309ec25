"""The benchmark's two yardsticks compute the same closed loop as the engine.

They are hand-written copies of the laws (numpy, and one compiled function), kept only
as measuring instruments; this holds them to the product so that the benchmark's
ratios compare like with like.
"""

import importlib.util

import numpy as np
from conftest import ROOT

_spec = importlib.util.spec_from_file_location("bench", ROOT / "analysis" / "bench_simulation.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


def test_yardsticks_and_python_control_match_the_engine():
    _, ctrl, plant, ref, samples, n = bench.scenario(t_final=0.3)
    q_engine = bench.engine(ctrl, plant, ref, samples, n)
    # Same RK4, same operations up to summation order: agreement to rounding, far
    # inside 1e-9 over 300 steps (positions of order 1).
    np.testing.assert_allclose(bench.compiled_fused(ctrl, plant, ref, samples, n), q_engine,
                               atol=1e-9, rtol=0)
    np.testing.assert_allclose(bench.numpy_fused(ctrl, plant, ref, samples, n), q_engine,
                               atol=1e-9, rtol=0)
    np.testing.assert_allclose(bench.python_control_rk4(ctrl, plant, ref, samples, 50),
                               q_engine[:51], atol=1e-9, rtol=0)
