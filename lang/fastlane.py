"""The fast parser's lane for whole simple statements: one or two matches a statement.

Most lines of a session are one short statement: ``rigid``, ``cross``, ``a:↑``, ``d:←rack``,
``new f1x0``, ``@f1x0←t -37 115.5 176 -1.54 19.74 9.93``.  The token reader of
:mod:`.fastparse` reads such a line a token at a time (its master expression tries some
twenty alternatives for each), which was most of a parse.  Here the statement's head is read
by one expression (:data:`_HEAD`) and its source, if it has one, by another
(:data:`_SOURCE`), each ending where the statement does: through the ``;`` or the newline
after it, or at the end of the text (nothing else may follow on the line: after a comment,
or anything else, the lane leaves the statement to the token reader).

The lane builds what the token reader would build there, node for node and position for
position, or nothing at all: :func:`statement` returns None (having changed nothing)
wherever the token reader would read another token (a command word, a keyword the fast
path leaves to Lark, a word that cannot name a part), so that the token reader reads the
statement, as before, and gives up on it where it gives up.  tests/test_fastparse.py parses
its texts with the lane and without it and requires the same program.
"""
from __future__ import annotations

import re

from . import ast as A
from .ast import OP_NAMES
from .fastnodes import (_AbsLoc, _Affix, _Assign, _Copy, _Kill, _Name, _New, _NumberAt, _Op,
                        _Pop, _Pos, _Print, _Register, _RelLoc, _Show, _Store, _TransLit)
from .fastwords import READERS, Bail

_G = r"[ \t\f\r]*"
# the end of the statement: spaces, then a newline or a ';' (taken), or the end of the text
_END = r"[ \t\f\r]*(?:\n|;|\Z)"
_ID = r"(?>[A-Za-z][A-Za-z0-9_]*)"   # atomic: a NAME token is as long as it goes
_NAME = r"(?>[A-Za-z][A-Za-z0-9_]*(?:\.[A-Za-z][A-Za-z0-9_]*)*)"
_ARROW = r"(?:←|<-(?!>))"
# one NUMBER token, as the master expression reads it (atomic: never split differently)
_NUM = r"(?>[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)"
# the words that are WORD tokens (never a NAME), as the master expression has them
_WORDS = ("pop", "exch", "getdad", "getson", "getybro", "getebro", "cross", "neg", "inverse",
          "magn", "dpart", "rpart", "vtrans", "construct", "xpart", "ypart", "zpart", "amove",
          "dmove", "rigid", "nonrigid", "independent")
_WORD_SET = frozenset(_WORDS)
# the WORD statements read here: the affixment words and the operators (not pop, exch, nav)
_STMT_WORDS = ("nonrigid", "rigid", "independent", "cross", "neg", "inverse", "magn", "dpart",
               "rpart", "vtrans", "construct", "xpart", "ypart", "zpart", "amove", "dmove")
_AFFIX = frozenset(A.AFFIX_HOWS)
_SPEC_MAKERS = {"kill": _Kill, "copy": _Copy, "show": _Show}

_B = r"(?![A-Za-z0-9_]|\.[A-Za-z])"   # the end of a NAME token (``v``, ``t``, ``kill``)
_HEAD_RE = (_G + r"""(?:
 (?P<reg>[A-Za-z]):(?!:)[ \t\f\r]*(?:(?P<pop>↑|\^)""" + _END + r"|(?P<rarrow>" + _ARROW + r"""))
|(?P<arrow>""" + _ARROW + r""")
|(?P<word>(?i:""" + "|".join(_STMT_WORDS) + r"))" + _END + r"""
|(?P<op>--|\+|-|\*|/)""" + _END + r"""
|(?P<new>(?i:new))[ \t\f\r]+(?P<newname>""" + _ID + r")" + _END + r"""
|(?P<bare>(?i:merge|purge|free|joy|scene|steps))""" + _END + r"""
|(?P<spec>(?i:kill|copy|show))""" + _B + r"""(?:[ \t\f\r]*(?P<specreg>[A-Za-z]):(?!:)
   |[ \t\f\r]+(?P<specname>""" + _NAME + r"))?" + _END + r"""
|(?P<print>(?i:print))""" + _B + r"""
|(?P<loc>[@|])[ \t\f\r]*(?P<locname>""" + _NAME + r")[ \t\f\r]*" + _ARROW + r"""
|(?P<name>""" + _NAME + r")[ \t\f\r]*" + _ARROW + r"""
)""")

