"""The parameter specs: every tunable of gyroctl declared once.

From the declarations (:mod:`gyroctl.spec.declarations`) come the TOML schema and its
validation (:mod:`gyroctl.config`), ``gyroctl config``, the fields and checks of the
dataclasses (:func:`~gyroctl.spec.core.record`) and the nomenclature page of the
docs. A test holds each of them to the spec.
"""

from gyroctl.spec.core import Param, Selector, Spec, Table, Variant, markdown_reference, record
from gyroctl.spec.declarations import (
    CONTROLLER_KINDS,
    DISTURBANCE_KINDS,
    MAP_GAINS,
    PAPER_KINDS,
    SPEC,
)

__all__ = [
    "CONTROLLER_KINDS",
    "DISTURBANCE_KINDS",
    "MAP_GAINS",
    "PAPER_KINDS",
    "SPEC",
    "Param",
    "Selector",
    "Spec",
    "Table",
    "Variant",
    "controller_kinds",
    "markdown_reference",
    "record",
]


def controller_kinds() -> tuple[str, ...]:
    """The registered controller kinds (built-in and added), in registration order."""
    return SPEC.selectors["controller.kind"].names
