"""The AL backend's numbers, many at once: what :func:`pointing.lang.al.rot_text` and
:func:`pointing.lang.al.number_text` write, for whole columns of a big tree.

Each function gives the very text the one-at-a-time function gives, or says it cannot
decide (None), and then the caller asks that function.  Numbers are written as ``'%.*f'``
writes them less their trailing zeros (``'%.6f'`` rounds exactly as ``round(x, 6)`` does:
both are the correctly rounded decimal, and a decimal of at most 15 significant digits is
its own shortest repr), a column at a time by :func:`pointing.lang.numtext.fixed_rows`.

The rotation of the general case (no entry near 0 or 1: the ZYZ product, the axis-angle
form far from exact) is worked out with numpy for the whole column.  numpy's ``arctan2``,
``hypot`` and matrix products may differ from ``math``'s in the last bit, so a rotation is
decided here only when no such difference could change the text: every angle at least
1e-5 of a printed unit from a rounding midpoint, every tolerance test passed by a margin of
1e-4 of itself.  The rest (about 1 in 370 random rotations, and every simple one:
NILROT, one or two principal rotations, an exact axis-angle) go to ``rot_text``.
"""
from __future__ import annotations

import numpy as np

from . import numtext

MAX_DIGITS = 6     # '%.*f' gives at most 15 significant digits for |x| < 10**(15 - digits)
_MARGIN = 1e-4     # of a tolerance: how clearly a test must pass to be decided here
_MID = 1e-5        # of a printed unit: how far from a rounding midpoint an angle must be


def _fast_ok(values, digits: int) -> bool:
    """True if every value is in the fast path: finite and below 10**(15 - digits)."""
    if not 1 <= digits <= MAX_DIGITS:
        return False
    return bool((np.abs(np.asarray(values, dtype=float)) < 10.0 ** (15 - digits)).all())


def number_texts(values, digits: int) -> list[str] | None:
    """``[number_text(x, digits) for x in values]`` (floats), or None when some value is
    beyond the fast path (not finite, or too large for ``'%.*f'`` to be its shortest repr;
    digits outside 1..6)."""
    n = len(values)
    if n == 0:
        return []
    if not _fast_ok(values, digits):
        return None
    return numtext.fixed_rows(np.asarray(values, dtype=float).reshape(n, 1), digits)


def vector_texts(p: np.ndarray, unit_word: str, digits: int) -> list[str] | None:
    """``[vector_text(v, unit_word, digits) for v in p]`` (p of shape (n, 3)), or None as
    :func:`number_texts`."""
    n = len(p)
    if n == 0:
        return []
    if not _fast_ok(p, digits):
        return None
    return ["NILVEC" if t == "0,0,0" else f"VECTOR({t})*{unit_word}"
            for t in numtext.fixed_rows(p, digits, ",")]


def _rounding_safe(a: np.ndarray, scale: float) -> np.ndarray:
    """True where ``a`` is clearly not near a rounding midpoint at ``digits`` places."""
    t = a * scale
    f = t - np.floor(t)
    return np.abs(f - 0.5) > _MID


def _round(a: np.ndarray, digits: int) -> np.ndarray:
    return np.round(a, digits) + 0.0