_SOURCE_RE = (_G + r"""(?:
 (?P<v>[vV])""" + _B + r"(?P<vn>(?:" + _G + _NUM + r"""){3})
|(?P<t>[tT])""" + _B + r"(?P<tn>(?:" + _G + _NUM + r"""){6})
|(?P<loc>[@|])[ \t\f\r]*(?P<locname>""" + _NAME + r""")
|(?P<reg>[A-Za-z]):(?!:)(?:[ \t\f\r]*(?P<pop>↑|\^))?
|(?P<num>""" + _NUM + r""")
|(?P<name>""" + _NAME + r""")
)""" + _END)
_HEAD = _SOURCE = None
_ready: bool | None = None
# Compiling the two expressions costs about 3 ms, more than the lane saves on a text shorter
# than this (characters, about 850 lines of the benchmark's scripts; the lane saves 3–4 µs a
# statement): the token reader reads those alone, and ``ptr check`` of a line, a REPL's
# line, a small file do not pay it.
MIN_TEXT = 16_000


def ready() -> bool:
    """Whether the lane can be used (its expressions compiled, when first asked): they need
    atomic groups (Python 3.11; without them the token reader reads everything)."""
    global _HEAD, _SOURCE, _ready
    if _ready is None:
        try:
            _HEAD, _SOURCE = re.compile(_HEAD_RE, re.VERBOSE), re.compile(_SOURCE_RE, re.VERBOSE)
            _ready = True
        except re.error:  # pragma: no cover - Python 3.10
            _ready = False
    return _ready


_NUMS: dict = {}   # k → the expression of k numbers in a row (None: 1, one captured)


def numbers_re(k: int):
    """The expression of ``k`` NUMBER tokens in a row (spaces before each), as the master
    expression splits them (each atomic); ``k`` None: one, captured.  Compiled when first
    asked (a repetition: one copy of the number compiled); None without atomic groups."""
    try:
        return _NUMS[k]
    except KeyError:
        pass
    try:
        _NUMS[k] = re.compile(_G + "(" + _NUM + ")" if k is None else
                              "(?:" + _G + _NUM + "){" + str(k) + "}")
    except re.error:  # pragma: no cover - Python 3.10
        _NUMS[k] = None
    return _NUMS[k]


def numbers_at(text: str, start: int, end: int, src, line: int, ls: int) -> list | None:
    """The Numbers of the NUMBER tokens from ``start`` to ``end`` (a match of numbers_re),
    each with its position; None if one is not finite (the fast path gives up on it)."""
    out = []
    for m in numbers_re(None).finditer(text, start, end):
        x = float(m.group(1))
        if x - x != 0.0:   # inf (x - x is nan): not finite, as math.isfinite says
            return None
        out.append(_NumberAt(x, src, line, m.start(1) - ls + 1))
    return out


class _No(Exception):
    """The lane does not read this statement (the token reader will)."""


def _name(f, val: str) -> tuple:
    """A NAME token's parts, as the token reader makes them; _No where it reads no NAME."""
    parts = f.names.get(val)
    if parts is not None:
        return parts
    low = val.lower()
    if low in _WORD_SET or low in f.unknown:
        raise _No
    try:
        parts = f.names[val] = f.name_parts(val)
    except Bail:
        raise _No from None
    return parts


def _reg(val: str) -> str:
    letter = val.upper()
    if letter not in A.REGISTERS:
        raise _No
    return letter


def _number(m, g: str, src, line: int, ls: int):
    x = float(m.group(g))
    if x - x != 0.0:   # inf: the token reader gives up on it
        raise _No
    return _NumberAt(x, src, line, m.start(g) - ls + 1)


def _numbers(m, g: str, src, line: int, ls: int) -> list:
    """The Numbers of a literal's group ``g``."""
    start, end = m.span(g)
    out = numbers_at(m.string, start, end, src, line, ls)
    if out is None:
        raise _No
    return out


