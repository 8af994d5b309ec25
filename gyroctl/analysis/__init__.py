"""Frequency and robustness analysis of the gyroscope and its linearised loops, and the
gain checks.

* :mod:`~gyroctl.analysis.grids`: resonance-aware frequency grids and responses;
* :mod:`~gyroctl.analysis.norms`: stability and H-infinity norms, checked;
* :mod:`~gyroctl.analysis.plant_analysis`: the plant's Bode data, singular values,
  coupling and pole migration;
* :mod:`~gyroctl.analysis.linearisation`: the controllers linearised, and their loops;
* :mod:`~gyroctl.analysis.margins`: gain, phase and disk margins;
* :mod:`~gyroctl.analysis.loops`: every figure of a linearised loop;
* :mod:`~gyroctl.analysis.uncertainty`: the loops over an uncertain plant box;
* :mod:`~gyroctl.analysis.lmi`: LMIs with verified certificates (cvxpy);
* :mod:`~gyroctl.analysis.checks`, :mod:`~gyroctl.analysis.runner`,
  :mod:`~gyroctl.analysis.gainmap`: the gain checks, their runner and the gain map.

Everything is dimensionless (see :mod:`gyroctl.parameters`): frequencies in rad per
dimensionless time unit, gains as ratios of dimensionless quantities. The public
names of the modules are re-exported here.
"""

from gyroctl.analysis.checks import (
    GainCheckSettings,
    check_names,
    fuzzy_band,
    fuzzy_band_check,
    hinf_bound_check,
    ideal_fuzzy_switching,
    robust_stability_check,
    surface_decay_check,
    surface_matrix,
    switching_gain_check,
)
from gyroctl.analysis.gainmap import GainMap, gain_map
from gyroctl.analysis.grids import GridSettings, frequency_grid, frequency_response_array
from gyroctl.analysis.linearisation import (
    LinearLoop,
    design_loops,
    linear_controller,
    linear_loop,
    switching_slope,
    system_loop,
)
from gyroctl.analysis.lmi import CheckResult, decay_rate_lmi, hinf_bound_lmi, max_decay_rate
from gyroctl.analysis.loops import LoopAnalysis, analyze_loop
from gyroctl.analysis.margins import DiskMargin, disk_margin, siso_margins
from gyroctl.analysis.norms import hinf_norm, is_stable, peak_gains
from gyroctl.analysis.plant_analysis import (
    PlantAnalysis,
    analyze_plant,
    plant_io,
    pole_migration,
)
from gyroctl.analysis.runner import CheckContext, GainReport, evaluate_checks, run_checks, verdict
from gyroctl.analysis.uncertainty import UncertainBox, UncertaintyResult, evaluate_uncertainty

__all__ = [
    "CheckContext",
    "CheckResult",
    "DiskMargin",
    "GainCheckSettings",
    "GainMap",
    "GainReport",
    "GridSettings",
    "LinearLoop",
    "LoopAnalysis",
    "PlantAnalysis",
    "UncertainBox",
    "UncertaintyResult",
    "analyze_loop",
    "analyze_plant",
    "check_names",
    "decay_rate_lmi",
    "design_loops",
    "disk_margin",
    "evaluate_checks",
    "evaluate_uncertainty",
    "frequency_grid",
    "frequency_response_array",
    "fuzzy_band",
    "fuzzy_band_check",
    "gain_map",
    "hinf_bound_check",
    "hinf_bound_lmi",
    "hinf_norm",
    "ideal_fuzzy_switching",
    "is_stable",
    "linear_controller",
    "linear_loop",
    "max_decay_rate",
    "peak_gains",
    "plant_io",
    "pole_migration",
    "robust_stability_check",
    "run_checks",
    "siso_margins",
    "surface_decay_check",
    "surface_matrix",
    "switching_gain_check",
    "switching_slope",
    "system_loop",
    "verdict",
]
