"""Model metadata (<name>.json beside <name>.onnx): validate, hash and stamp (s2m.model.metadata builds it).

The format is defined by contracts/model-meta.json; src/model/meta.ts validates
the same fields in the browser.
"""

from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path

from s2m.shared import contracts


class MetadataError(ValueError):
    """A metadata problem; `code` names which (the same codes as src/model/meta.ts, pinned by
    tests/vectors/meta-validation.json)."""

    def __init__(self, message: str, code: str = ""):
        super().__init__(message)
        self.code = code


def git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain"], capture_output=True, text=True, cwd=Path(__file__).parent
        ).stdout.strip()
        return out + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def default_motion_range() -> tuple[list[float], list[float]]:
    """Per-channel (min, max) degrees from the layout's joint limits, for all 132 channels."""
    lo, hi = [], []
    for j in contracts.load("motion-layout")["joints"]:
        for a, b in j["limitsDeg"]:
            lo.append(float(a))
            hi.append(float(b))
    n = contracts.load("motion-layout")["interlocutors"]
    return lo * n, hi * n


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def stamp(meta: dict, onnx_path: Path) -> dict:
    """Record which .onnx this metadata describes (its size and SHA-256)."""
    meta["onnxBytes"] = Path(onnx_path).stat().st_size
    meta["onnxSha256"] = file_sha256(onnx_path)
    return meta


def check_model_file(meta: dict, onnx_path: Path) -> None:
    """Raise MetadataError unless onnx_path is the file the metadata describes (size, then SHA-256)."""
    onnx_path = Path(onnx_path)
    if not onnx_path.exists():
        raise MetadataError(f"{onnx_path} is missing: the {meta['variant']} model its metadata describes")
    size = onnx_path.stat().st_size
    fix = "download or copy it again, or export the model and its metadata together (python -m s2m.model.export)"
    if size != meta["onnxBytes"]:
        raise MetadataError(
            f"{onnx_path} is {size} bytes but its metadata describes a {meta['variant']} model of "
            f"{meta['onnxBytes']} bytes (a truncated file, or another model or variant); {fix}"
        )
    if file_sha256(onnx_path) != meta["onnxSha256"]:
        raise MetadataError(
            f"{onnx_path} is not the {meta['variant']} model its metadata describes (SHA-256 differs: "
            f"another model or variant under this name); {fix}"
        )


def _validate_structure(sizes: dict, structures: dict) -> None:
    """The generator structure (sizes.arch) is known and its metadata states the sizes it needs."""
    arch = sizes.get("arch", "s2m") if isinstance(sizes, dict) else None
    known = sorted(k for k in structures if not k.startswith("$"))
    if arch not in known:
        raise MetadataError(
            f"sizes.arch is {arch!r}, a generator structure this code does not know ({', '.join(known)})", "arch"
        )
    lacking = [k for k in structures[arch] if not (isinstance(sizes.get(k), int) and sizes[k] > 0)]
    if lacking:
        raise MetadataError(
            f"sizes lacks {', '.join(lacking)} (positive integers), which a {arch!r} generator needs; "
            "export the model again with python -m s2m.model.export",
            "sizes",
        )


def _validate_causal(sizes: dict, rule: dict) -> None:
    """A causal generator states its lookahead (contracts/model-meta.json `causal`)."""
    fix = "export the model again with python -m s2m.model.export"
    causal = sizes.get("causal", False)
    if not isinstance(causal, bool):
        raise MetadataError(f"sizes.causal is {causal!r}; it must be true or false; {fix}", "causal")
    arch = sizes.get("arch", "s2m")
    if causal and arch not in rule["structures"]:
        raise MetadataError(
            f"sizes.causal is true for a {arch!r} generator, which is not built causal (only "
            f"{', '.join(rule['structures'])}); {fix}",
            "causal",
        )
    ahead, most = sizes.get("lookahead"), rule["maxLookahead"]
    if causal and not (isinstance(ahead, int) and not isinstance(ahead, bool) and 0 <= ahead <= most):
        raise MetadataError(
            f"sizes.lookahead is {ahead!r}; a causal generator must state the frames it sees ahead as an integer "
            f"from 0 to {most}; {fix}",
            "lookahead",
        )