def general_rot_texts(R: np.ndarray, digits: int) -> list[str | None]:
    """For each rotation of ``R`` (shape (n, 3, 3)), its ``rot_text`` when that is the ZYZ
    product ``ROT(Z,w*DEG)*ROT(Y,θ*DEG)*ROT(Z,φ*DEG)`` and clearly so; else None."""
    n = len(R)
    if n == 0:
        return []
    if not 1 <= digits <= MAX_DIGITS:
        return [None] * n
    tol = 0.75 * np.radians(10.0 ** -digits)
    hi = tol * (1.0 + _MARGIN)
    scale = 10.0 ** digits
    r = R.reshape(n, 9)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r.T
    with np.errstate(all="ignore"):
        # not NILROT, not one principal rotation (a diagonal entry 1), not two (an
        # off-diagonal entry 0): exact tests, the same arithmetic as the scalar code
        ok = np.isfinite(r).all(axis=1)
        for d in (r00, r11, r22):
            ok &= np.abs(d - 1.0) > tol
        for e in (r01, r02, r10, r12, r20, r21):
            ok &= np.abs(e) > tol
        # ZYZ angles (as _zyz and _choose take them)
        s = np.hypot(r02, r12)
        ok &= s > 1e-9
        th_raw = np.degrees(np.arctan2(s, r22))
        w_raw = np.degrees(np.arctan2(r12, r02))
        ok &= _rounding_safe(th_raw, scale) & _rounding_safe(w_raw, scale)
        th, w = _round(th_raw, digits), _round(w_raw, digits)
        ok &= (th != 0.0) & (th != 180.0) & (w != 0.0) & (w > -180.0)
        cw, sw = np.cos(np.radians(w)), np.sin(np.radians(w))
        ct, st = np.cos(np.radians(th)), np.sin(np.radians(th))
        # ZY = Rz(w)·Ry(θ); M = ZYᵀ·R ≈ Rz(φ)
        z00, z01, z02 = cw * ct, -sw, cw * st
        z10, z11, z12 = sw * ct, cw, sw * st
        z20, z21, z22 = -st, 0.0, ct
        m00 = z00 * r00 + z10 * r10 + z20 * r20
        m01 = z00 * r01 + z10 * r11 + z20 * r21
        m10 = z01 * r00 + z11 * r10 + z21 * r20
        m11 = z01 * r01 + z11 * r11 + z21 * r21
        ph_raw = np.degrees(np.arctan2(m10 - m01, m00 + m11))
        ok &= _rounding_safe(ph_raw, scale)
        ph = _round(ph_raw, digits)
        ok &= (ph != 0.0) & (ph > -180.0)
        # the rotation the text denotes, B = ZY·Rz(φ): the scalar code's _may_change asks
        # whether B could be written more simply (an entry near 0 or 1): it must clearly not
        cp, sp = np.cos(np.radians(ph)), np.sin(np.radians(ph))
        b = (z00 * cp + z01 * sp, -z00 * sp + z01 * cp, z02,
             z10 * cp + z11 * sp, -z10 * sp + z11 * cp, z12,
             z20 * cp + z21 * sp, -z20 * sp + z21 * cp, z22)
        for i in (0, 4, 8):
            ok &= np.abs(b[i] - 1.0) > hi
        for i in (1, 2, 3, 5, 6, 7):
            ok &= np.abs(b[i]) > hi
        # the axis-angle form of R must not be exact (then rot_text would weigh the two
        # forms), and, when it failed narrowly ("not far"), neither may B's
        no_aa, far = _no_axis_angle(r, digits, tol)
        ok &= no_aa
        b_no_aa, _ = _no_axis_angle(np.stack(b, axis=1), digits, tol)
        ok &= far | b_no_aa
    idx = np.flatnonzero(ok)
    out: list[str | None] = [None] * n
    if len(idx) == 0:
        return out
    vals = np.empty((len(idx), 3))
    vals[:, 0], vals[:, 1], vals[:, 2] = w_raw[idx], th_raw[idx], ph_raw[idx]
    angles = numtext.fixed_rows(vals.reshape(-1, 1), digits)
    text = ("ROT(Z,%s*DEG)*ROT(Y,%s*DEG)*ROT(Z,%s*DEG)\n" * len(idx)) % tuple(angles)
    for i, t in zip(idx.tolist(), text.split("\n")):   # no angle is 0 or -0 here
        out[i] = t
    return out


