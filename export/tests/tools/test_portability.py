"""The same results on another x86-64 machine: the committed vectors and the synthetic corpus recomputed under other
numerics (another OpenBLAS kernel, other thread counts, numpy's baseline SIMD loops instead of AVX2), compared with
contracts/tolerances.json (vectors) and byte for byte (corpus) against what is committed."""

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from s2m import paths
from s2m.data.build import corpus_digest

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`

REPO = paths.repo()
CORPUS = json.loads((REPO / "tests/vectors/corpus.json").read_text())

# Other numerics than this machine's defaults: what another CPU family or a one-core container would pick.
VARIANTS = {
    "baseline-simd+prescott+1-thread": {
        "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
        "OPENBLAS_CORETYPE": "Prescott",
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
    },
    "sandybridge+2-threads": {"OPENBLAS_CORETYPE": "Sandybridge", "OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"},
}
_DROP = ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE", "S2M_PINNED_NUMERICS")


def _env(variant: dict) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in _DROP}
    return {**env, **variant}


def _python(code: str, variant: dict) -> str:
    r = subprocess.run([sys.executable, "-c", code], env=_env(variant), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


def test_the_variants_really_change_the_numerics():
    """numpy obeys the SIMD cap (else the corpus test below would compare a machine with itself)."""
    code = "from numpy._core._multiarray_umath import __cpu_features__ as f; print(f['X86_V3'])"
    assert _python(code, VARIANTS["baseline-simd+prescott+1-thread"]).strip() == "False"


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_vectors_are_current_under_other_numerics(variant):
    code = "import json; from s2m.tools.vectors import freshness; print(json.dumps(freshness()))"
    diffs = json.loads(_python(code, VARIANTS[variant]))
    assert not any(diffs.values()), diffs


def _samples_digest(folder: Path) -> str:
    h = hashlib.sha256()
    for f in sorted(p for p in folder.rglob("*") if p.is_file()):
        h.update(f.relative_to(folder).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def _build_in_process(root: Path, variant: dict, recipe: str = "espeak") -> None:
    """synth + build called in one plain process under `variant` (no pinning re-exec: the maths itself must not
    depend on the numerics)."""
    code = (
        "import sys; from s2m.data import synth, build; "
        f"synth.main(['--quick', '--recipe', {recipe!r}, '--out', {str(root / 'sessions')!r}]); "
        f"build.main(['--sessions', {str(root / 'sessions')!r}, '--out', {str(root / 'samples')!r}, "
        "'--test-fraction', '0.25'])"
    )
    _python(code, variant)


def test_quick_corpus_digest_is_the_committed_one(quick_corpus):
    """The two-session corpus (both voices' genders) built by the command line is, to the byte, the one committed in
    tests/vectors/corpus.json: a machine that builds another corpus fails here."""
    assert corpus_digest(sorted((quick_corpus / "sessions").iterdir())) == CORPUS["quick"]["sessions"]
    assert _samples_digest(quick_corpus / "samples") == CORPUS["quick"]["samples"]


def test_varied_quick_corpus_digest_is_the_committed_one(quick_varied):
    """The varied recipe too: its engines (Flite, Festival, Piper in WASM) and augmentation, to the byte."""
    assert corpus_digest(sorted((quick_varied / "sessions").iterdir())) == CORPUS["quick_varied"]["sessions"]
    assert _samples_digest(quick_varied / "samples") == CORPUS["quick_varied"]["samples"]


def test_varied_corpus_is_byte_identical_under_other_numerics(tmp_path):
    """Under the numerics furthest from this machine's (numpy's baseline loops, Prescott BLAS kernels)."""
    _build_in_process(tmp_path, VARIANTS["baseline-simd+prescott+1-thread"], "varied")
    assert corpus_digest(sorted((tmp_path / "sessions").iterdir())) == CORPUS["quick_varied"]["sessions"]
    assert _samples_digest(tmp_path / "samples") == CORPUS["quick_varied"]["samples"]


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_corpus_is_byte_identical_under_other_numerics(variant, tmp_path):
    _build_in_process(tmp_path, VARIANTS[variant])
    assert corpus_digest(sorted((tmp_path / "sessions").iterdir())) == CORPUS["quick"]["sessions"]
    assert _samples_digest(tmp_path / "samples") == CORPUS["quick"]["samples"]


def test_shipped_model_was_trained_on_the_corpus_this_code_builds():
    """The default corpus's digest (`npm run evaluate` rebuilds it) is the one the bundled model records."""
    manifest = json.loads((REPO / "public/models/manifest.json").read_text())
    meta = json.loads((REPO / "public/models" / f"{manifest['default']}.json").read_text())
    assert meta["training"]["samples"]["digest"] == CORPUS["full"]["sessions"]
