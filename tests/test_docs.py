"""The documentation: it builds without warnings, and its tutorials execute."""

import inspect
import os
import subprocess
import sys

from conftest import ROOT

import gyroctl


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
