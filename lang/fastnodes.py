"""The fast parser's constructors: AST nodes made by setting their slots.

A record's ``__init__`` sets each field through its slot's setter, as these makers do, after
the call's handling of keywords and defaults; these set the slots directly (the same
object, every field set, in less time).  :func:`check_makers` verifies once that each maker
sets exactly its class's fields, else the fast path stays off (and tests/test_fastparse.py
fails).
"""
from __future__ import annotations

from . import ast as A
from .errors import Pos
from .record import fields

_new = object.__new__
_MAKERS: list = []   # (class, the field names a maker sets)


def _setter(cls, name):
    return cls.__dict__[name].__set__


def _mk_value2(cls, a: str):
    """cls(a, pos) for an operand of one field and a position."""
    sa, sp = _setter(cls, a), _setter(cls, "pos")
    _MAKERS.append((cls, (a, "pos")))

    def make(x, pos):
        o = _new(cls)
        sa(o, x)
        sp(o, pos)
        return o
    return make


def _mk_stmt1(cls, a: str):
    """cls(a, pos=pos) for a statement of one field (via empty)."""
    sa, sp, sv = _setter(cls, a), _setter(cls, "pos"), _setter(cls, "via")
    _MAKERS.append((cls, (a, "pos", "via")))

    def make(x, pos):
        o = _new(cls)
        sa(o, x)
        sp(o, pos)
        sv(o, ())
        return o
    return make


def _mk_stmt2(cls, a: str, b: str):
    """cls(a, b, pos=pos) for a statement of two fields (via empty)."""
    sa, sb, sp, sv = _setter(cls, a), _setter(cls, b), _setter(cls, "pos"), _setter(cls, "via")
    _MAKERS.append((cls, (a, b, "pos", "via")))

    def make(x, y, pos):
        o = _new(cls)
        sa(o, x)
        sb(o, y)
        sp(o, pos)
        sv(o, ())
        return o
    return make


_s_src, _s_line, _s_col = _setter(Pos, "source"), _setter(Pos, "line"), _setter(Pos, "col")
_MAKERS.append((Pos, ("source", "line", "col")))


def _Pos(source, line, col):
    o = _new(Pos)
    _s_src(o, source)
    _s_line(o, line)
    _s_col(o, col)
    return o


_s_reg, _s_pop, _s_rpos = (_setter(A.Register, n) for n in ("reg", "pop", "pos"))
_MAKERS.append((A.Register, ("reg", "pop", "pos")))


def _Register(reg, pop, pos):
    o = _new(A.Register)
    _s_reg(o, reg)
    _s_pop(o, pop)
    _s_rpos(o, pos)
    return o


_TL = tuple(_setter(A.TransLit, n) for n in ("w", "theta", "phi", "x", "y", "z", "pos"))
_MAKERS.append((A.TransLit, ("w", "theta", "phi", "x", "y", "z", "pos")))


def _TransLit(w, theta, phi, x, y, z, pos):
    o = _new(A.TransLit)
    s = _TL
    s[0](o, w)
    s[1](o, theta)
    s[2](o, phi)
    s[3](o, x)
    s[4](o, y)
    s[5](o, z)
    s[6](o, pos)
    return o


_OP = tuple(_setter(A.Op, n) for n in ("target", "op", "pos", "via", "axes"))
_MAKERS.append((A.Op, ("target", "op", "pos", "via", "axes")))


def _Op(target, op, pos, axes):
    o = _new(A.Op)
    s = _OP
    s[0](o, target)
    s[1](o, op)
    s[2](o, pos)
    s[3](o, ())
    s[4](o, axes)
    return o


_Number = _mk_value2(A.Number, "value")
_s_nval, _s_npos = _setter(A.Number, "value"), _setter(A.Number, "pos")


def _NumberAt(x, source, line, col):
    """_Number(x, _Pos(source, line, col)) in one call (the parser's lane: many literals)."""
    p = _new(Pos)
    _s_src(p, source)
    _s_line(p, line)
    _s_col(p, col)
    o = _new(A.Number)
    _s_nval(o, x)
    _s_npos(o, p)
    return o


_Name = _mk_value2(A.Name, "parts")
_Param = _mk_value2(A.Param, "name")
_AbsLoc = _mk_value2(A.AbsLoc, "spec")
_RelLoc = _mk_value2(A.RelLoc, "spec")
_Comment = _mk_value2(A.Comment, "text")
_New = _mk_stmt1(A.New, "name")
_Affix = _mk_stmt1(A.Affix, "how")
_Print = _mk_stmt1(A.Print, "source")
_Pop = _mk_stmt1(A.Pop, "target")
_Kill = _mk_stmt1(A.Kill, "spec")
_Copy = _mk_stmt1(A.Copy, "spec")
_Show = _mk_stmt1(A.Show, "spec")
_Assign = _mk_stmt2(A.Assign, "target", "source")
_Store = _mk_stmt2(A.Store, "dest", "source")
_Navigate = _mk_stmt2(A.Navigate, "target", "moves")
_MacroCall = _mk_stmt2(A.MacroCall, "name", "args")
_makers_ok: bool | None = None


def check_makers() -> bool:
    """Whether every maker sets exactly the fields of its class, in order (once)."""
    global _makers_ok
    if _makers_ok is None:
        _makers_ok = all(fields(cls) == names
                         for cls, names in _MAKERS)
    return _makers_ok