def _validate_noise(sizes: dict, rule: dict) -> None:
    """sizes.noise, the channels of a take's noise input (contracts/model-meta.json `noise`)."""
    n, most = sizes.get("noise", 0), contracts.load("generator-io")["noise"]["maxChannels"]
    arch = sizes.get("arch", "s2m")
    if not (isinstance(n, int) and not isinstance(n, bool) and 0 <= n <= most):
        raise MetadataError(
            f"sizes.noise is {n!r}; it must be the noise input's channels, an integer from 0 to {most}; "
            "export the model again with python -m s2m.model.export",
            "noise",
        )
    if n and arch not in rule["structures"]:
        raise MetadataError(
            f"sizes.noise is {n} for a {arch!r} generator, which takes no noise input (only "
            f"{', '.join(rule['structures'])}); export the model again with python -m s2m.model.export",
            "noise",
        )


def _validate_head(meta: dict, mm: dict) -> None:
    """Format, required fields, variant and the .onnx file's hash and size."""
    if not isinstance(meta, dict):
        raise MetadataError("model metadata is not a JSON object", "object")
    if meta.get("format") != mm["format"]:
        raise MetadataError(f"unknown model format {meta.get('format')!r}; this code reads {mm['format']!r}", "format")
    missing = [k for k in mm["required"] if k not in meta]
    if missing:
        raise MetadataError(f"model metadata lacks {', '.join(missing)}", "missing")
    if meta["variant"] not in mm["variants"]:
        raise MetadataError(f"unknown model variant {meta['variant']!r}; known: {', '.join(mm['variants'])}", "variant")
    sha = meta["onnxSha256"]
    if not (isinstance(sha, str) and len(sha) == 64 and all(c in "0123456789abcdef" for c in sha)):
        raise MetadataError("onnxSha256 must be the 64 lower-case hex digits of the .onnx file's SHA-256", "sha")
    b = meta["onnxBytes"]
    if not (isinstance(b, int) and not isinstance(b, bool) and b > 0):
        raise MetadataError("onnxBytes must be the .onnx file's size in bytes (a positive integer)", "bytes")


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _validate_arrays(meta: dict) -> None:
    """The motion layout, and the feature statistics and motion range of the contracts' sizes."""
    if (meta.get("layout") or {}).get("channels") != contracts.all_channel_names():
        raise MetadataError("the model's motion layout differs from contracts/motion-layout.json", "layout")
    n_feat = len(contracts.load("features")["names"])
    stats = meta.get("featureStats") or {}
    for k in ("mean", "std"):
        if not isinstance(stats.get(k), list) or len(stats[k]) != n_feat:
            raise MetadataError(f"featureStats.{k} must hold {n_feat} values", "feature-stats")
    if any(not (_number(x) and x > 0) for x in stats["std"]):
        raise MetadataError("featureStats.std holds a value that is not positive (z-scores would divide by it)", "std")
    rng = meta.get("motionRange") or {}
    for k in ("min", "max"):
        if not isinstance(rng.get(k), list) or len(rng[k]) != contracts.MOTION_DIM:
            raise MetadataError(f"motionRange.{k} must hold {contracts.MOTION_DIM} values", "motion-range")


def validate(meta: dict) -> None:
    """Raise MetadataError naming the first problem (in the order of src/model/meta.ts validateMeta)."""
    mm = contracts.load("model-meta")
    _validate_head(meta, mm)
    _validate_structure(meta["sizes"], mm["structures"])
    _validate_causal(meta["sizes"], mm["causal"])
    _validate_noise(meta["sizes"], mm["noise"])
    _validate_arrays(meta)
