"""Strict JSON and output folders."""

import json
import math

import numpy as np
import pytest

from gyroctl import load_config
from gyroctl.app.folders import output_folder, write_run_record
from gyroctl.app.formats import dumps, strict, write_json
from gyroctl.errors import UserError


def _reject(constant):
    raise ValueError(f"non-strict JSON constant {constant}")


def test_non_finite_values_become_null():
    obj = {"a": math.nan, "b": [math.inf, -math.inf, 1.5], "c": np.float64("nan"),
           "d": np.array([1.0, np.nan]), "e": (1, 2), "f": 1 + 2j, "g": np.int64(3),
           "h": np.bool_(True)}
    text = dumps(obj)
    back = json.loads(text, parse_constant=_reject)
    assert back == {"a": None, "b": [None, None, 1.5], "c": None, "d": [1.0, None],
                    "e": [1, 2], "f": [1.0, 2.0], "g": 3, "h": True}


def test_unknown_type_is_a_type_error():
    with pytest.raises(TypeError):
        strict(object())


def test_write_json_is_atomic_and_strict(tmp_path):
    path = write_json(tmp_path / "x.json", {"v": math.nan})
    assert json.loads(path.read_text(), parse_constant=_reject) == {"v": None}
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


def test_output_folder_writes_complete_folder(tmp_path):
    out = tmp_path / "out"
    with output_folder(out) as tmp:
        assert not out.exists()  # nothing appears until complete
        (tmp / "a.txt").write_text("a")
        write_run_record(tmp, load_config(), "test", seed=5)
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "run.json"]
    record = json.loads((out / "run.json").read_text(), parse_constant=_reject)
    assert record["command"] == "test" and record["seed"] == 5
    assert record["config"]["gyroscope"]["mass"] == 1.8e-7
    assert record["gyroctl_version"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_output_folder_refuses_non_empty_without_force(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("precious")
    with pytest.raises(UserError, match=r"not empty.*--force"), output_folder(out):
        pass
    assert (out / "keep.txt").read_text() == "precious"


def test_output_folder_failure_keeps_old_contents(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("precious")
    with pytest.raises(RuntimeError), output_folder(out, force=True) as tmp:
        (tmp / "half.txt").write_text("half")
        raise RuntimeError("simulated failure")
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no temporary left


def test_output_folder_force_replaces_on_success(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("old")
    with output_folder(out, force=True) as tmp:
        (tmp / "new.txt").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == ["new.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_output_folder_refuses_a_file(tmp_path):
    path = tmp_path / "file"
    path.write_text("x")
    with pytest.raises(UserError, match="not a folder"), output_folder(path, force=True):
        pass
