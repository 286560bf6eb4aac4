"""Numbers as the language writes them (no numpy here, so ``ptr fmt`` starts fast)."""
from __future__ import annotations

_INF = float("inf")


def fmt_number(x: float, digits: int | None = None) -> str:
    """Shortest decimal text that reads back to ``x`` (``digits``: round first)."""
    x = float(x)
    if x - x != 0.0:  # inf or nan; never raises: a value that overflowed still prints
        return "nan" if x != x else ("inf" if x > 0 else "-inf")
    if digits is not None:
        if 0 <= digits <= 12 and 1e-4 <= abs(x) < 10.0 ** (15 - digits):
            # The same text, faster: '%.*f' rounds as round() does (correctly, to the nearest
            # decimal), and a decimal of at most 15 digits is its own shortest repr.
            text = "%.*f" % (digits, x)
            if "." in text:
                text = text.rstrip("0").rstrip(".")
            if text not in ("0", "-0") and abs(float(text)) >= 1e-4:
                return text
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
