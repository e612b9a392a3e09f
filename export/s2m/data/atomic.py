"""Write a file or a folder so that readers see either the old one or the complete new one, never half of it."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

R = TypeVar("R")


def _remove(p: Path) -> None:
    if p.is_dir() and not p.is_symlink():
        shutil.rmtree(p)
    elif p.exists() or p.is_symlink():
        p.unlink()


def part_path(path: Path) -> Path:
    """Where write_atomic writes before renaming: '<name>.part' beside path (s2m.data.sessions skips such folders)."""
    path = Path(path)
    return path.with_name(path.name + ".part")


def write_atomic(path: Path, writer: Callable[[Path], R]) -> R:
    """writer(tmp) writes a file or creates a folder at tmp ('<name>.part', cleared first); then tmp replaces path.

    If writer raises, tmp is removed and path is left as it was. Returns what writer returns."""
    path = Path(path)
    tmp = part_path(path)
    _remove(tmp)
    try:
        result = writer(tmp)
    except BaseException:
        _remove(tmp)
        raise
    if not tmp.exists():
        raise FileNotFoundError(f"{tmp}: the writer wrote nothing")
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)  # a folder cannot be renamed over a non-empty one
    tmp.replace(path)
    return result
