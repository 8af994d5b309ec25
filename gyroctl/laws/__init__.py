"""Controller laws: each written once as a compiled plain function, and their registry.

No python-control types and no I/O here: the systems (:mod:`gyroctl.systems`) and the
engine (:mod:`gyroctl.engine`) call these functions, and nothing copies them.

* :mod:`gyroctl.laws.registry`: the controller kinds (:func:`get`, :func:`kinds`);
* :mod:`gyroctl.laws.layout`: the layouts of the packed parameter and state vectors;
* :mod:`gyroctl.laws.design`: :class:`ControllerDesign` (gains by config key) and
  :class:`Controller` (a law ready to run);
* :mod:`gyroctl.laws.paper` and one module per kind (:mod:`~gyroctl.laws.bpidgsmc`,
  :mod:`~gyroctl.laws.nbpidgsmc`, :mod:`~gyroctl.laws.nbpidgsmfc`): the paper's laws,
  loaded (and compiled) on first use.
"""

from gyroctl.laws.design import Controller, ControllerDesign, as_design
from gyroctl.laws.layout import Layout
from gyroctl.laws.reference import sinusoid_reference
from gyroctl.laws.registry import ControllerKind, get, kinds, label

__all__ = [
    "Controller",
    "ControllerDesign",
    "ControllerKind",
    "Layout",
    "as_design",
    "get",
    "global_offset",
    "kinds",
    "label",
    "sinusoid_reference",
]


def __getattr__(name):
    # global_offset belongs to the paper's kinds; importing it compiles their blocks.
    if name == "global_offset":
        from gyroctl.laws.paper import global_offset

        return global_offset
    raise AttributeError(f"module 'gyroctl.laws' has no attribute {name!r}")
