"""Where the project's files are: the contracts, and the repository's assets (bundled models, samples, corpus,
vectors). The package works installed editable from the checkout (the checkout above it), installed into any
environment and run inside a checkout (the working directory's), or anywhere with S2M_REPO set. Paths a user passes
on a command line are theirs, relative to the working directory."""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

MARKER = Path("contracts") / "motion-layout.json"
PACKAGED_CONTRACTS = Path(__file__).resolve().parent / "_contracts"  # a non-editable install ships them here


class RepoNotFound(FileNotFoundError):
    pass


def _candidates() -> list[Path]:
    env = os.environ.get("S2M_REPO")
    if env:
        return [Path(env)]
    here = Path(__file__).resolve().parents[2]  # export/s2m/paths.py → the checkout (editable install)
    cwd = Path.cwd().resolve()
    return [here, cwd, *cwd.parents]


@cache
def repo() -> Path:
    """The S2M-Net Web checkout (its root)."""
    for c in _candidates():
        if (c / MARKER).is_file():
            return c
    raise RepoNotFound(
        "the S2M-Net Web checkout was not found (no contracts/motion-layout.json above the package or the working "
        "directory): run the command inside the checkout, or set S2M_REPO to its folder"
    )


def contracts() -> Path:
    """The contract files: S2M_CONTRACTS, else the checkout's the package lives in, else those an installed package
    carries, else the working directory's checkout's."""
    env = os.environ.get("S2M_CONTRACTS")
    if env:
        return Path(env)
    checkout = Path(__file__).resolve().parents[2] / "contracts"  # editable: the checkout's, never a stale copy
    if (checkout / MARKER.name).is_file():
        return checkout
    if (PACKAGED_CONTRACTS / MARKER.name).is_file():
        return PACKAGED_CONTRACTS
    return repo() / "contracts"


def models() -> Path:
    """The bundled models (public/models: ONNX + metadata, manifest.json)."""
    return repo() / "public" / "models"


def vectors() -> Path:
    """The shared test vectors both languages read (tests/vectors)."""
    return repo() / "tests" / "vectors"
