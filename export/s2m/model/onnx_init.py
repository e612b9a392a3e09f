"""A generator's weights read back from its exported .onnx (s2m.model.export names every initializer after the
torch parameter it came from), so that a bundled model can seed a new training run without its checkpoint:

    python -m s2m.train.conv_gan --preset conv-gan-live --init public/models/s2m-conv-gan.onnx …

Every tensor of the generator's state must be in the file with the same shape; otherwise the file is refused by name
with what is missing or different. One exception: a generator with a noise input (sizes.noise) may start from one
without, its trunk's two input convolutions widened with zero weights for the noise channels, so it starts as the
model it came from and learns to use the noise.
"""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn


def generator_state(path: Path, generator: nn.Module) -> dict[str, torch.Tensor]:
    import onnx
    from onnx import numpy_helper

    try:
        graph = onnx.load(str(path)).graph
    except Exception as e:  # a truncated or foreign file
        raise ValueError(f"{path}: not a readable ONNX model ({e}); give the .onnx that s2m.model.export wrote") from e
    found = {t.name: numpy_helper.to_array(t) for t in graph.initializer}
    want = generator.state_dict()
    for k in _INPUT_CONVS:
        if k in found and k in want:
            found[k] = _widen(found[k], tuple(want[k].shape))
    missing = [k for k in want if k not in found]
    wrong = [
        f"{k} {list(found[k].shape)} (needs {list(v.shape)})"
        for k, v in want.items()
        if k in found and tuple(found[k].shape) != tuple(v.shape)
    ]
    if missing or wrong:
        parts = ([f"missing {', '.join(missing[:6])}{' …' if len(missing) > 6 else ''}"] if missing else []) + (
            [f"different shapes: {', '.join(wrong[:6])}"] if wrong else []
        )
        raise ValueError(
            f"{path}: its weights do not fit this generator ({'; '.join(parts)}); "
            "initialise from the float32 export of a model of the same structure and sizes (an int8 variant's "
            "weights are quantized)"
        )
    return {k: torch.from_numpy(found[k].copy()).to(v.dtype) for k, v in want.items()}


_INPUT_CONVS = ("trunk.down.weight", "trunk.direct.weight")  # [W, 36 (+ noise), kernel]


def _widen(w, shape: tuple):
    """An input convolution's weights with zero columns for input channels the file's model did not have."""
    import numpy as np

    if w.shape == shape or len(shape) != 3 or w.shape[0] != shape[0] or w.shape[2] != shape[2] or w.shape[1] > shape[1]:
        return w  # equal, or a difference the caller reports
    return np.concatenate([w, np.zeros((shape[0], shape[1] - w.shape[1], shape[2]), w.dtype)], axis=1)
