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
]
