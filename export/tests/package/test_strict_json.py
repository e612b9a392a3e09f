"""Every JSON file in the repository is strict JSON (RFC 8259): no NaN or Infinity, which JSON.parse and every strict
reader refuse; the package's writer (s2m.jsonfile) writes a value that is not defined as null."""

import json
import math
import subprocess

import numpy as np
import pytest

from s2m import jsonfile, paths


def refuse(name: str):
    raise ValueError(f"{name} is not JSON")


def test_every_committed_json_file_is_strict():
    repo = paths.repo()
    files = subprocess.run(["git", "ls-files", "*.json"], cwd=repo, capture_output=True, text=True, check=True)
    names = [n for n in files.stdout.split() if (repo / n).is_file()]
    assert len(names) > 20
    bad = []
    for n in names:
        try:
            json.loads((repo / n).read_text(encoding="utf-8"), parse_constant=refuse)
        except ValueError as e:
            bad.append(f"{n}: {e}")
    assert bad == []


def test_the_writer_makes_undefined_numbers_null():
    text = jsonfile.dumps({"r": float("nan"), "x": [np.float64("inf"), np.arange(2)], "ok": 1.5})
    assert json.loads(text, parse_constant=refuse) == {"r": None, "x": [None, [0, 1]], "ok": 1.5}
    with pytest.raises(TypeError):
        jsonfile.dumps({"f": object()})  # anything else that is not JSON is still refused
    assert math.isnan(float("nan"))  # (the values themselves stay NaN in memory)
