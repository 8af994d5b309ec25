"""The documentation: it builds without warnings, and its tutorials execute."""

import inspect
import os
import subprocess
import sys

import pytest
from conftest import ROOT

import gyroctl


@pytest.mark.docs
def test_docs_build_strict_and_execute_tutorials(tmp_path):
    # -W: any warning fails; myst-nb is configured to fail on any cell error.
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q",
         str(ROOT / "docs"), str(tmp_path / "html"), "-d", str(tmp_path / "doctrees")],
        capture_output=True, text=True, env=env, timeout=1200,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert (tmp_path / "html" / "tutorials" / "gyroscope_model.html").exists()
    # The tutorials' figures are in the pages (a non-interactive backend would drop them).
    assert len(list((tmp_path / "html" / "_images").glob("*.png"))) >= 3


def test_every_public_callable_has_a_numpydoc_docstring():
    missing = []
    for name in gyroctl.__all__:
        obj = getattr(gyroctl, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        doc = inspect.getdoc(obj) or ""
        has_params = bool(inspect.signature(obj).parameters) if inspect.isfunction(obj) else True
        if not doc or (inspect.isfunction(obj) and has_params and "Parameters\n---" not in doc):
            missing.append(name)
    assert missing == []


def test_the_repository_stands_on_its_own():
    # No tracked file outside .ci/ cites the team's notes beside the repository. The
    # patterns are built from parts so that this file does not match itself.
    patterns = ("paper" + "-notes", ".." + "/shared")
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    hits = []
    for name in files:
        if name.startswith(".ci/"):
            continue
        try:
            text = (ROOT / name).read_text(encoding="utf-8")
        except (UnicodeDecodeError, FileNotFoundError):
            continue
        hits += [f"{name}: {p}" for p in patterns if p in text]
    assert hits == []