def _source(f, i: int):
    """The source that starts at ``i``, and its match (through the statement's end)."""
    m = _SOURCE.match(f.text, i)
    if m is None:
        raise _No
    src, line, ls = f.src, f.line, f.ls
    if m.group("t") is not None:
        nums = _numbers(m, "tn", src, line, ls)
        return _TransLit(*nums, _Pos(src, line, m.start("t") - ls + 1)), m
    val = m.group("name")
    if val is not None:
        if val in ("v", "t", "V", "T"):   # a literal's letter without its numbers
            raise _No
        return _Name(_name(f, val), _Pos(src, line, m.start("name") - ls + 1)), m
    val = m.group("reg")
    if val is not None:
        return _Register(_reg(val), m.group("pop") is not None,
                         _Pos(src, line, m.start("reg") - ls + 1)), m
    val = m.group("loc")
    if val is not None:
        spec = _Name(_name(f, m.group("locname")),
                     _Pos(src, line, m.start("locname") - ls + 1))
        p = _Pos(src, line, m.start("loc") - ls + 1)
        return (_RelLoc(spec, p) if val == "@" else _AbsLoc(spec, p)), m
    if m.group("v") is not None:
        nums = _numbers(m, "vn", src, line, ls)
        return A.VectorLit(*nums, pos=_Pos(src, line, m.start("v") - ls + 1)), m
    return _number(m, "num", src, line, ls), m


def statement(f):
    """The statement at ``f.i`` (the fast parser, at the start of a statement, no token
    peeked) read by the lane, with ``f`` moved past it (and past its newline, if it ends one);
    None, with ``f`` unchanged, if the lane does not read it."""
    m = _HEAD.match(f.text, f.i)
    if m is None:
        return None
    src, line, ls = f.src, f.line, f.ls
    end = m
    kind = m.lastgroup   # the last group closed: which statement (see the groups above)
    try:
        if kind == "rarrow":
            p = _Pos(src, line, m.start("reg") - ls + 1)
            reg = _reg(m.group("reg"))
            source, end = _source(f, m.end())
            stmt = _Assign(reg, source, p)
        elif kind == "newname":
            parts = _name(f, m.group("newname"))
            stmt = _New(parts[0], _Pos(src, line, m.start("new") - ls + 1))
        elif kind == "locname":
            spec = _Name(_name(f, m.group("locname")),
                         _Pos(src, line, m.start("locname") - ls + 1))
            p = _Pos(src, line, m.start("loc") - ls + 1)
            dest = _RelLoc(spec, p) if m.group("loc") == "@" else _AbsLoc(spec, p)
            source, end = _source(f, m.end())
            stmt = _Store(dest, source, p)
        elif kind == "word":
            val = m.group("word")
            low = val.lower()
            p = _Pos(src, line, m.start("word") - ls + 1)
            stmt = _Affix(low, p) if low in _AFFIX else _Op(None, OP_NAMES.get(val, low), p, None)
        elif kind == "pop":
            stmt = _Pop(_reg(m.group("reg")), _Pos(src, line, m.start("reg") - ls + 1))
        elif kind == "arrow":
            source, end = _source(f, m.end())
            stmt = _Assign(None, source, _Pos(src, line, m.start("arrow") - ls + 1))
        elif kind == "op":
            val = m.group("op")
            stmt = _Op(None, OP_NAMES.get(val, val), _Pos(src, line, m.start("op") - ls + 1),
                       None)
        elif kind == "print":
            source, end = _source(f, m.end())
            stmt = _Print(source, _Pos(src, line, m.start("print") - ls + 1))
        elif kind == "specname" or kind == "specreg" or kind == "spec":
            if kind == "specname":
                spec = _Name(_name(f, m.group("specname")),
                             _Pos(src, line, m.start("specname") - ls + 1))
            elif kind == "specreg":
                spec = _Register(_reg(m.group("specreg")), False,
                                 _Pos(src, line, m.start("specreg") - ls + 1))
            else:
                spec = None
            stmt = _SPEC_MAKERS[m.group("spec").lower()](
                spec, _Pos(src, line, m.start("spec") - ls + 1))
        elif kind == "bare":   # what the word's reader makes, reading nothing
            stmt = READERS[m.group("bare").lower()](f, _Pos(src, line, m.start("bare") - ls + 1))
        else:
            val = m.group("name")
            low = val.lower()
            if low in READERS or low == "macro":
                raise _No
            p = _Pos(src, line, m.start("name") - ls + 1)
            dest = _Name(_name(f, val), p)
            source, end = _source(f, m.end())
            stmt = _Store(dest, source, p)
    except _No:
        return None
    i = end.end()
    f.i = i
    if f.text[i - 1] == "\n":   # (a statement's own text holds no newline)
        f.line = line + 1
        f.ls = i
    return stmt
