"""What a training checkpoint holds beside the weights: every random state (per process) and the machine."""

from __future__ import annotations

import os
import platform
import random

import numpy as np
import torch


def rng_state(np_rng: np.random.Generator) -> dict:
    """Every random state training draws from, on this process: torch CPU and CUDA (all devices), the run's numpy
    generator, numpy's global state and Python's random."""
    return {
        "torch": torch.get_rng_state(),
        "cuda": torch.cuda.get_rng_state_all() if torch.cuda.is_available() else None,
        "numpy": np_rng.bit_generator.state,
        "numpy_global": np.random.get_state(),  # noqa: NPY002  (the legacy global state is what is saved here)
        "python": random.getstate(),
    }


def set_rng_state(st: dict, np_rng: np.random.Generator) -> None:
    """Restore what rng_state saved (older checkpoints hold only 'torch' and 'numpy')."""
    torch.set_rng_state(st["torch"].cpu())
    if st.get("cuda") is not None and torch.cuda.is_available():
        torch.cuda.set_rng_state_all([t.cpu() for t in st["cuda"]])
    np_rng.bit_generator.state = st["numpy"]
    if "numpy_global" in st:
        np.random.set_state(st["numpy_global"])  # noqa: NPY002  (restoring the legacy global state)
    if "python" in st:
        random.setstate(st["python"])


def gather(state: dict, world: int) -> list[dict]:
    """Every process's state, in rank order (a collective under DDP: every rank must call it)."""
    if world <= 1:
        return [state]
    out: list = [None] * world
    torch.distributed.all_gather_object(out, state)
    return out


def describe_machine(device: torch.device, world: int) -> dict:
    """The machine a run trains on, recorded in every checkpoint (s2m.model.export states it in the model metadata)."""
    return {
        "cpus": os.cpu_count(),
        "threads": torch.get_num_threads(),
        "processes": world,
        "device": device.type,
        "gpu": torch.cuda.get_device_name(device) if device.type == "cuda" else None,
        "platform": platform.platform(terse=True),
    }
