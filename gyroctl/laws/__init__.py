"""Layer 3: each controller's mathematics written once, as compiled plain functions.

No python-control types and no I/O here: the systems (:mod:`gyroctl.systems`) and the
engine (:mod:`gyroctl.engine`) call these functions, and nothing copies them.
"""

from gyroctl.laws.controllers import N_OUTPUTS, bpidgsmc_law, nbpidgsmc_law, nbpidgsmfc_law
from gyroctl.laws.design import (
    CONFIG_KEYS,
    KINDS,
    LAWS,
    OUTPUT_NAMES,
    Controller,
    ControllerDesign,
    global_offset,
)
from gyroctl.laws.reference import sinusoid_reference

__all__ = [
    "CONFIG_KEYS",
    "KINDS",
    "LAWS",
    "N_OUTPUTS",
    "OUTPUT_NAMES",
    "Controller",
    "ControllerDesign",
    "bpidgsmc_law",
    "global_offset",
    "nbpidgsmc_law",
    "nbpidgsmfc_law",
    "sinusoid_reference",
]
