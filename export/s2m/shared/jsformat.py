"""Numbers printed as the TypeScript side prints them, so that both languages write the same text files."""

from __future__ import annotations

from decimal import ROUND_HALF_UP, Decimal


def to_fixed(x: float, digits: int) -> str:
    """JavaScript's x.toFixed(digits) for |x| < 1e21: the exact binary value rounded half away from zero.

    Python's format rounds ties to even (f"{0.03125:.4f}" is '0.0312', JavaScript gives '0.0313'), so a value whose
    exact decimal expansion ends in a 5 just past the last digit goes through Decimal; the rest through format."""
    x = float(x)
    if (x * 2 * 10**digits).is_integer() and not (x * 10**digits).is_integer():  # maybe a tie
        s = str(Decimal(x).quantize(Decimal(1).scaleb(-digits), rounding=ROUND_HALF_UP))
    else:
        s = f"{x:.{digits}f}"
    return s.lstrip("-") if x == 0 else s  # -0.0 prints as 0 in JavaScript; a small negative keeps its sign
