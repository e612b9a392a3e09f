"""Export the S2M-Net generator to ONNX with its metadata.

    python -m s2m.model.export --preset small [--checkpoint ckpt.pt] [--name s2m-small] [--out public/models]

Without --checkpoint the export is an *untrained* model of the real
architecture (seeded), and its metadata says trained: false.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from s2m import jsonfile, paths
from s2m.data.atomic import write_atomic
from s2m.model import metadata
from s2m.model.config import ModelConfig, preset
from s2m.model.factory import load_generator, make_generator
from s2m.model.training_info import training_info
from s2m.shared import contracts, meta

REPO = paths.repo()


class ParityError(RuntimeError):
    """The exported graph does not compute what the torch generator computes."""


class ContractError(RuntimeError):
    """The exported graph's inputs or outputs differ from contracts/generator-io.json."""


def _io_rows(values) -> list[tuple[str, str, list]]:
    """(name, type, shape) per graph input/output; a symbolic first axis is the batch 'B', others unknown '?'."""
    return [
        (v.name, v.type, [d if isinstance(d, int) else ("B" if i == 0 else "?") for i, d in enumerate(v.shape)])
        for v in values
    ]


def _same_shape(got: list, want: list) -> bool:
    return len(got) == len(want) and all(g == w or (g == "?" and w != "B") for g, w in zip(got, want, strict=True))


def contract_io(noise: int = 0) -> dict:
    """The contract's inputs and outputs, with the noise input [B, T, noise] of a generator that takes one."""
    io = contracts.load("generator-io")
    extra = [{"name": io["noise"]["name"], "dtype": "float32", "shape": ["B", io["windowFrames"], noise]}]
    return {**io, "inputs": io["inputs"] + (extra if noise else [])}


def _noise(gen: torch.nn.Module) -> int:
    return int(getattr(getattr(gen, "c", None), "noise", 0) or 0)


def check_io(path: Path, noise: int = 0) -> None:
    """Raise ContractError naming every difference between the graph's inputs/outputs and the contract's."""
    import onnxruntime as ort

    io = contract_io(noise)
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    dtype = {"float32": "tensor(float)"}
    diffs = []
    for kind, got in (("inputs", _io_rows(sess.get_inputs())), ("outputs", _io_rows(sess.get_outputs()))):
        want = [(w["name"], dtype[w["dtype"]], w["shape"]) for w in io[kind]]
        if [g[0] for g in got] != [w[0] for w in want]:
            diffs.append(f"{kind} are {[g[0] for g in got]}, the contract's {[w[0] for w in want]}")
            continue
        for g, w in zip(got, want, strict=True):
            if g[1] != w[1] or not _same_shape(g[2], w[2]):
                diffs.append(f"{kind[:-1]} {g[0]!r} is {g[1]} {g[2]}, the contract's {w[1]} {w[2]}")
    if not diffs:  # declared shapes may leave axes unknown: run it on the contract's inputs (batch 3)
        feed = {i["name"]: np.zeros([3 if d == "B" else d for d in i["shape"]], np.float32) for i in io["inputs"]}
        for o, got in zip(io["outputs"], sess.run(None, feed), strict=True):
            want = [3 if d == "B" else d for d in o["shape"]]
            if list(got.shape) != want:
                diffs.append(f"output {o['name']!r} has shape {list(got.shape)} at batch 3, the contract's {want}")
    if diffs:
        raise ContractError(
            "the generator's ONNX interface differs from contracts/generator-io.json: "
            + "; ".join(diffs)
            + "; nothing written (the app feeds exactly the contract's inputs)"
        )


def export_onnx(gen: torch.nn.Module, path: Path, opset: int = 17) -> None:
    gen.eval()
    n = _noise(gen)
    io = contract_io(n)
    T = io["windowFrames"]
    speech = torch.zeros(2, T, contracts.SPEECH_DIM)
    marking = torch.zeros(2, T, contracts.MARKING_DIM)
    names_in = [i["name"] for i in io["inputs"]]
    names_out = [o["name"] for o in io["outputs"]]
    with torch.no_grad():
        torch.onnx.export(
            gen,
            (speech, marking, torch.zeros(2, T, n)) if n else (speech, marking),
            str(path),
            input_names=names_in,
            output_names=names_out,
            dynamic_axes={n: {0: "B"} for n in names_in + names_out},
            opset_version=opset,
            dynamo=False,
        )


