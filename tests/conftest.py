"""Shared fixtures. Every expected value in these tests says where it comes from."""

import os
import subprocess
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def run_cli(tmp_path):
    """Run the installed ``gyroctl`` command line in a subprocess, as a user would."""

    def run(*args, cwd=None, stdin=None):
        env = dict(os.environ)
        env.setdefault("MPLBACKEND", "Agg")
        return subprocess.run(
            [sys.executable, "-m", "gyroctl", *args],
            capture_output=True, text=True, cwd=cwd or tmp_path, env=env, input=stdin,
            timeout=600,
        )

    return run
