"""Validation of scalar and vector arguments, shared by every parameter class.

Each check returns the value normalised (``float`` or a tuple of floats) or raises a
:class:`~gyroctl.errors.ParameterError` naming the field and the value.
"""

from __future__ import annotations

import math

import numpy as np

from gyroctl.errors import ParameterError

__all__ = ["real_number", "real_vector"]


def real_number(name: str, value) -> float:
    """A finite real number (not a bool), as ``float``.

    Parameters
    ----------
    name : str
        The field, for the error message.
    value : object
        The value to check.

    Returns
    -------
    float
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ParameterError(name, value, "be a real number")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(name, value, "be finite")
    return value


def real_vector(name: str, value, size: int) -> tuple[float, ...]:
    """A sequence of ``size`` finite real numbers, as a tuple of floats.

    Parameters
    ----------
    name : str
        The field, for the error message.
    value : object
        The value to check.
    size : int
        Required length (2: one number per axis).

    Returns
    -------
    tuple of float
    """
    what = "two numbers, one per axis" if size == 2 else f"a sequence of {size} numbers"
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"be {what}") from None
    if len(out) != size:
        raise ParameterError(name, value, f"be {what}")
    if not all(math.isfinite(v) for v in out):
        raise ParameterError(name, value, "be finite")
    return out
