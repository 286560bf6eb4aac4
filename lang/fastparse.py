"""A fast path for :func:`pointing.lang.parser.parse`: the common text, parsed by hand.

Lark's LALR parser and contextual lexer cost about 35–45 µs a statement in pure Python,
most of it in Lark's own machinery.  This module parses the same language by recursive
descent over one master regular expression, building the same AST nodes with the same
positions, in a few microseconds a statement.  It is strict: whenever it meets anything it
is not sure to read exactly as the grammar does (an error, a command word used as a name, a
character outside what it knows, a rare shape), it gives up on the statement: ``parse``
has Lark parse the lines the statement is on, and the fast path goes on after them; a text
with an error goes to Lark whole, for the error message of record.  So the grammar
(``grammar/ptr.lark``) and the transformer in ``parser.py`` stay the specification; a test
checks on many texts, hand-written and random, that whenever this path returns a program,
it is the one Lark builds, position for position.

Here: the tokens and the statements written with symbols and registers; the statements
that begin with a command word are :mod:`.fastwords`' (a reader a word), the nodes are
made by :mod:`.fastnodes`.
"""
from __future__ import annotations

import re
from . import ast as A
from .ast import NAV_MOVES, OP_NAMES
from .errors import Pos, Source
from .fastnodes import (_AbsLoc, _Affix, _Assign, _Comment, _MacroCall, _Name, _Navigate,
                        _Number, _Op, _Param, _Pop, _Pos, _Register, _RelLoc, _Store,
                        _TransLit, check_makers)
from .fastwords import INNER_WORDS, READERS, Bail, Words
from . import fastlane as _fastlane
from .fileio import package_text

# The grammar's regular-expression terminals and ignored text, as this module reads them.  If
# grammar/ptr.lark says anything else, the fast path turns itself off (Lark parses every text,
# and tests/test_fastparse.py says so); keywords (``WORD: "word"i``) are read from the grammar,
# and a keyword this module does not know makes it give up on the text.
TERMINALS = (
    r'POP.2: /↑|\^|pop(?![a-z0-9_.])/i',
    r'EXCH.2: /↔|<->|exch(?![a-z0-9_.])/i',
    r'NAV.2: /∧|∨|\/\\|\\\/|<(?![-])|>|(getdad|getson|getybro|getebro)(?![a-z0-9_.])/i',
    r'OPNAME.2: /--|\+|-|\*|\/(?!\\)|(cross|neg|inverse|magn|dpart|rpart|vtrans|construct|xpart|ypart|zpart|amove|dmove)(?![a-z0-9_.])/i',
    r'AFFIXHOW.2: /(rigid|nonrigid|independent)(?![a-z0-9_.])/i',
    r'REG.2: /[a-z]:(?!:)/i',
    r'FRAMENAME.3: /[a-z_][a-z0-9_]*(::[a-z_][a-z0-9_]*)+/i',
    r'NAME: /[a-z][a-z0-9_]*(\.[a-z][a-z0-9_]*)*/i',
    r'PARAM: /\$[a-z][a-z0-9_]*/i',
    r'NUMBER: /[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?/i',
    r'SCREWSIZE.3: /#\d+-\d+|\d+\/\d+-\d+|\d+-\d+/',
    r'STRING: /"[^"\n]*"/',
    r'PATH: /[^\s;{}#"]+/',
    r'_NL: /(\r?\n)+/',
    r'COMMENT: /\{[^}]*\}/ | /#(?!\d+-\d+)[^\n]*/',
    r'%ignore /[ \t\f\r]+/',
    r'%ignore COMMENT',
)
# The keywords this module parses (each where the grammar has it): the statement words of
# fastwords.READERS, and the words inside statements.
HANDLED = frozenset(READERS) | INNER_WORDS | {"macro", "end", "v", "t"}
# Whether whole simple statements are read by lang/fastlane.py (tests turn it off to compare)
LANE = True
_grammar: tuple | None = None   # (fast path on?, the grammar's keywords)


def _read_grammar() -> tuple:
    global _grammar
    if _grammar is None:
        text = package_text("pointing.grammar", "ptr.lark")
        lines = tuple(ln.strip() for ln in text.splitlines()
                      if re.match(r"(_?[A-Z]+(\.\d+)?: /|%ignore)", ln.strip()))
        keywords = frozenset(m.lower() for m in re.findall(r'"([A-Za-z]+)"i', text))
        _grammar = (lines == TERMINALS, keywords)
    return _grammar

