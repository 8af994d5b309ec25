"""The gain map: the checks of ``check-gains`` over a grid of two gains."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gyroctl.analysis.checks import check_names
from gyroctl.analysis.lmi import SOLVERS
from gyroctl.analysis.runner import CheckContext, evaluate_checks, verdict
from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign
from gyroctl.spec import MAP_GAINS

__all__ = ["GainMap", "gain_map"]


@dataclass(frozen=True)
class GainMap:
    """The checks over a grid of two gains.

    Parameters
    ----------
    x_gain, y_gain : str
        The ``[controller]`` keys varied.
    x, y : numpy.ndarray
        Grid values.
    design : ControllerDesign
        The design the map varies (marked on the figure).
    checks : tuple of str
        The checks evaluated at every point (:func:`check_names`).
    status : numpy.ndarray
        ``(len(y), len(x))`` strings: the verdict at each point (:func:`verdict`), or
        ``"invalid (<field>)"`` for gains the design rejects.
    check_status : dict
        Check name -> ``(len(y), len(x))`` statuses.
    check_value : dict
        Check name -> ``(len(y), len(x))`` values (NaN where none:
        ``robust_stability`` is checked for feasibility only).
    seconds : float
        Wall time [s].
    """

    x_gain: str
    y_gain: str
    x: np.ndarray
    y: np.ndarray
    design: ControllerDesign
    checks: tuple[str, ...]
    status: np.ndarray
    check_status: dict
    check_value: dict
    seconds: float

    def header(self) -> list[str]:
        """CSV header: ``x_gain, y_gain, status``, then each check's status and value."""
        cols = [self.x_gain, self.y_gain, "status"]
        for name in self.checks:
            cols += [f"{name}_status", f"{name}_value"]
        return cols

    def rows(self):
        """CSV rows, in :meth:`header` order (``x`` fastest)."""
        for j, yv in enumerate(self.y):
            for i, xv in enumerate(self.x):
                row = [float(xv), float(yv), self.status[j, i]]
                for name in self.checks:
                    row += [self.check_status[name][j, i], float(self.check_value[name][j, i])]
                yield row


def gain_map(
    design: ControllerDesign,
    x_gain: str,
    x_values,
    y_gain: str,
    y_values,
    *,
    context: CheckContext | None = None,
    solvers: Sequence[str] = SOLVERS,
) -> GainMap:
    """Run the checks of ``check-gains`` over a grid of two gains.

    Each point gets exactly the checks and statuses of :func:`evaluate_checks`, so it
    is ``feasible`` exactly where ``check-gains`` with those gains exits 0. Only the
    bisection of ``robust_stability``'s value is skipped (its feasibility LMI decides
    the status alone).

    Parameters
    ----------
    design : ControllerDesign
        The base design.
    x_gain, y_gain : str
        ``[controller]`` keys (the paper's symbols: ``"lambda1"``, ``"rho"``, ...), of
        :data:`gyroctl.spec.MAP_GAINS` and used by the design's kind.
    x_values, y_values : array_like
        Grid values of each gain.
    context : CheckContext, optional
        Plant, box, disturbance and settings (default: the defaults).
    solvers : sequence of str, optional
        Solvers to try.

    Returns
    -------
    GainMap
    """
    for field_name, key in (("x_gain", x_gain), ("y_gain", y_gain)):
        if key not in MAP_GAINS:
            raise ParameterError(field_name, key, "be one of " + ", ".join(MAP_GAINS))
        if not design.uses(key):
            raise ParameterError(field_name, key, f"be a gain that {design.kind} uses"
                                 + (" (its switching uses theta0, not rho)"
                                    if key == "rho" else ""))
    if x_gain == y_gain:
        raise ParameterError("y_gain", y_gain, "differ from x_gain")
    start = time.perf_counter()
    ctx = context or CheckContext()
    names = check_names(design)
    xs, ys = np.asarray(x_values, dtype=float), np.asarray(y_values, dtype=float)
    status = np.empty((ys.size, xs.size), dtype=object)
    check_status = {n: np.full(status.shape, "", dtype=object) for n in names}
    check_value = {n: np.full(status.shape, np.nan) for n in names}
    for j, yv in enumerate(ys):
        for i, xv in enumerate(xs):
            try:
                d = design.replace(**{x_gain: float(xv), y_gain: float(yv)})
            except ParameterError as exc:
                status[j, i] = f"invalid ({exc.field})"
                continue
            results = evaluate_checks(d, ctx, values=False, solvers=solvers)
            for res in results:
                check_status[res.name][j, i] = res.status
                if res.value is not None:
                    check_value[res.name][j, i] = res.value
            status[j, i] = verdict(results)
    return GainMap(x_gain, y_gain, xs, ys, design, names, status, check_status, check_value,
                   time.perf_counter() - start)
