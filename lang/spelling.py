"""'Did you mean …?': the words nearest to a word typed wrong.

One measure for every hint of the language (statement words, operators, settings, units,
hand actions, fit kinds, export formats, macro names, node names): the optimal string
alignment distance (Levenshtein's insertions, deletions and substitutions, and the swap
of two neighbours, each counting 1), so that ``nwe`` is one step from ``new`` and
``inversee`` one from ``inverse``.  A word is close when it is within

* 1 step for words of up to 4 letters, 2 up to 8, 3 beyond (a 1- or 2-letter word only
  gets a hint for a swap of its letters: every short word is near every other), or
* it begins with what was typed (3 letters at least): ``constr`` → ``construct``.

Nothing is offered when nothing is close.
"""
from __future__ import annotations

from collections.abc import Iterable

__all__ = ["distance", "allowance", "close", "did_you_mean"]


def allowance(word: str) -> int:
    n = len(word)
    return 0 if n <= 2 else 1 if n <= 4 else 2 if n <= 8 else 3


def distance(a: str, b: str, limit: int | None = None) -> int:
    """The optimal string alignment distance of ``a`` and ``b``; with ``limit``, any value
    above ``limit`` is returned as ``limit + 1`` (and found sooner)."""
    if a == b:
        return 0
    la, lb = len(a), len(b)
    cap = (max(la, lb) if limit is None else limit) + 1
    if abs(la - lb) >= cap:
        return cap
    prev2: list[int] | None = None
    prev = list(range(lb + 1))
    for i in range(1, la + 1):
        cur = [i] + [0] * lb
        ca = a[i - 1]
        best = cur[0]
        for j in range(1, lb + 1):
            cb = b[j - 1]
            v = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb))
            if prev2 is not None and i > 1 and j > 1 and ca == b[j - 2] and a[i - 2] == cb:
                v = min(v, prev2[j - 2] + 1)
            cur[j] = v
            if v < best:
                best = v
        if best >= cap:
            return cap
        prev2, prev = prev, cur
    return min(prev[lb], cap)


def close(word: str, candidates: Iterable[str], n: int = 3) -> list[str]:
    """The candidates nearest to ``word`` (case does not matter), nearest first, at most
    ``n``; each as the candidate spells it.  The word itself is never offered."""
    low = word.lower()
    if not low:
        return []
    allow = allowance(low)
    letters = set(low)
    spread = 2 * max(allow, 1)   # each step changes the set of letters by 2 at most
    prefix = len(low) >= 3
    scored = []
    seen = set()
    for c in candidates:
        lc = c.lower()
        if lc == low or lc in seen:
            continue
        if prefix and lc.startswith(low):
            pass
        elif abs(len(lc) - len(low)) > max(allow, 0) or len(letters.symmetric_difference(lc)) > spread:
            continue
        d = distance(low, lc, max(allow, 1))
        if d <= allow or (d == 1 and _swap_only(low, lc)):
            scored.append((d, 0, lc, c))
            seen.add(lc)
        elif len(low) >= 3 and lc.startswith(low):
            scored.append((allow + 1, len(lc), lc, c))
            seen.add(lc)
    scored.sort()
    return [c for *_, c in scored[:n]]


def _swap_only(a: str, b: str) -> bool:
    """True if ``b`` is ``a`` with two neighbours swapped (``al`` → ``la``)."""
    if len(a) != len(b):
        return False
    diff = [i for i in range(len(a)) if a[i] != b[i]]
    return len(diff) == 2 and diff[1] == diff[0] + 1 and a[diff[0]] == b[diff[1]] \
        and a[diff[1]] == b[diff[0]]


def did_you_mean(word: str, candidates: Iterable[str], n: int = 3, shown=None) -> str:
    """``did you mean new?`` (or ``… rigid or nonrigid?``), or '' if nothing is close.
    ``shown`` turns a candidate into its spelling in the hint."""
    found = close(word, candidates, n)
    if not found:
        return ""
    words = [shown(c) if shown else c for c in found]
    return "did you mean " + " or ".join(words) + "?"