def _no_axis_angle(r: np.ndarray, digits: int, tol: float):
    """(clearly no exact axis-angle form, and clearly ``far``) for each rotation of ``r``
    (shape (n, 9)), as ``_axis_angle_form`` decides: the axis, scaled to a largest component
    of ±1 and rounded to ``digits``, costs ``dev·sin(θ/2)``; over 4·tol there is no form
    (over 8·tol: far); else the form rebuilt from the rounded axis and angle must be more
    than tol from the rotation."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r.T
    sk0, sk1, sk2 = r21 - r12, r02 - r20, r10 - r01
    nrm = np.sqrt(sk0 * sk0 + sk1 * sk1 + sk2 * sk2)
    c = (r00 + r11 + r22 - 1.0) / 2.0
    ang = np.degrees(np.arctan2(nrm / 2.0, c))
    # up to 135°: the axis from the skew part
    safe_n = np.where(nrm > 0.0, nrm, 1.0)
    u0, u1, u2 = sk0 / safe_n, sk1 / safe_n, sk2 / safe_n
    # beyond: from the symmetric part, starting at the largest diagonal entry
    big = ang > 135.0
    if big.any():
        diag = np.stack([r00, r11, r22])
        i = np.argmax(diag, axis=0)
        one_c = 1.0 - c
        rii = np.choose(i, diag)
        ui = np.sqrt(np.maximum(0.0, (rii - c) / one_c))
        den = 2.0 * one_c * ui
        s01, s02, s12 = (r01 + r10) / den, (r02 + r20) / den, (r12 + r21) / den
        v0 = np.choose(i, [ui, s01, s02])
        v1 = np.choose(i, [s01, ui, s12])
        v2 = np.choose(i, [s02, s12, ui])
        flip = np.where(sk0 * v0 + sk1 * v1 + sk2 * v2 < 0.0, -1.0, 1.0)
        m = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2) * flip
        u0 = np.where(big, v0 / m, u0)
        u1 = np.where(big, v1 / m, u1)
        u2 = np.where(big, v2 / m, u2)
    top = np.maximum(np.maximum(np.abs(u0), np.abs(u1)), np.abs(u2))
    dev = np.zeros_like(top)
    comps = []
    grid_safe = np.ones(len(top), dtype=bool)
    for u in (u0, u1, u2):
        sc = u / top
        rc = np.round(sc, digits) + 0.0
        comps.append(rc)
        dev = np.maximum(dev, np.abs(sc - rc))
        grid_safe &= _rounding_safe(sc, 10.0 ** digits)   # np.round may differ from round
    cost = dev * np.sin(np.radians(ang) / 2.0)
    good = (nrm > 0.0) & np.isfinite(cost)
    far = good & (cost > 8.0 * tol * (1.0 + _MARGIN))
    none = good & (cost > 4.0 * tol * (1.0 + _MARGIN))
    # narrowly: rebuild ROT(VECTOR(comps), round(θ)) and compare (Rodrigues' formula)
    near = good & (cost <= 4.0 * tol * (1.0 - _MARGIN))
    if near.any():
        k = np.flatnonzero(near)
        a = np.round(ang[k], digits) + 0.0
        c0, c1, c2 = comps[0][k], comps[1][k], comps[2][k]
        cn = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        x, y, z = c0 / cn, c1 / cn, c2 / cn
        cs, sn = np.cos(np.radians(a)), np.sin(np.radians(a))
        t = 1.0 - cs
        A = (cs + x * x * t, x * y * t - z * sn, x * z * t + y * sn,
             y * x * t + z * sn, cs + y * y * t, y * z * t - x * sn,
             z * x * t - y * sn, z * y * t + x * sn, cs + z * z * t)
        off = np.zeros(len(k))
        for j in range(9):
            off = np.maximum(off, np.abs(r[k, j] - A[j]))
        # the scalar code also refuses a zero axis or an angle outside (0, 180]
        unsafe_a = ~_rounding_safe(ang[k], 10.0 ** digits)
        fails = (off > tol * (1.0 + _MARGIN)) & ~unsafe_a & grid_safe[k] & (cn > 0.0) \
            & (a > 0.0) & (a <= 180.0)
        none[k] |= fails
    return none, far
