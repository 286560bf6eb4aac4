"""Numbers to text a column at a time, in numpy: Python's shortest ``repr`` of floats.

A saved model (:mod:`pointing.lang.model_io`) writes every float by its shortest round-trip
repr, 1.2 million of them for a model of 10⁵ nodes; ``repr`` takes about 0.5 µs each, most of
the save.  :func:`rows_text` writes the same characters for a whole table in a few passes of
numpy over the digits, and hands what it cannot decide to ``repr``.

How the digits are found, for ``x`` with ``1e-4 <= |x| < 1e16`` (the numbers ``repr`` writes
without an exponent; the rest go to ``repr``):

* ``X = |x| · 10^k`` with ``10^16 <= X < 10^17`` is computed exactly, as the sum of two
  doubles (Dekker's product; ``10^k`` is exact for ``k <= 22``), so ``X = D + r`` with ``D``
  the nearest integer (17 digits) and ``|r| <= 1/2``, both exact.
* Half the spacing of the doubles at ``x``, in the same units, is ``h`` (exact: a power of
  two times ``10^k``), and ``1/2 < h < 11.1``.  A decimal reads back as ``x`` when it is
  within ``h`` of ``X``, so 17 digits (``D``) always do; 16 do when ``X`` rounded to a
  multiple of 10 does.  Fewer digits are a multiple of 100 or more, and only the multiple
  ``m`` of 100 nearest ``X`` can be within ``h`` of it (the next is over 88 away): fewer
  read back exactly when ``m`` does, and then the fewest are 17 less the trailing zeros of
  ``m``.  That decimal, the nearest of the fewest digits, is what ``repr`` writes.
* Anything that could go either way goes to ``repr``: a distance within 10⁻⁶ of ``h`` (a
  read-back that rounds half to even), an exact tie when rounding ``X``, a mantissa of
  exactly 1/2 (the spacing below ``x`` is half that above), ``log10`` off by one twice.

The digits are made eight at a time by multiplying and shifting in 64-bit words, and laid out
a place of the decimal point at a time (the numbers sorted by it): sign, the integer digits,
the point, the decimals, in fixed columns; the columns not written are NUL, and
``bytes.translate`` deletes them.  ``tests/test_numtext.py`` compares the
result with ``repr`` on millions of floats of every kind.
"""
from __future__ import annotations

import numpy as np

_SPLIT = 134217729.0                        # 2**27 + 1: Veltkamp's split of a double
_P10I = 10 ** np.arange(18, dtype=np.int64)
_P10F = 10.0 ** np.arange(23)               # exact as doubles up to 10**22
NUM = 23                                    # columns of one number's text, at most
_COLS = np.arange(NUM, dtype=np.int8)
BLOCK = 1 << 15                             # numbers a pass: the temporaries stay in cache
_U = np.uint64


def _two_product(a, b):
    """(hi, lo) with hi + lo == a * b exactly (Dekker's product), element by element."""
    hi = a * b
    c = _SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = _SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    lo = ((ah * bh - hi) + ah * bl + al * bh) + al * bl
    return hi, lo


def _rounded(D, r, h, q):
    """``X = D + r`` rounded to a multiple of the power of ten ``q`` (10: 16 of its 17
    digits, 100: 15 or fewer), and whether that reads back as x for sure, and whether it is
    undecided (then ``repr`` decides)."""
    t = D // q
    rem = D - t * q
    half = q // 2
    tie = rem == half
    C = (t + ((rem > half) | (tie & (r > 0)))) * q
    diff = np.abs((C - D).astype(np.float64) - r)
    yes = diff < h - 1e-6
    unsure = (diff <= h + 1e-6) & ~yes | (tie & (r == 0.0))
    return C, yes & ~unsure, unsure


