"""Numbers as the language writes them (no numpy here, so ``ptr fmt`` starts fast)."""
from __future__ import annotations

_INF = float("inf")


def fmt_number(x: float, digits: int | None = None) -> str:
    """Shortest decimal text that reads back to ``x`` (``digits``: round first)."""
    x = float(x)
    if x != x or x in (_INF, -_INF):  # never raises: a value that overflowed still prints
        return "nan" if x != x else ("inf" if x > 0 else "-inf")
    if digits is not None:
        x = round(x, digits)
    if x == 0.0:
        return "0"
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    text = repr(x)
    if "e" in text:
        mant, exp = text.split("e")
        return f"{mant}e{int(exp)}"
    return text
