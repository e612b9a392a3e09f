import subprocess
import sys
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def quick_corpus(tmp_path_factory) -> Path:
    """Two 40-second synthetic sessions (python -m s2m.data.synth --quick) and their samples."""
    root = tmp_path_factory.mktemp("corpus")
    for cmd in (
        ["-m", "s2m.data.synth", "--quick", "--out", str(root / "sessions")],
        [
            "-m",
            "s2m.data.build",
            "--sessions",
            str(root / "sessions"),
            "--out",
            str(root / "samples"),
            "--test-fraction",
            "0.25",
        ],
    ):
        subprocess.run([sys.executable, *cmd], check=True, capture_output=True)
    return root
