"""lang/numtext.py writes exactly what ``repr`` writes, for every kind of float."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pointing.lang import numtext


def _check(x) -> None:
    x = np.asarray(x, dtype=np.float64).ravel()
    got = numtext.reprs(x)
    want = list(map(repr, x.tolist()))
    bad = [(v, g, w) for v, g, w in zip(x.tolist(), got, want) if g != w]
    assert not bad, bad[:10]


def test_ascii8_writes_the_eight_digits_of_every_number_below_10_to_the_8():
    # The split works on the two 4-digit halves of the word independently, so every value of
    # each half beside a few of the other covers it (all 10**8 were checked once: 25 s).
    a = np.arange(10_000, dtype=np.int64)
    ns = np.concatenate([a * 10_000 + b for b in (0, 1, 5_000, 9_999)] +
                        [b * 10_000 + a for b in (0, 1, 5_000, 9_999)] +
                        [a * 10_000 + a, a * 10_000 + (9_999 - a)])
    got = numtext.ascii8(ns).view(np.uint8).reshape(-1, 8)
    want = np.frombuffer(b"".join(b"%08d" % n for n in ns.tolist()), dtype=np.uint8)
    assert (got.ravel() == want).all()


def test_uniform_floats_as_a_model_has_them():
    g = np.random.default_rng(11)
    _check(g.uniform(-1, 1, 200_000))
    _check(g.uniform(-50, 50, 100_000))
    _check(g.uniform(-1e6, 1e6, 50_000))


def test_any_bit_pattern():
    g = np.random.default_rng(12)
    x = np.frombuffer(g.integers(0, 2 ** 63, 300_000, dtype=np.int64).tobytes(), np.float64)
    _check(x[np.isfinite(x)])
    _check(-np.abs(x[np.isfinite(x)]))


def test_short_decimals_as_people_type_them():
    g = np.random.default_rng(13)
    for digits in range(0, 17):
        _check(np.round(g.uniform(-100, 100, 5_000), digits))
    _check(g.integers(-10 ** 6, 10 ** 6, 20_000) / 8.0)
    _check(g.integers(-10 ** 6, 10 ** 6, 20_000) / 1000.0)
    _check(g.integers(1, 10 ** 17, 50_000, dtype=np.int64) * 10.0 ** g.integers(-21, -1, 50_000))


def test_the_edges():
    x = [0.0, -0.0, 1.0, -1.0, 0.5, 0.1, 0.2, 0.3, 0.7, 2 / 3, 1e-4, 9.999e-5, 1e16, 1e15,
         9999999999999998.0, 123456789012345.6, 5e-324, 2.2250738585072014e-308,
         1.7976931348623157e308, math.pi, math.e, float("nan"), float("inf"), float("-inf")]
    edges = []
    for k in range(-6, 18):
        for v in (10.0 ** k, 2.0 ** (3 * k)):
            edges += [v, np.nextafter(v, 0), np.nextafter(v, np.inf)]
            edges += [np.nextafter(np.nextafter(v, 0), 0), np.nextafter(np.nextafter(v, 9e99), 9e99)]
    _check(x + edges + [-v for v in edges])


@settings(max_examples=500, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=40))
def test_hypothesis_floats(xs):
    _check(xs)


def test_rows_text_joins_each_row_and_hands_what_it_cannot_do_to_repr():
    g = np.random.default_rng(14)
    M = g.uniform(-3, 3, (2_000, 5))
    M[7, 2] = 1e300
    M[8, 0] = float("nan")
    M[9] = 0.0
    M[10, 4] = -0.0
    M[11, 1] = 1e-20
    want = [", ".join(map(repr, row)) for row in M.tolist()]
    assert numtext.rows_text(M) == want
    assert numtext.rows_text(M, ",") == [",".join(map(repr, row)) for row in M.tolist()]
    assert numtext.rows_text(np.zeros((0, 3))) == []
    assert numtext.rows_text(np.zeros((2, 0))) == ["", ""]
    for bad in ("\n", "a\0"):
        try:
            numtext.rows_text(M, bad)
        except ValueError:
            pass
        else:
            raise AssertionError(f"separator {bad!r} accepted")


def test_rows_text_across_blocks():
    # more numbers than one pass takes (numtext.BLOCK), a row split between two passes
    n = numtext.BLOCK // 3 + 5
    M = np.random.default_rng(15).uniform(-1, 1, (n, 3))
    assert numtext.rows_text(M) == [", ".join(map(repr, row)) for row in M.tolist()]


def _fixed_ref(M, digits, sep):
    return [sep.join(numtext.fixed_text(v, digits) for v in row) for row in M.tolist()]


def test_fixed_text_is_percent_f_less_its_trailing_zeros():
    assert [numtext.fixed_text(x, 6) for x in (5.1, 0.0, -0.0, -90.0, 2e-6, -1e-7, 100.0, 1e9)] \
        == ["5.1", "0", "0", "-90", "0.000002", "0", "100", "1000000000"]
    assert numtext.fixed_text(float("nan"), 3) == "nan"
    assert numtext.fixed_text(0.125, 2) == "0.12"      # %f rounds the exact value, half even


def test_fixed_rows_is_fixed_text_for_every_kind_of_number():
    g = np.random.default_rng(16)
    M = np.column_stack([g.uniform(-180, 180, (30_000, 3)), g.uniform(-50, 50, (30_000, 3))])
    M[:50, 3] = 0.0
    M[50:100, 4] = -0.0
    M[100:200, 5] = np.round(M[100:200, 5])
    M[200:300, 0] = np.round(M[200:300, 0], 2)
    M[300:400, 3] = g.uniform(-1e6, 1e6, 100)
    M[400:500, 1] = np.round(g.uniform(-1e8, 1e8, 100), 3)
    M[500:600, 0] = g.uniform(-1e12, 1e12, 100)           # beyond the fast range
    M[600:700, 2] = g.integers(-10 ** 6, 10 ** 6, 100) / 8.0   # exact midpoints at 1, 2 decimals
    M[700, 1], M[701, 2], M[702, 3] = float("nan"), float("inf"), 1e-7
    M[703, 0], M[704, 0], M[705, 0] = 5e-7, 2.5e-6, -5e-7
    for digits in numtext.FIXED_DIGITS:
        for sep in (" ", ",", "", "*DEG)*ROT(Y,"):
            assert numtext.fixed_rows(M, digits, sep) == _fixed_ref(M, digits, sep)
    assert numtext.fixed_rows(np.zeros((0, 3)), 6) == []
    assert numtext.fixed_rows(np.zeros((2, 0)), 6) == ["", ""]
    for bad in (0, 7):
        try:
            numtext.fixed_rows(M, bad)
        except ValueError:
            pass
        else:
            raise AssertionError(f"{bad} decimals accepted")


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(min_value=-1e10, max_value=1e10) | st.sampled_from([math.nan, math.inf])
                | st.integers(-10 ** 6, 10 ** 6).map(lambda i: i / 1024), min_size=1, max_size=30),
       st.sampled_from(list(numtext.FIXED_DIGITS)))
def test_fixed_rows_hypothesis(xs, digits):
    M = np.array(xs, dtype=float).reshape(-1, 1)
    assert numtext.fixed_rows(M, digits) == _fixed_ref(M, digits, "")
