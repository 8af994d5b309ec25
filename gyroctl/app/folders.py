"""Output folders: the one place where the command line writes a ``--out DIR``.

A command that writes a folder

* refuses a non-empty ``DIR`` unless ``force=True`` (``--force``);
* writes everything into a temporary folder beside ``DIR`` and renames it to ``DIR``
  only when complete, so that a failure leaves ``DIR`` as it was (nothing already
  written is lost, nothing is left half-written);
* records what made it in ``DIR/run.json``: the gyroctl version, the resolved config,
  and whatever the command adds (seeds, engine, method, step).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import platform
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

from gyroctl._version import __version__
from gyroctl.app.formats import write_json
from gyroctl.errors import UserError

__all__ = ["output_folder", "run_record", "write_run_record"]


@contextlib.contextmanager
def output_folder(path: str | os.PathLike, *, force: bool = False) -> Iterator[Path]:
    """Context manager that yields a temporary folder to be renamed to ``path``.

    Parameters
    ----------
    path : path-like
        The output folder ``DIR``.
    force : bool, optional
        Replace a non-empty ``DIR``. Its old contents are removed only after the new
        folder is complete.

    Yields
    ------
    pathlib.Path
        The temporary folder to write into.

    Raises
    ------
    UserError
        If ``DIR`` exists and is not an empty folder and ``force`` is false, is a
        file, names no folder of its own (``.``, ``..``), or cannot be written.
    """
    final = Path(path)
    if final.name in ("", ".", "..") or final.resolve() == Path.cwd().resolve():
        raise UserError(f"--out {str(path)!r}: name a folder to create, not the current "
                        "folder or its parent")
    if final.exists() and not final.is_dir():
        raise UserError(f"--out {str(final)!r}: exists and is not a folder")
    if final.is_dir() and any(final.iterdir()) and not force:
        raise UserError(
            f"--out {str(final)!r}: folder is not empty (use --force to replace it)"
        )
    parent = final.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.tmp-", dir=parent))
        # mkdtemp makes the folder private (0700); results follow the umask instead.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)
    except OSError as exc:
        raise UserError(f"--out {str(final)!r}: cannot be written ({exc.strerror})") from None
    old = None
    try:
        yield tmp
        if final.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{final.name}.old-", dir=parent))
            os.replace(final, old / final.name)
        os.replace(tmp, final)
    except OSError as exc:
        if old is not None and not final.exists():
            os.replace(old / final.name, final)  # put the previous folder back
        raise UserError(f"--out {str(final)!r}: cannot be written ({exc.strerror})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


def run_record(config, command: str, **extra) -> dict:
    """What made an output folder, for ``run.json``.

    Parameters
    ----------
    config : gyroctl.config.Config
        The resolved configuration.
    command : str
        The command that ran (``"simulate"``, ``"reproduce"``, ...).
    **extra
        Anything else worth recording: seeds, engine, method, step.

    Returns
    -------
    dict
        JSON-ready record.
    """
    record = {
        "gyroctl_version": __version__,
        "command": command,
        "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "config_file": None if config.path is None else str(config.path),
        "config": config.resolved,
    }
    record.update(extra)
    return record


def write_run_record(folder: Path, config, command: str, **extra) -> Path:
    """Write :func:`run_record` to ``folder / "run.json"``.

    Parameters
    ----------
    folder : pathlib.Path
        The (temporary) output folder.
    config : gyroctl.config.Config
        The resolved configuration.
    command : str
        The command that ran.
    **extra
        Passed to :func:`run_record`.

    Returns
    -------
    pathlib.Path
    """
    return write_json(folder / "run.json", run_record(config, command, **extra))
