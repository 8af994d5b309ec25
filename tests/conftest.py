"""Shared fixtures. Every expected value in these tests says where it comes from."""

import contextlib
import io
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class Completed:
    """What a command-line run returned, like subprocess.CompletedProcess."""

    args: tuple
    returncode: int
    stdout: str
    stderr: str


@pytest.fixture
def run_cli(tmp_path):
    """Run the ``gyroctl`` command line in-process, through ``main(argv)``.

    The arguments, the working folder, standard output, standard error and the exit
    code are a user's (argparse's own exits, ``--help`` and usage errors, included).
    """
    from gyroctl.app.cli import main

    def run(*args, cwd=None):
        out, err = io.StringIO(), io.StringIO()
        here = os.getcwd()
        os.chdir(cwd or tmp_path)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    code = main(list(args))
                except SystemExit as exc:  # argparse: --help, --version, usage errors
                    code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None
                                                                       else 2)
        finally:
            os.chdir(here)
        return Completed(args, int(code), out.getvalue(), err.getvalue())

    return run


@pytest.fixture
def run_process(tmp_path):
    """Run ``python -m gyroctl`` in a subprocess, as a user's shell would (slow)."""

    def run(*args, cwd=None):
        env = dict(os.environ)
        env.setdefault("MPLBACKEND", "Agg")
        return subprocess.run(
            [sys.executable, "-m", "gyroctl", *args],
            capture_output=True, text=True, cwd=cwd or tmp_path, env=env, timeout=600,
        )

    return run
