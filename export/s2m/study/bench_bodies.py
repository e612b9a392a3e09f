"""python -m s2m.study.bench_bodies [--kib 64] [--repeat 5]: milliseconds the study server takes to read request
bodies of the shapes an attacker chooses (s2m.study.jsonbody.parse: nesting scan, JSON with bounded numbers, strings
made well formed), at 1/4 and the whole size, beside the standard library's json.loads on the same bytes (the
baseline), and the ratio of the two sizes (about 4 when the cost is linear, 16 when it is quadratic). The goal: every
shape at 64 KB under 50 ms."""

from __future__ import annotations

import argparse
import contextlib
import json
import time

from s2m.study.jsonbody import BadBody, parse


def shapes(n: int) -> dict[str, bytes]:
    """Bodies of n bytes (about) that stress a JSON reader's string, escape and bracket handling."""
    half = n // 2
    return {
        "escaped quotes, unterminated": b'"' + b'\\"' * half,
        "escaped quotes": b'"' + b'\\"' * (half - 1) + b'"',
        "backslashes": b'"' + b"\\\\" * (half - 1) + b'"',
        "brackets in a string": b'["' + b"[{" * (half - 2) + b'"]',
        "deep nesting": b"[" * half + b"]" * half,
        "many strings": (b'"a",' * (n // 4))[:-1].join([b"[", b"]"]),
        "lone surrogates": b'{"c":"' + b"\\ud800" * (n // 6 - 2) + b'"}',
        "numbers": b"[" + b"1.5e3," * (n // 6 - 1) + b"1]",
    }


def best_ms(fn, raw: bytes, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        with contextlib.suppress(BadBody, ValueError, RecursionError):
            fn(raw)
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.study.bench_bodies", description=__doc__)
    ap.add_argument("--kib", type=int, default=64, help="the largest body (the server's limit is 64)")
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args(argv)
    n = 1024 * a.kib
    small, whole = shapes(n // 4), shapes(n)
    print(f"| shape | {n // 4096} KB ms | {n // 1024} KB ms | ratio | json.loads {n // 1024} KB ms | under 50 ms |")
    print("|---|---:|---:|---:|---:|---|")
    worst = 0.0
    for name in whole:
        q, w = best_ms(parse, small[name], a.repeat), best_ms(parse, whole[name], a.repeat)
        base = best_ms(json.loads, whole[name], a.repeat)
        worst = max(worst, w)
        print(f"| {name} | {q:.2f} | {w:.2f} | {w / max(q, 1e-3):.1f} | {base:.2f} | {'yes' if w < 50 else 'NO'} |")
    print(f"\nslowest shape at {n // 1024} KB: {worst:.1f} ms (goal ≤ 50 ms)")
    return 0 if worst < 50 else 1


if __name__ == "__main__":
    raise SystemExit(main())