def check_parity(gen: torch.nn.Module, path: Path, batch_sizes=(1, 3, 5), seed: int = 0) -> float:
    """Max |onnxruntime − torch| over random inputs at batch sizes other than the export's (2)."""
    import onnxruntime as ort

    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(seed)
    worst = 0.0
    gen.eval()
    n = _noise(gen)
    for b in batch_sizes:
        s = rng.standard_normal((b, contracts.WINDOW, contracts.SPEECH_DIM)).astype(np.float32)
        m = (rng.random((b, contracts.WINDOW, contracts.MARKING_DIM)) > 0.5).astype(np.float32)
        z = rng.standard_normal((b, contracts.WINDOW, n)).astype(np.float32)
        inputs = (s, m, z) if n else (s, m)
        with torch.no_grad():
            ref = gen(*map(torch.from_numpy, inputs)).numpy()
        names = [i["name"] for i in contract_io(n)["inputs"]]
        got = sess.run(["motion"], dict(zip(names, inputs, strict=True)))[0]
        worst = max(worst, float(np.abs(ref - got).max()))
    return worst


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.model.export", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--preset", default="small")
    ap.add_argument("--checkpoint", type=Path, help="a training checkpoint; omit for an untrained export")
    ap.add_argument("--name", help="file stem (default s2m-<preset>[-untrained])")
    ap.add_argument("--out", type=Path, default=REPO / "public" / "models")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--make-default", action="store_true", help="name this model in <out>/manifest.json as the app's default"
    )
    ap.add_argument(
        "--make-live",
        action="store_true",
        help="name this model in <out>/manifest.json as live mode's generator (a causal one: --preset conv-gan-live)",
    )
    ap.add_argument("--metrics", type=Path, help="metrics.json written by s2m.eval.evaluate, stored in the metadata")
    ap.add_argument(
        "--live-edge",
        type=Path,
        help="the JSON s2m.tools.live_edge printed for this model (its live-mode measures), stored in the metadata",
    )
    ap.add_argument(
        "--data-description",
        help="what the model was trained on, in words (shown in the app); default: "
        "the corpus's sessions and minutes, from the checkpoint's data summary and the corpus's stats.json",
    )
    ap.add_argument(
        "--data",
        type=Path,
        default=REPO / "data" / "samples",
        help="the corpus samples the checkpoint was trained on (for its digest, when the checkpoint lacks it)",
    )
    ap.add_argument(
        "--join",
        choices=["algorithm1", "crossfade"],
        help="how the app joins windows: the paper's Algorithm 1 or the crossfade (s2m.shared.post); default "
        "Algorithm 1 "
        "for the paper's seq2seq generators, the crossfade for the convolutional ones (s2m.model.conv_gan), which are "
        "trained and selected with it",
    )
    ap.add_argument(
        "--machine",
        help="what it was trained on, in words (stored as given); default: the machine the checkpoint records",
    )
    return ap


def _metrics(path: Path | None, live_edge: Path | None = None) -> dict:
    """s2m.eval.evaluate's metrics.json as the metadata stores it: this model's row (its first), the ground truth,
    the references' headline numbers; and s2m.tools.live_edge's measures as `liveEdge`."""
    edge = {}
    if live_edge:
        e = json.loads(live_edge.read_text())
        edge = {
            "liveEdge": {
                **{k: e[k] for k in ("split", "lookahead", "tick", "truth", "offline", "live")},
                "command": "python -m s2m.tools.live_edge --model <this model>",
            }
        }
    if not path:
        return edge
    ev = json.loads(path.read_text())
    return {
        **edge,
        "test": ev["methods"][ev["first"]],
        "groundTruth": ev["ground_truth"],
        "tolerance": ev["tolerance"],
        "others": {
            k: {m: v[m] for m in ("l2", "fd_pose", "fd_vel", "energy_ratio") if m in v}
            for k, v in ev["methods"].items()
            if k != ev["first"]
        },
        "testFrames": ev["test_frames"],
        "command": "python -m s2m.eval.evaluate --model <this model>",
    }


