"""Output formats: the one home of every file format the command line writes.

* JSON (:func:`dumps`, :func:`write_json`), strict: see below;
* CSV (:func:`write_csv` for columns of numbers, :func:`write_table` for rows of mixed
  cells), one number per cell, empty for a non-finite value;
* figures (:func:`save_figure`), PNG;
* numbers in text (:func:`fmt`), for Markdown reports and terminal tables.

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

__all__ = ["dumps", "fmt", "save_figure", "strict", "write_csv", "write_json", "write_table"]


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


def write_csv(path: str | os.PathLike, header, columns) -> Path:
    """Write columns of numbers as CSV with a header row.

    Non-finite values are written as empty cells (the CSV counterpart of JSON's
    ``null``).

    Parameters
    ----------
    path : path-like
        Destination file.
    header : sequence of str
        Column names.
    columns : sequence of array_like
        One 1-D array per column, all of the same length.

    Returns
    -------
    pathlib.Path
    """
    import numpy as np

    path = Path(path)
    data = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    with path.open("w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(header) + "\n")
        for row in data:
            fh.write(",".join(repr(float(v)) if np.isfinite(v) else "" for v in row) + "\n")
    return path


def write_table(path: str | os.PathLike, header, rows) -> Path:
    """Write rows of mixed cells (strings and numbers) as CSV with a header row.

    Numbers are written with ``repr`` (round-trip exact); non-finite numbers and
    ``None`` as empty cells (the CSV counterpart of JSON's ``null``). One number per
    cell: a quantity with an interval is three columns.

    Parameters
    ----------
    path : path-like
        Destination file.
    header : sequence of str
        Column names.
    rows : iterable of sequences
        One sequence of cells per row, of the header's length.

    Returns
    -------
    pathlib.Path
    """
    import math

    def cell(value) -> str:
        if value is None:
            return ""
        if isinstance(value, str):
            if any(c in value for c in ',"\n'):
                return '"' + value.replace('"', '""') + '"'
            return value
        value = float(value)
        return repr(value) if math.isfinite(value) else ""

    path = Path(path)
    header = list(header)
    with path.open("w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(header) + "\n")
        for row in rows:
            row = list(row)
            if len(row) != len(header):
                raise ValueError(f"row of {len(row)} cells for {len(header)} columns")
            fh.write(",".join(cell(v) for v in row) + "\n")
    return path


def save_figure(fig, path: str | os.PathLike, *, dpi: int = 110) -> Path:
    """Write a matplotlib figure as PNG and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (from :mod:`gyroctl.plotting`).
    path : path-like
        Destination.
    dpi : int, optional
        Resolution [dots per inch].

    Returns
    -------
    pathlib.Path
    """
    import matplotlib.pyplot as plt

    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def fmt(value, spec: str = ".6g", *, missing: str = "-") -> str:
    """A number, or a sequence of numbers, as text; ``None`` as ``missing``.

    Parameters
    ----------
    value : float, sequence of float or None
        What to write.
    spec : str, optional
        Format specification of each number.
    missing : str, optional
        The text of an undefined value.

    Returns
    -------
    str
        Sequences are joined with ", ".
    """
    if value is None:
        return missing
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple | np.ndarray):
        return ", ".join(fmt(v, spec, missing=missing) for v in value)
    return format(value, spec)
