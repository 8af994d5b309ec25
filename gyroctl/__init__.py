"""gyroctl: control of MEMS vibratory gyroscopes, built on python-control.

gyroctl implements and checks Chu, Fei and Hou, "Adaptive Neural Backstepping PID
Global Sliding Mode Fuzzy Control of MEMS Gyroscope", IEEE Access 7 (2019).
Everything works in the paper's dimensionless units (see :mod:`gyroctl.parameters`).
"""

from gyroctl._version import __version__
from gyroctl.config import Config, default_config_text, load_config
from gyroctl.errors import (
    ConfigError,
    ExitCode,
    GyroctlError,
    NegativeResult,
    NumericalFailure,
    ParameterError,
    UserError,
)
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    PAPER_PARAMETERS,
    DimensionlessParameters,
    PhysicalParameters,
    Scales,
    as_dimensionless,
)
from gyroctl.plant import (
    ModalAnalysis,
    Mode,
    gyroscope_acceleration,
    gyroscope_nlsys,
    gyroscope_statespace,
    modal_analysis,
)

# Names from the controller, simulation and analysis layers load on first use (PEP 562),
# so that "import gyroctl" and "gyroctl model" do not pay for compiling the laws.
_LAZY = {
    "Controller": "gyroctl.laws.design",
    "ControllerDesign": "gyroctl.laws.design",
    "global_offset": "gyroctl.laws.paper",
    "SPEC": "gyroctl.spec",
    "controller_kinds": "gyroctl.spec",
    "Reference": "gyroctl.sources",
    "Disturbance": "gyroctl.sources",
    "RateProfile": "gyroctl.sources",
    "Readout": "gyroctl.readout",
    "NoiseModel": "gyroctl.noise",
    "allan_deviation": "gyroctl.allan",
    "closed_loop": "gyroctl.systems",
    "initial_state": "gyroctl.systems",
    "controller_nlsys": "gyroctl.systems",
    "bpidgsmc": "gyroctl.systems",
    "nbpidgsmc": "gyroctl.systems",
    "nbpidgsmfc": "gyroctl.systems",
    "reference_source": "gyroctl.systems",
    "disturbance_source": "gyroctl.systems",
    "simulate": "gyroctl.simulation",
    "SimulationSettings": "gyroctl.simulation",
    "ClosedLoopResponse": "gyroctl.simulation",
    "simulate_batch": "gyroctl.batch",
    "Scenario": "gyroctl.scenario",
}


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'gyroctl' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "PAPER_DIMENSIONLESS",
    "PAPER_PARAMETERS",
    "Config",
    "ConfigError",
    "DimensionlessParameters",
    "ExitCode",
    "GyroctlError",
    "ModalAnalysis",
    "Mode",
    "NegativeResult",
    "NumericalFailure",
    "ParameterError",
    "PhysicalParameters",
    "Scales",
    "UserError",
    "__version__",
    "as_dimensionless",
    "default_config_text",
    "gyroscope_acceleration",
    "gyroscope_nlsys",
    "gyroscope_statespace",
    "load_config",
    "modal_analysis",
    *_LAZY,
]