@dataclass
class Source:
    """What is exported: the generator, its configuration and the statistics its metadata carries."""

    gen: torch.nn.Module
    cfg: ModelConfig
    trained: bool
    preset: str
    training: dict
    metrics: dict
    stats: tuple


def _trained(a) -> Source:
    ck = torch.load(a.checkpoint, map_location="cpu", weights_only=False)
    st = ck["data"]
    return Source(
        gen=load_generator(ck),
        cfg=ModelConfig.from_dict(ck["config"]["model"]),
        trained=True,
        preset=ck["config"].get("preset", a.preset),
        training=training_info(ck, a.checkpoint, a.data, a.data_description, a.machine),
        metrics=_metrics(a.metrics, a.live_edge),
        stats=(st["feature_mean"], st["feature_std"], st["motion_min"], st["motion_max"]),
    )


def _untrained(a) -> Source:
    torch.manual_seed(a.seed)
    cfg = preset(a.preset)
    return Source(
        gen=make_generator(cfg),
        cfg=cfg,
        trained=False,
        preset=a.preset,
        training={"data": f"none: untrained export of the real architecture (random weights, seed {a.seed})"},
        metrics={},
        stats=([0.0] * contracts.SPEECH_DIM, [1.0] * contracts.SPEECH_DIM, *meta.default_motion_range()),
    )


def _write_onnx(src: Source, name: str, join: str | None, tmp: Path) -> dict:
    """The graph, checked against torch, and its metadata (validated)."""
    export_onnx(src.gen, tmp)
    check_io(tmp, src.cfg.noise)
    err = check_parity(src.gen, tmp)
    if err > 1e-5:
        raise ParityError(f"onnxruntime differs from torch by {err:.2e} (> 1e-5); nothing written")
    fmean, fstd, mmin, mmax = src.stats
    md = metadata.build(
        name=name,
        preset=src.preset,
        cfg=src.cfg,
        trained=src.trained,
        feature_mean=fmean,
        feature_std=fstd,
        motion_min=mmin,
        motion_max=mmax,
        training=src.training,
        metrics=src.metrics,
    )
    md["exportParityMaxAbs"] = err
    md["post"]["join"] = join or ("crossfade" if src.cfg.arch in ("conv-gan", "tokens") else "algorithm1")
    meta.stamp(md, tmp)
    meta.validate(md)
    return md


def update_manifest(path: Path, roles: dict[str, str]) -> None:
    """Name a model in manifest.json for some roles ('default': the app's model; 'live': live mode's), keeping the
    others."""
    current = json.loads(path.read_text()) if path.exists() else {}
    write_atomic(path, lambda tmp: tmp.write_text(jsonfile.dumps({**current, **roles}) + "\n"))


def main(argv=None) -> int:
    a = _parser().parse_args(argv)
    src = _trained(a) if a.checkpoint else _untrained(a)
    if a.make_live and not src.cfg.causal:
        print(
            f"error: --make-live: preset {src.preset!r} is not causal; live mode shows each window's newest frames, "
            "which a causal generator computes like any other (train one with --preset conv-gan-live)",
            file=sys.stderr,
        )
        return 1
    name = a.name or f"s2m-{src.preset}" + ("" if src.trained else "-untrained")
    a.out.mkdir(parents=True, exist_ok=True)
    onnx_path, json_path = a.out / f"{name}.onnx", a.out / f"{name}.json"
    try:
        md = write_atomic(onnx_path, lambda tmp: _write_onnx(src, name, a.join, tmp))
    except (ParityError, ContractError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    write_atomic(json_path, lambda tmp: tmp.write_text(jsonfile.dumps(md, indent=1) + "\n", encoding="utf-8"))
    roles = [k for k, on in (("default", a.make_default), ("live", a.make_live)) if on]
    if roles:
        update_manifest(a.out / "manifest.json", {k: name for k in roles})
    size = onnx_path.stat().st_size / 1e6
    print(f"wrote {onnx_path} ({size:.1f} MB) and {json_path.name}; parity vs torch {md['exportParityMaxAbs']:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
