"""Strict JSON: the one place where gyroctl turns results into JSON.

JSON written by gyroctl is strict: it never holds ``NaN``, ``Infinity`` or
``-Infinity`` (which :mod:`json` writes by default, and which strict parsers reject).
A value that is undefined, infinite or not applicable is ``null``. numpy scalars and
arrays become numbers and lists, tuples become lists, complex numbers become
``[re, im]`` pairs.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path

import numpy as np

__all__ = ["dumps", "strict", "write_json"]


def strict(obj):
    """Return a copy of ``obj`` that :func:`json.dumps` can write with ``allow_nan=False``.

    Parameters
    ----------
    obj : object
        Nested dicts, lists, tuples, numbers (Python or numpy), strings, booleans,
        ``None``, numpy arrays, complex numbers, dataclasses and paths.

    Returns
    -------
    object
        The same structure with non-finite floats replaced by ``None``.

    Raises
    ------
    TypeError
        For an object of another type (a bug in the caller, not a user error).
    """
    if obj is None or isinstance(obj, bool | str):
        return obj
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        value = float(obj)
        return value if math.isfinite(value) else None
    if isinstance(obj, complex | np.complexfloating):
        return [strict(obj.real), strict(obj.imag)]
    if isinstance(obj, np.ndarray):
        return strict(obj.tolist())
    if isinstance(obj, dict):
        return {str(k): strict(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [strict(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        if hasattr(obj, "as_dict"):
            return strict(obj.as_dict())
        return strict(dataclasses.asdict(obj))
    raise TypeError(f"cannot write {type(obj).__name__} as JSON: {obj!r}")


def dumps(obj, *, indent: int | None = 2) -> str:
    """Serialise ``obj`` as strict JSON (see :func:`strict`).

    Parameters
    ----------
    obj : object
        What to write.
    indent : int or None, optional
        Indentation, as in :func:`json.dumps`.

    Returns
    -------
    str
    """
    return json.dumps(strict(obj), indent=indent, allow_nan=False)


def write_json(path: str | os.PathLike, obj, *, indent: int | None = 2) -> Path:
    """Write ``obj`` as strict JSON to ``path``, atomically (a temporary file renamed).

    Parameters
    ----------
    path : path-like
        Destination file.
    obj : object
        What to write.
    indent : int or None, optional
        Indentation.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    text = dumps(obj, indent=indent) + "\n"
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return path
