"""The package installed as a study host installs it: `pip install ./export` (not editable) into a fresh environment
outside the checkout, then `python -m s2m.study build` from a recording and `analyze`, run from outside the checkout
too. The installed copy carries the contracts; nothing resolves into the checkout or site-packages by accident."""

import json
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from s2m import paths

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`

REPO = paths.repo()


def _install(tmp_path: Path) -> Path:
    """A venv with s2m copied in (no editable link); its dependencies are this environment's, read as plain paths
    after its own (no downloads)."""
    env = tmp_path / "env"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env)], check=True)
    site = next((env / "lib").glob("python*/site-packages"))
    (site / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    pip = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", "--target", str(site)]
    r = subprocess.run([*pip, str(REPO / "export")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (site / "s2m" / "_contracts" / "motion-layout.json").is_file()
    return env / "bin" / "python"


def test_a_plain_install_builds_and_analyzes_a_study_outside_the_checkout(tmp_path):
    py = _install(tmp_path)
    away = tmp_path / "elsewhere"
    away.mkdir()
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path), "S2M_STUDY_PASSWORD": "pw"}
    where = subprocess.run(
        [str(py), "-c", "import s2m.paths as p; print(p.__file__); print(p.contracts())"],
        cwd=away,
        env=env,
        capture_output=True,
        text=True,
    )
    assert where.returncode == 0, where.stderr
    installed, contracts = where.stdout.split()
    assert str(tmp_path / "env") in installed and str(tmp_path / "env") in contracts
    sample, models = REPO / "public/samples", REPO / "public/models"
    build = [
        *("-m", "s2m.study", "build", "--contrast", "s2m:jin", "--seconds", "10", "12", "--out", "study"),
        *("--condition", f"s2m={models / 's2m-small-frames'}", "--condition", f"jin={models / 'jin2019-small'}"),
        *("--recording", str(sample / "conversation.ogg"), str(sample / "conversation.txt")),
    ]
    r = subprocess.run([str(py), *build], cwd=away, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    spec = json.loads((away / "study/spec.json").read_text())
    assert spec["clips"][0]["frames"] == 360
    r = subprocess.run(
        [str(py), "-m", "s2m.study", "analyze", "study", "--simulate", "10"],
        cwd=away,
        env=env,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "power" in r.stdout
    # what needs the checkout says so, with the fix
    r = subprocess.run(
        [str(py), "-c", "import s2m.paths as p; p.repo()"], cwd=away, env=env, capture_output=True, text=True
    )
    assert r.returncode != 0 and "set S2M_REPO" in r.stderr