_WORD_KIND = {"pop": "POP", "exch": "EXCH", "getdad": "NAV", "getson": "NAV",
              "getybro": "NAV", "getebro": "NAV", "rigid": "AFFIX", "nonrigid": "AFFIX",
              "independent": "AFFIX"}

# Characters that Python's case-insensitive matching folds into a-z (the grammar's /i
# terminals would take them as letters): the fast path leaves texts holding them to Lark.
_FOLDING = ("\u0130", "\u0131", "\u017f", "\u212a")

_ID = r"[A-Za-z][A-Za-z0-9_]*"
_TOKEN = re.compile(r"""[ \t\f\r]*(?:
 (?P<NL>\n)
|(?P<SEMI>;)
|(?P<COMMENT>\{[^}]*\}|\#(?!\d+-\d+)[^\n]*)
|(?P<FRAME>[A-Za-z_][A-Za-z0-9_]*(?:::[A-Za-z_][A-Za-z0-9_]*)+)
|(?P<REG>[A-Za-z]:(?!:))
|(?P<WORD>(?i:pop|exch|getdad|getson|getybro|getebro|cross|neg|inverse|magn|dpart|rpart|vtrans
   |construct|xpart|ypart|zpart|amove|dmove|rigid|nonrigid|independent)(?![A-Za-z0-9_.]))
|(?P<NAME>""" + _ID + r"(?:\." + _ID + r""")*)
|(?P<PARAM>\$""" + _ID + r""")
|(?P<NUMBER>[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)
|(?P<EXCH>↔|<->)
|(?P<ARROW>←|<-)
|(?P<POP>↑|\^)
|(?P<NAV>∧|∨|/\\|\\/|<|>)
|(?P<OP>--|\+|-|\*|/)
|(?P<AT>@)
|(?P<VBAR>\|)
|(?P<EQUAL>=)
|(?P<STRING>"[^"\n]*")
|(?P<END>\Z)
)""", re.VERBOSE)
# Three or six numbers in a row (a vector's or a trans's literal) are read in one match
# (lang/fastlane.py: numbers_re, numbers_at): each is the NUMBER token the master expression
# reads there (no alternative before NUMBER can start with a digit, a sign or a point), and an
# atomic group never gives back what it took, so the match splits the text into the same
# tokens (Python 3.11's atomic groups; without them, off).  Compiled when first needed.
_PATH = re.compile(r'[ \t\f\r]*(?:(?P<STRING>"[^"\n]*")|(?P<PATH>[^\s;{}#"]+))')
_NUMBERISH = re.compile(r"[0-9.]")