def ascii8(n: np.ndarray) -> np.ndarray:
    """For each ``0 <= n < 10**8``: a uint64 whose 8 bytes, in memory order (little-endian),
    are n's 8 digits in ASCII, zero-padded.  Digits split by multiply and shift, all lanes of
    the word at once: 4 + 4, then 2 + 2 in each half, then 1 + 1 (checked for every n by
    ``tests/test_numtext.py``)."""
    n = n.astype(_U)
    hi = n // _U(10000)
    x = hi | ((n - hi * _U(10000)) << _U(32))
    q = ((x * _U(5243)) >> _U(19)) & _U(0x0000007F0000007F)       # // 100 in each half
    x = q | ((x - q * _U(100)) << _U(16))
    q = ((x * _U(103)) >> _U(10)) & _U(0x000F000F000F000F)        # // 10 in each quarter
    x = q | ((x - q * _U(10)) << _U(8))
    return x + _U(0x3030303030303030)


def _block(x: np.ndarray, out: np.ndarray) -> np.ndarray:
    """The text of every ``x`` into ``out`` (len(x) × NUM, zeroed); returns the indices
    left for ``repr`` (their rows stay NUL)."""
    a = np.abs(x)
    m, e2 = np.frexp(a)
    fast = (a >= 1e-4) & (a < 1e16) & (m != 0.5)
    idx = np.flatnonzero(fast)
    ax = a[idx]
    e10 = np.floor(np.log10(ax)).astype(np.int64)
    hi, lo = _two_product(ax, _P10F[16 - e10])
    for _ in range(2):                      # log10 may be one off next to a power of ten
        low, high = hi < 1e16, hi >= 1e17
        if not (low.any() or high.any()):
            break
        e10 += high.astype(np.int64) - low.astype(np.int64)
        hi, lo = _two_product(ax, _P10F[16 - e10])
    rl = np.rint(lo)
    D = hi.astype(np.int64) + rl.astype(np.int64)    # X = hi + lo, to the nearest integer
    r = lo - rl                                      # X = D + r exactly
    h = np.ldexp(0.5, e2[idx] - 53) * _P10F[16 - e10]   # half the spacing at x, in units of D
    bad = (hi < 1e16) | (hi >= 1e17) | (np.abs(r) == 0.5)
    # the fewest digits.  16 read back if X rounded to a multiple of 10 is within h of X.
    # Fewer (a multiple M of 100 or more): since h < 11.1, only the multiple m of 100
    # nearest X can be within h of it (the next is over 88 away), so they read back exactly
    # when m is within h and is a multiple of 10^j: the fewest digits are 17 less the
    # trailing zeros of m
    nd = np.full(len(idx), 17, dtype=np.int64)
    C = D.copy()
    C16, yes, unsure = _rounded(D, r, h, 10)
    bad |= unsure
    nd[yes] = 16
    C[yes] = C16[yes]
    M, yes, unsure = _rounded(D, r, h, 100)
    bad |= unsure
    sel = np.flatnonzero(yes)
    if len(sel):
        M = M[sel]
        zeros = np.full(len(sel), 2, dtype=np.int64)
        for j in range(3, 17):
            zeros += M % _P10I[j] == 0
        nd[sel] = 17 - zeros
        C[sel] = M
    bad |= C >= _P10I[17]
    # the 17 digits of C in ASCII: bytes 7 … 23 of three words a number
    top = C // 10 ** 16
    rest = C - top * 10 ** 16
    mid = rest // 10 ** 8
    words = np.empty((len(idx), 3), dtype=_U)
    words[:, 0] = (top.astype(_U) + _U(48)) << _U(56)
    words[:, 1] = ascii8(mid)
    words[:, 2] = ascii8(rest - mid * 10 ** 8)
    digits = words.view(np.uint8)[:, 7:]
    # laid out a decimal-point place at a time (p: dtoa's decpt, -3 … 16), in that order
    p = (e10 + 1).astype(np.int8)
    order = np.argsort(p, kind="stable")
    p, nd, digits = p[order], nd[order].astype(np.int8), digits[order]
    rows = np.zeros((len(idx), NUM), dtype=np.uint8)
    bounds = np.flatnonzero(np.diff(p)) + 1
    for s, e in zip([0, *bounds.tolist()], [*bounds.tolist(), len(p)]):
        if s == e:                          # no number here is written by this pass
            continue
        pv = int(p[s])
        if pv <= 0:                         # 0.000ddd
            rows[s:e, 1] = 48
            rows[s:e, 2] = 46
            rows[s:e, 3:3 - pv] = 48
            rows[s:e, 3 - pv:20 - pv] = digits[s:e]
        else:                               # ddd.ddd
            rows[s:e, 1:1 + pv] = digits[s:e, :pv]
            rows[s:e, 1 + pv] = 46
            rows[s:e, 2 + pv:19] = digits[s:e, pv:]
    end = np.where(p <= 0, 3 - p + nd, 2 + np.maximum(nd, p + 1))   # past the last digit
    rows *= _COLS < end[:, None]
    rows[:, 0] = np.where(x[idx[order]] < 0, 45, 0)
    rows[bad[order]] = 0
    out[idx[order]] = rows
    zero = np.flatnonzero(a == 0.0)
    out[zero, 1:4] = (48, 46, 48)           # "0.0", "-0.0"
    out[zero, 0] = np.where(np.signbit(x[zero]), 45, 0)
    return np.concatenate([np.flatnonzero(~fast & (a != 0.0)), idx[bad]])


