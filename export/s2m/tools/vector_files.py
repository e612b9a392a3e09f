"""Where the shared test vectors live (tests/vectors/) and how a fresh computation is compared with a committed one;
s2m.tools.vectors and the vector modules beside it (life_vector, meta_vector) read them from here."""

from __future__ import annotations

from s2m import paths

REPO = paths.repo()
OUT = REPO / "tests" / "vectors"


def differences(a, b, relative: float, absolute: float, path: str = "") -> list[str]:
    """Where two JSON trees differ: structure and non-numbers exactly, numbers within absolute + relative·|b|."""
    if isinstance(a, bool) or isinstance(b, bool) or not (isinstance(a, (int, float)) and isinstance(b, (int, float))):
        if isinstance(a, dict) and isinstance(b, dict):
            if a.keys() != b.keys():
                return [f"{path}: keys {sorted(a)} vs {sorted(b)}"]
            return [d for k in a for d in differences(a[k], b[k], relative, absolute, f"{path}.{k}")]
        if isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                return [f"{path}: {len(a)} vs {len(b)} items"]
            pairs = enumerate(zip(a, b, strict=True))
            return [d for i, (x, y) in pairs for d in differences(x, y, relative, absolute, f"{path}[{i}]")]
        return [] if a == b else [f"{path}: {a!r} vs {b!r}"]
    return [] if abs(a - b) <= absolute + relative * abs(b) else [f"{path}: {a!r} vs {b!r}"]