class _Fast(Words):
    __slots__ = ("text", "src", "i", "line", "ls", "comments", "kind", "val", "tl", "tc",
                 "peeked", "reserved", "unknown", "names")

    def __init__(self, text: str, src: Source, reserved: frozenset, unknown: frozenset):
        self.text, self.src = text, src
        self.reserved = reserved   # words that cannot name a part or a macro
        self.unknown = unknown     # the grammar's keywords that this module does not parse
        self.names: dict = {}      # a NAME token's text → its parts (lang/fastlane.py)
        self.i = 0           # offset of the next character to read
        self.line = 1        # line of offset i
        self.ls = 0          # offset where that line starts
        self.comments: list = []
        self.peeked = False
        self.kind = self.val = None
        self.tl = self.tc = 0

    # -- tokens -----------------------------------------------------------------
    def peek(self) -> str:
        """The kind of the next token (comments are collected and skipped)."""
        if self.peeked:
            return self.kind
        text, match = self.text, _TOKEN.match
        i = self.i
        while True:
            m = match(text, i)
            if m is None:
                raise Bail
            kind = m.lastgroup
            start, i = m.span(kind)   # the token is the end of the match
            if kind == "COMMENT":
                val = text[start:i]
                self.comments.append(_Comment(val, _Pos(self.src, self.line, start - self.ls + 1)))
                n = val.count("\n")
                if n:
                    self.line += n
                    self.ls = start + val.rindex("\n") + 1
                continue
            self.tl, self.tc, self.i = self.line, start - self.ls + 1, i
            if kind == "NL":
                self.line += 1
                self.ls = i
            val = text[start:i]
            if kind == "NAME" and val.lower() in self.unknown:
                raise Bail
            self.kind, self.val, self.peeked = kind, val, True
            return kind

    def take(self) -> tuple[str, str, Pos]:
        kind = self.kind if self.peeked else self.peek()
        self.peeked = False
        return kind, self.val, _Pos(self.src, self.tl, self.tc)

    def skip(self) -> str:
        """Take the next token, whose kind alone matters (no position is made)."""
        kind = self.kind if self.peeked else self.peek()
        self.peeked = False
        return kind

    def path(self):
        """A PATH or a STRING right after save/load/use/al, or None (for al) if none."""
        if self.peeked:  # only reached through peek() for a bare ``al``
            raise Bail
        m = _PATH.match(self.text, self.i)
        if m is None:
            return None
        if "\0" in m.group(0):  # no file is named so: Lark's path rule says where
            raise Bail
        self.i = m.end()
        if m.lastgroup == "STRING":
            return m.group("STRING")[1:-1]
        return m.group("PATH")

    def num(self, val: str, pos: Pos) -> A.Number:
        x = float(val)
        if x - x != 0.0:   # inf (x - x is nan): not finite, as math.isfinite says
            raise Bail
        return _Number(x, pos)

    def name_parts(self, val: str) -> tuple[str, ...]:
        parts = tuple(val.upper().split("."))
        for p in parts:
            if p.lower() in self.reserved:
                raise Bail
        return parts

    def reg(self, val: str) -> str:
        letter = val[0].upper()
        if letter not in A.REGISTERS:
            raise Bail
        return letter

    # -- program ----------------------------------------------------------------
    def program(self, fallback=None) -> A.Program:
        """The program; with ``fallback``, the lines of a statement this module is not sure
        of are parsed by ``fallback(text of those lines, lines before them)`` (Lark)."""
        stmts = []
        mark = (0, 1, 0, 0)   # where this line starts: offset, line, statements, comments
        lane = None
        if LANE and len(self.text) >= _fastlane.MIN_TEXT and _fastlane.ready():
            lane = _fastlane.statement
        while True:
            if lane is not None and not self.peeked:
                stmt = lane(self)   # a whole simple statement in one or two matches
                if stmt is not None:
                    stmts.append(stmt)
                    if self.ls == self.i:   # it ended its line
                        mark = (self.i, self.line, len(stmts), len(self.comments))
                    continue
            k = self.peek()
            if k == "NL" or k == "SEMI":
                self.peeked = False
                if k == "NL":
                    mark = (self.i, self.line, len(stmts), len(self.comments))
                continue
            if k == "END":
                break
            try:
                if k == "NAME" and self.val.lower() == "macro":
                    stmts.append(self.macro())
                else:
                    stmts.append(self.simple())
                if self.peek() not in ("NL", "SEMI", "END"):
                    raise Bail
            except Bail:
                if fallback is None:
                    raise
                mark = self.by_lark(mark, stmts, fallback)
        return A.Program(tuple(stmts), self.src, tuple(self.comments))

    def by_lark(self, mark: tuple, stmts: list, fallback) -> tuple:
        """Parse by ``fallback`` the lines from ``mark`` to the end of the statement that
        failed (a block macro: to its ``end``), in place of what this module read of them;
        the mark after them.  Bail if they cannot be found or ``fallback`` fails."""
        start, line, n, c = mark
        del stmts[n:]
        del self.comments[c:]
        self.i, self.line, self.ls, self.peeked = start, line, start, False
        end = self.lines_end()
        piece = fallback(self.text[start:end], line - 1)
        if piece is None:
            raise Bail
        stmts.extend(piece.statements)
        self.comments.extend(piece.comments)
        return (end, self.line, len(stmts), len(self.comments))

    def lines_end(self) -> int:
        """From the start of a line: the offset after the newline that ends the statement
        there (a line macro's whole line, a block macro's ``end`` line), or of the text."""
        unknown, comments = self.unknown, len(self.comments)
        self.unknown = frozenset()     # every word is only a token here
        try:
            first, header, block = True, False, False
            while True:
                k = self.skip()
                if k == "END":
                    return self.i
                if k == "NL" and not block and not header:
                    return self.i
                if header and k in ("EQUAL", "NL", "SEMI"):
                    header, block = False, k != "EQUAL"
                elif first and k == "NAME":
                    word = self.val.lower()
                    if word == "macro" and not block:
                        header = True
                    elif word == "end" and block:
                        block = False
                first = k in ("NL", "SEMI")
        finally:
            self.unknown = unknown
            del self.comments[comments:]

    def macro(self) -> A.MacroDef:
        _, _, kw_pos = self.take()
        k, name, _ = self.take()
        if k != "NAME" or "." in name or name.lower() in self.reserved:
            raise Bail
        params = []
        while self.peek() == "PARAM":
            p = self.take()[1][1:].upper()
            if p in params:
                raise Bail
            params.append(p)
        k = self.peek()
        body = []
        if k == "EQUAL":
            self.peeked = False
            body.append(self.simple())
            while self.peek() == "SEMI":
                self.peeked = False
                body.append(self.simple())   # after ';' a statement must follow
            block = False
        elif k == "NL" or k == "SEMI":
            while True:
                k = self.peek()
                if k == "NL" or k == "SEMI":
                    self.peeked = False
                    continue
                if k == "NAME" and self.val.lower() == "end":
                    self.peeked = False
                    break
                if k == "END":
                    raise Bail
                body.append(self.simple())
                if self.peek() not in ("NL", "SEMI"):
                    raise Bail
            block = True
        else:
            raise Bail
        return A.MacroDef(name.upper(), tuple(params), tuple(body), block, pos=kw_pos)

    # -- statements -------------------------------------------------------------
    def simple(self):
        k, val, pos = self.take()
        if k == "REG":
            reg = self.reg(val)
            k, val, p2 = self.take()
            return self.register_stmt(reg, k, val, pos, p2)
        if k in ("ARROW", "POP", "EXCH", "NAV", "OP", "WORD"):
            if k == "WORD" and _WORD_KIND.get(val.lower()) == "AFFIX":
                return _Affix(val.lower(), pos)
            return self.register_stmt(None, k, val, pos, pos)
        if k == "NAME":
            low = val.lower()
            read = READERS.get(low)
            if read is not None:
                return read(self, pos)
            if low == "macro":         # in the wrong place: Lark's error
                raise Bail
            if self.peek() == "ARROW":
                self.peeked = False
                return _Store(_Name(self.name_parts(val), pos), self.source(), pos)
            return self.call(val, pos)
        if k == "AT" or k == "VBAR":
            spec = self.spec()
            dest = _RelLoc(spec, pos) if k == "AT" else _AbsLoc(spec, pos)
            if self.skip() != "ARROW":
                raise Bail
            return _Store(dest, self.source(), pos)
        if k == "PARAM":
            if self.skip() != "ARROW":
                raise Bail
            return _Store(_Param(val[1:].upper(), pos), self.source(), pos)
        raise Bail

    def register_stmt(self, reg, k, val, pos, p2):
        if k == "ARROW":
            return _Assign(reg, self.source(), pos)
        if k == "WORD":
            k = _WORD_KIND.get(val.lower(), "OP")
            if k == "AFFIX":
                raise Bail
        if k == "POP":
            return _Pop(reg, pos)
        if k == "EXCH":
            if reg is not None and reg not in "AB":
                raise Bail
            return A.Exchange(reg, pos=pos)
        if k == "NAV":
            if reg is not None and reg not in A.CURSORS:
                raise Bail
            moves = [NAV_MOVES[val.lower()]]
            while True:
                k2 = self.peek()
                if k2 == "NAV" or (k2 == "WORD" and _WORD_KIND.get(self.val.lower()) == "NAV"):
                    moves.append(NAV_MOVES[self.val.lower()])
                    self.peeked = False
                else:
                    break
            return _Navigate(reg, tuple(moves), pos)
        if k == "OP":
            if reg is not None and reg not in "AB":
                raise Bail
            name = OP_NAMES.get(val, val.lower())
            axes = None
            if self.peek() == "NAME":       # construct AB (an extension)
                if name != "construct" or self.val.lower() not in A.AXES:
                    raise Bail
                axes = self.val.lower()
                self.peeked = False
            return _Op(reg, name, pos, axes)
        if k == "NAME" and val.lower() == "fit":
            return self.fit(pos, reg)
        raise Bail

    def call(self, name: str, pos: Pos) -> A.MacroCall:
        if "." in name or name.lower() in self.reserved:
            raise Bail
        args = []
        while True:
            k = self.peek()
            if k in ("NL", "SEMI", "END"):
                break
            k, val, p = self.take()
            if k == "NUMBER":
                args.append(self.num(val, p))
            elif k == "NAME":
                args.append(_Name(self.name_parts(val), p))
            elif k == "PARAM":
                args.append(A.Param(val[1:].upper(), p))
            elif k == "STRING":
                args.append(A.Word(val[1:-1], p))
            elif k == "FRAME":
                args.append(A.Word(val.lower(), p))
            else:
                raise Bail
        return _MacroCall(name.upper(), tuple(args), pos)

    # -- operands ---------------------------------------------------------------
    def atom(self):
        k, val, p = self.take()
        if k == "NUMBER":
            return self.num(val, p)
        if k == "PARAM":
            return _Param(val[1:].upper(), p)
        raise Bail

    def vector(self, pos: Pos) -> A.VectorLit:
        nums = self.numbers(3)
        if nums is not None:
            return A.VectorLit(*nums, pos=pos)
        return A.VectorLit(self.atom(), self.atom(), self.atom(), pos=pos)

    def trans(self, pos: Pos) -> A.TransLit:
        nums = self.numbers(6)
        if nums is not None:
            return _TransLit(*nums, pos)
        a = self.atom
        return _TransLit(a(), a(), a(), a(), a(), a(), pos)

    def numbers(self, k: int) -> list | None:
        """The ``k`` Numbers of the literal that starts here, read in one match; None if the
        text there is anything else (then the atoms are read one by one)."""
        pattern = _fastlane.numbers_re(k)
        if self.peeked or pattern is None:
            return None
        m = pattern.match(self.text, self.i)
        if m is None:
            return None
        out = _fastlane.numbers_at(self.text, self.i, m.end(), self.src, self.line, self.ls)
        if out is None:    # inf: as num() does
            raise Bail
        self.i = m.end()
        return out

    def spec(self):
        k, val, p = self.take()
        if k == "NAME":
            return _Name(self.name_parts(val), p)
        if k == "PARAM":
            return _Param(val[1:].upper(), p)
        if k == "REG":
            return _Register(self.reg(val), False, p)
        raise Bail

    def source(self):
        k, val, p = self.take()
        if k == "NUMBER":
            return self.num(val, p)
        if k == "NAME":
            low = val.lower()
            if low == "v":
                return self.vector(p)
            if low == "t":
                return self.trans(p)
            return _Name(self.name_parts(val), p)
        if k == "REG":
            reg = self.reg(val)
            if self.peek() == "POP":
                self.peeked = False
                return _Register(reg, True, p)
            return _Register(reg, False, p)
        if k == "AT":
            return _RelLoc(self.spec(), p)
        if k == "VBAR":
            return _AbsLoc(self.spec(), p)
        if k == "PARAM":
            return _Param(val[1:].upper(), p)
        raise Bail


def enabled() -> bool:
    """Whether the grammar is the one this module was written for."""
    return _read_grammar()[0]


def parse_fast(text: str, source: Source, reserved: frozenset,
               fallback=None) -> A.Program | None:
    """The program, or None if the fast path is not sure (then Lark must parse the text).
    ``reserved``: the words that cannot name a part or a macro (ast.RESERVED).  With
    ``fallback`` (``fallback(text, lines before it)`` → a Program, or None on an error), the
    lines of each statement the fast path is not sure of are given to it, and None means
    only that one of them failed (then Lark must parse the whole text, for its error)."""
    on, keywords = _read_grammar()
    if not on or not check_makers():
        return None
    for c in _FOLDING:
        if c in text:
            return None
    try:
        return _Fast(text, source, reserved | keywords, keywords - HANDLED).program(fallback)
    except (Bail, RecursionError):
        return None
