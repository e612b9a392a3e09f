"""Every JSON file the package writes is strict JSON (RFC 8259: JSON.parse and every strict reader take it): a number
that is not finite — a correlation of a motion that does not move, a t-test without variance — is written as null,
which in the project's files means "not defined for this row" (docs/results/README.md). Python's json.dumps would
write NaN or Infinity, which are not JSON."""

from __future__ import annotations

import json
import math


def finite(value):
    """value with every non-finite float replaced by None (numpy scalars and arrays as Python numbers and lists),
    containers copied."""
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):
        return finite(value.tolist())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    return value


def dumps(value, **kw) -> str:
    """json.dumps of value with non-finite numbers as null; refuses anything else that is not JSON."""
    return json.dumps(finite(value), allow_nan=False, **kw)
