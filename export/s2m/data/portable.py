"""Numerics that give the same bytes on every x86-64 machine, for the commands whose output is compared by digest
(the synthetic corpus: s2m.data.synth, s2m.data.build).

What can differ between two x86-64 machines running the same wheels:

* numpy picks SIMD loops at run time. On a CPU with AVX-512 (X86_V4 and above) its float64 exp, log, sin, cos,
  power … come from numpy's own AVX-512 code rather than glibc's libm, and differ in the last bits. Capping the
  dispatch at X86_V3 (AVX2 + FMA, which every x86-64 server CPU of the last ten years has) gives every machine the
  same loops. Measured here: X86_V2 and X86_V3 loops give the same corpus bytes.
* OpenBLAS picks its kernels by CPU and splits work over threads. The corpus's maths is the same under the
  Haswell, Sandybridge and Prescott kernels and one or two threads (tested); one thread is pinned anyway.
* eSpeak NG seeds its breath noise from the clock (s2m.data.tts reseeds it per utterance).

Tolerances for comparing floats that go through these paths elsewhere (test vectors) are in
contracts/tolerances.json.
"""

from __future__ import annotations

import os
import sys

PINNED = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}
_MARK = "S2M_PINNED_NUMERICS"


def is_pinned() -> bool:
    return os.environ.get(_MARK) == "1" and all(os.environ.get(k) == v for k, v in PINNED.items())


def reexec_pinned() -> None:
    """Restart this command line with the pins set, unless they are set already. numpy reads its dispatch cap
    once, at import, so a running process cannot change it: call this first thing in a command's __main__."""
    if is_pinned():
        return
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable, *sys.orig_argv[1:]], {**os.environ, **PINNED, _MARK: "1"})