def _table(M, sep: str, who: str) -> tuple[np.ndarray, bytes]:
    """``M`` as a C-ordered float64 table and ``sep`` as bytes, or ValueError."""
    M = np.ascontiguousarray(M, dtype=np.float64)
    if M.ndim != 2:
        raise ValueError(f"{who} takes a table (n × k), not {M.ndim} dimensions")
    gap = sep.encode("ascii")
    if b"\0" in gap or b"\n" in gap:
        raise ValueError("the separator may hold neither a NUL nor a newline")
    return M, gap


def _rows(buf: np.ndarray, M: np.ndarray, slow: list, row_text) -> list[str]:
    """The rows of ``buf`` (each ends with a newline; NUL where nothing is written) as text,
    the rows numbered in ``slow`` (arrays of row indices) written by ``row_text(row)``."""
    texts = buf.tobytes().translate(None, b"\0").decode("ascii").split("\n")
    texts.pop()
    if slow:
        for i in np.unique(np.concatenate(slow)).tolist():
            texts[i] = row_text(M[i].tolist())
    return texts


def rows_text(M: np.ndarray, sep: str = ", ") -> list[str]:
    """For each row of the float table ``M`` (n × k): ``sep.join(map(repr, row))``.  A NaN
    or an infinity is written as ``repr`` writes it.  ``sep`` is ASCII, with neither a NUL
    nor a newline (the text is cut on those)."""
    M, gap = _table(M, sep, "rows_text")
    n, k = M.shape
    if k == 0:
        return [""] * n
    width = NUM + max(len(gap), 1)          # the last number of a row ends with a newline
    buf = np.zeros((n, k, width), dtype=np.uint8)
    if gap:
        buf[:, :k - 1, NUM:NUM + len(gap)] = np.frombuffer(gap, dtype=np.uint8)
    buf[:, k - 1, NUM] = 10
    flat = M.ravel()
    nums = buf.reshape(n * k, width)
    slow = []
    for start in range(0, n * k, BLOCK):
        stop = min(start + BLOCK, n * k)
        part = np.zeros((stop - start, NUM), dtype=np.uint8)
        slow.append((_block(flat[start:stop], part) + start) // k)
        nums[start:stop, :NUM] = part
    return _rows(buf, M, slow, lambda row: sep.join(map(repr, row)))


def reprs(x) -> list[str]:
    """``repr(float(v))`` of each number of the 1-D array ``x``."""
    return rows_text(np.asarray(x, dtype=np.float64).reshape(-1, 1), "")


# -- fixed decimals: '%.Nf' less its trailing zeros ----------------------------------------
FIXED_DIGITS = range(1, 7)       # the decimals fixed_rows writes; fewer than 10**(15 - N)


def fixed_text(x: float, digits: int) -> str:
    """``'%.{digits}f' % x`` less its trailing zeros (and then its point), ``-0`` as ``0``:
    ``5.1``, ``0``, ``-90``, ``0.000002``."""
    text = "%.*f" % (digits, x)
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def fixed_rows(M: np.ndarray, digits: int, sep: str = " ") -> list[str]:
    """For each row of the float table ``M`` (n × k): ``sep.join(fixed_text(x, digits) for
    x in row)``, for ``digits`` in :data:`FIXED_DIGITS`.

    A column at a time where that is exact: ``|x| < 10**(15 - digits)`` (so that
    ``x · 10**digits`` and its integer are exact enough in doubles) and ``x · 10**digits``
    farther than twice its spacing from a rounding midpoint (so that rounding it in floats
    rounds as ``%f`` rounds the exact value); the digits by :func:`ascii8`, in fixed columns
    (a separator, a sign, 16 - digits integer places, the point, the decimals), the ones not
    written NUL and deleted.  A row with any other number is written by :func:`fixed_text`."""
    if digits not in FIXED_DIGITS:
        raise ValueError(f"fixed_rows writes {FIXED_DIGITS.start} to {FIXED_DIGITS.stop - 1} "
                         f"decimals, not {digits}")
    M, gap = _table(M, sep, "fixed_rows")
    n, k = M.shape
    if k == 0:
        return [""] * n
    g = len(gap)
    ip_cols = 16 - digits
    w = g + 1 + ip_cols + 1 + digits          # a separator, the sign, the digits and the point
    cols = np.arange(w, dtype=np.int8)
    units = g + ip_cols                       # the column of the integer part's last digit
    point = units + 1
    scale = 10.0 ** digits
    unit = 10 ** digits
    buf = np.zeros((n, k * w + 1), dtype=np.uint8)
    buf[:, -1] = 10                           # each row ends with a newline, split on below
    slow = []
    step = max(1, BLOCK // k)
    for start in range(0, n, step):
        stop = min(start + step, n)
        x = M[start:stop].ravel()
        t = x * scale
        with np.errstate(invalid="ignore"):
            a_t = np.abs(t)
            ok = (a_t < 1e15) & (np.abs(a_t - np.floor(a_t) - 0.5) > 2 * np.spacing(a_t))
        ok_rows = ok.reshape(-1, k).all(axis=1)
        slow.append(np.flatnonzero(~ok_rows) + start)
        q = np.rint(np.where(ok, t, 0.0)).astype(np.int64)
        a = np.abs(q)
        hi = a // 10 ** 8                     # |q| < 10**15: 16 digits
        words = np.empty((len(q), 2), dtype=np.uint64)
        words[:, 0] = ascii8(hi)
        words[:, 1] = ascii8(a - hi * 10 ** 8)
        digs = words.view(np.uint8)
        num = np.zeros((len(q), w), dtype=np.uint8)
        if g:
            num[:, :g] = np.frombuffer(gap, dtype=np.uint8)
        num[:, g] = np.where(q < 0, 45, 0)    # "-", not for a number that rounds to 0
        num[:, g + 1:point] = digs[:, :ip_cols]
        num[:, point] = 46
        num[:, point + 1:] = digs[:, ip_cols:]
        ip = a // unit
        first = np.full(len(q), units, dtype=np.int8)   # the integer's first digit
        for j in range(1, ip_cols):
            first -= ip >= 10 ** j
        fp = a - ip * unit
        last = np.full(len(q), w - 1, dtype=np.int8)    # the last decimal: no trailing 0
        for j in range(1, digits):
            last -= fp % 10 ** j == 0
        last = np.where(fp == 0, units, last)            # no decimals: no point either
        num *= (cols >= first[:, None]) & (cols <= last[:, None]) | (cols <= g)
        rows = num.reshape(stop - start, k, w)
        rows[:, 0, :g] = 0                    # no separator before a row's first number
        buf[start:stop, :-1] = rows.reshape(stop - start, k * w)
    return _rows(buf, M, slow, lambda row: sep.join([fixed_text(v, digits) for v in row]))
