"""Parse with recovery: every syntax error of a text at once, and what did parse.

:func:`parse_all` uses :func:`pointing.lang.parser.parse` as it is (a black
box that stops at the first error).  After an error it skips the statement
that holds it and goes on at the next statement boundary, so that the later
mistakes are reported too and the rest of the text still parses:

* a statement ends at a newline or ``;`` outside ``{ … }`` and ``#``
  comments and strings (:func:`statements` cuts a text that way);
* a one-line macro (``macro NAME … = a; b``) is one statement up to the end of
  its line, and a block macro (``macro NAME …`` … ``end``) one statement up to
  its ``end`` (a ``macro`` line inside an unfinished block starts the next
  statement, since macros do not nest);
* the text after the boundary is parsed with the text before it blanked out
  (newlines kept), so that every later position (line and column) is exactly
  the position in the whole text, and every message is the parser's own.

The result is a :class:`Recovered`: the program of every statement that
parsed (in order, with positions in the whole text, its comments) and the
syntax errors, in the order of the text.  Without a syntax error it is one
plain parse.
"""
from __future__ import annotations

import re
from functools import lru_cache

from . import ast as A
from .errors import Pos, PtrSyntaxError, Source
from .fastnodes import _Pos as _new_pos
from .parser import parse
from .record import record

__all__ = ["IncrementalParser", "LineIndex", "Recovered", "Span", "parse_all", "statements"]

MAX_ERRORS = 200  # past this many syntax errors the rest of a text is one error's worth


@record
class Span:
    """One top-level statement's text: ``text[start:end]`` (``end`` is the offset of the
    separator after it, or the end of the text); ``macro`` is 'line', 'block', 'open' (a
    block macro without its ``end``) or ''."""
    start: int
    end: int
    macro: str = ""


class Recovered:
    """What :func:`parse_all` gives: ``program`` and ``errors`` (PtrSyntaxError, in the
    order of the text).  Equal to another with the same program and errors."""

    __match_args__ = ("program", "errors")

    def __init__(self, program: A.Program, errors: list):
        self.program = program
        self.errors = errors

    def __eq__(self, other):
        if other.__class__ is self.__class__:
            return (self.program, self.errors) == (other.program, other.errors)
        return NotImplemented

    __hash__ = None

    def __repr__(self) -> str:
        return f"{self.__class__.__qualname__}(program={self.program!r}, errors={self.errors!r})"

    @property
    def ok(self) -> bool:
        return not self.errors


# Only what can move a statement boundary: comments, strings, separators, '=', and
# the words macro/end (as whole words).  Compiled when first used: a text that parses needs
# no scan, and compiling it costs milliseconds at start-up.
@lru_cache(maxsize=1)
def _scan() -> re.Pattern:
    return re.compile(r"""
    (?P<comment>\{[^}]*\}?|\#(?!\d+-\d+)[^\n]*)
  | (?P<string>"[^"\n]*"?)
  | (?P<sep>[\n;])
  | (?P<eq>=)
  | (?<![A-Za-z0-9_.$:])(?P<word>macro|end)(?![A-Za-z0-9_.:])
""", re.I | re.X)


def statements(text: str) -> list[Span]:
    """The top-level statements of ``text`` (blank stretches and comments between
    statements belong to none)."""
    spans: list[Span] = []
    for _ in _scan_from(text, 0, spans):
        pass
    return spans


def _scan_from(text: str, pos: int, spans: list):
    """The statement scanner, from offset ``pos`` (where it is in its fresh state: the start
    of the text, or just after a separator that ended a statement): appends each statement's
    Span to ``spans`` as it ends, and yields the offset after each separator at which it is
    in its fresh state again (no statement begun, not in a comment or a macro block), so
    that a reader can stop where the text it scans meets a known one (IncrementalParser).
    Run to its end, it appends the last statement too."""
    start = None          # offset of the current statement's first character
    kind = ""             # '', 'header' (macro, no '=' yet), 'line', 'block', 'ended'
    body_start = False    # inside a block: nothing yet in the current body statement
    last = pos            # end of the last token the scanner looked at
    for m in _scan().finditer(text, pos):
        s = m.start()
        gap = text[last:s]
        if gap.strip():   # something (a name, a symbol …) between the tokens
            if start is None:
                start = last + len(gap) - len(gap.lstrip())
            body_start = False
        last = m.end()
        g = m.lastgroup
        if g == "comment":
            continue
        if g == "sep":
            if start is None:
                yield last
                continue
            if kind == "header":          # macro NAME $p … and a separator: a block
                kind, body_start = "block", True
            elif kind == "block":
                body_start = True
            elif kind == "line" and m.group() == ";":
                pass                      # a one-line macro goes on to the end of its line
            else:
                spans.append(Span(start, s, "line" if kind == "line" else
                                  "block" if kind == "ended" else ""))
                start, kind, body_start = None, "", False
                yield last
            continue
        word = m.group().lower() if g == "word" else ""
        if start is None:
            start = s
            kind = "header" if word == "macro" else ""
            body_start = False
            continue
        if kind == "block" and body_start and word:
            if word == "end":
                kind = "ended"
            else:                         # macro: the open block ends before it
                spans.append(Span(start, _trim_end(text, start, s), "open"))
                start, kind = s, "header"
        elif g == "eq" and kind == "header":
            kind = "line"
        body_start = False
    tail = text[last:]
    if start is None and tail.strip():
        start = last + len(tail) - len(tail.lstrip())
    if start is not None:
        spans.append(Span(start, len(text), "" if kind == "" else "line" if kind == "line"
                          else "block" if kind == "ended" else "open"))


def _trim_end(text: str, start: int, end: int) -> int:
    """``end`` moved back over trailing blanks (for a block cut short)."""
    while end > start and text[end - 1] in " \t\r\n\f":
        end -= 1
    return end


# -- parsing ----------------------------------------------------------------------
class LineIndex:
    """Offsets ↔ (line, column), both 1-based, as the lexer counts (only \\n ends a line)."""

    def __init__(self, text: str):
        self.starts = [0]
        for m in re.finditer("\n", text):
            self.starts.append(m.end())
        self.n = len(text)

    def offset(self, line: int, col: int) -> int:
        if line < 1:
            return 0
        if line > len(self.starts):
            return self.n
        end = self.starts[line] - 1 if line < len(self.starts) else self.n  # the line's \n
        return min(self.starts[line - 1] + max(col - 1, 0), end)

    def line_col(self, off: int) -> tuple[int, int]:
        from bisect import bisect_right   # here: a text that parses needs none of this
        i = bisect_right(self.starts, off) - 1
        return i + 1, off - self.starts[i] + 1


def _padding(lines: LineIndex, off: int) -> str:
    """Blank text with the same line and column at its end as ``off`` has."""
    line, col = lines.line_col(off)
    return "\n" * (line - 1) + " " * (col - 1)


def _parse_piece(text: str, name: str, lines: LineIndex, start: int, end: int):
    """Parse ``text[start:end]`` as if in place; returns the Program (raises PtrSyntaxError)."""
    return parse(_padding(lines, start) + text[start:end], name)


def _rehome(source: Source, text: str) -> None:
    """Make a piece's Source quote the whole text (its positions are the whole text's)."""
    source.text = text
    source._lines = None


def parse_all(text: str, name: str = "<input>", max_errors: int = MAX_ERRORS) -> Recovered:
    """Parse ``text`` with recovery (see the module's doc).  Never raises for bad text.
    Past ``max_errors`` syntax errors the rest of the text is not parsed (the statements
    before the last error's are kept)."""
    try:
        return Recovered(parse(text, name), [])
    except PtrSyntaxError as first:
        err = first
    lines = LineIndex(text)
    spans = statements(text)
    source = Source(name, text)
    statements_out: list = []
    comments: list = []
    errors: list[PtrSyntaxError] = []
    pieces: list[Source] = []
    pos = 0                       # where the text still to parse begins
    while True:
        e_off = lines.offset(err.pos.line, err.pos.col)
        _record(errors, err)
        # The statement holding the error: the last that starts at or before it.
        i = _span_at(spans, e_off, pos)
        if text.startswith("{", e_off):   # a { comment never closed: the rest is comment
            i, cut, resume = None, e_off, len(text)
        elif i is None:           # in a comment or blank after every statement
            cut, resume = e_off, _next_start(spans, e_off, text)
        else:
            cut, resume = spans[i].start, spans[i].end
        # What parsed before it (a block left open before it is dropped whole).
        while True:
            try:
                prog = _parse_piece(text, name, lines, pos, cut)
                break
            except PtrSyntaxError as inner:
                j = _span_at(spans, lines.offset(inner.pos.line, inner.pos.col), pos)
                if j is None or spans[j].start >= cut:
                    j = _last_span_before(spans, cut, pos)
                if j is None:     # pragma: no cover - blank text always parses
                    prog = None
                    break
                if i is not None and j < i:
                    resume = spans[i].start   # the statement at the error was not to blame
                cut = spans[j].start
        if prog is not None:
            statements_out.extend(prog.statements)
            comments.extend(prog.comments)
            pieces.append(prog.source)
        if resume <= pos:         # pragma: no cover - always moves on; a guard all the same
            resume = _advance(spans, pos, text)
        pos = resume
        if pos >= len(text) or len(errors) >= max_errors:
            break
        try:
            prog = _parse_piece(text, name, lines, pos, len(text))
        except PtrSyntaxError as e:
            err = e
            continue
        statements_out.extend(prog.statements)
        comments.extend(prog.comments)
        pieces.append(prog.source)
        break
    for s in pieces:
        if s is not None:
            _rehome(s, text)
    for e in errors:
        if e.pos.source is not None:
            _rehome(e.pos.source, text)
    errors.sort(key=lambda e: (e.pos.line, e.pos.col))
    return Recovered(A.Program(tuple(statements_out), source, tuple(comments)), errors)


def _record(errors: list, err: PtrSyntaxError) -> None:
    if errors and (errors[-1].pos.line, errors[-1].pos.col, errors[-1].message) == \
            (err.pos.line, err.pos.col, err.message):
        return
    errors.append(err)


def _span_at(spans: list[Span], off: int, floor: int) -> int | None:
    """Index of the statement holding offset ``off``: the last one starting at or before
    it (and at or after ``floor``) whose text, or the separator after it, reaches it."""
    lo, hi = 0, len(spans)
    while lo < hi:
        mid = (lo + hi) // 2
        if spans[mid].start <= off:
            lo = mid + 1
        else:
            hi = mid
    i = lo - 1
    if i < 0 or spans[i].start < floor:
        return None
    if off <= spans[i].end:
        return i
    return None


def _last_span_before(spans: list[Span], off: int, floor: int) -> int | None:
    for j in range(len(spans) - 1, -1, -1):
        if spans[j].start < off and spans[j].start >= floor:
            return j
    return None


def _next_start(spans: list[Span], off: int, text: str) -> int:
    for s in spans:
        if s.start > off:
            return s.start
    return len(text)


def _advance(spans: list[Span], pos: int, text: str) -> int:
    for s in spans:
        if s.end > pos:
            return s.end if s.start <= pos else s.start
    return len(text)


# -- the same, again and again, for a document being edited ---------------------------
CHUNK_LINES = 40  # statements are parsed in runs of about this many lines


class IncrementalParser:
    """:func:`parse_all` for one document as it is edited, reusing what did not change.

    The text is cut into chunks of about :data:`CHUNK_LINES` lines, each made of whole
    statements and starting at the beginning of a line where the statement scanner is in
    its fresh state (not in a comment, not in a macro block).  Each chunk is parsed alone
    (with recovery), as the parser meets it in the whole text.  After an edit only the
    chunks it touches are parsed again: the text before the edit keeps its chunks; from the
    chunk that holds the edit the scanner reads the new text until it is in its fresh state
    at the start of a chunk of the old text after the edit (typically the next one); that
    chunk and all after it are the old ones, their positions moved by the lines the edit
    added or took away (the same objects when it added none).  Where a chunk begins
    depends on the text of its first line, not on where it is, so that the new chunks
    meet the old ones again.  The result is what :func:`parse_all` gives for the whole text
    (the same statements, positions and errors)."""

    def __init__(self, name: str = "<input>", chunk_lines: int = CHUNK_LINES):
        self.name = name
        self.chunk_lines = chunk_lines
        self.source = Source(name, "")   # every position of every result quotes this
        self._text: str | None = None    # the text of the last parse
        self._chunks: list = []          # its _Chunk, in order
        self._result: Recovered | None = None

    def parse(self, text: str) -> Recovered:
        old = self._text
        if old is not None and text == old:
            return self._result
        if old is None:
            chunks = self._cut(text, 0, 1, len(text), statements(text))
        else:
            chunks = self._edit(old, text)
        stmts: list = []
        comments: list = []
        errors: list = []
        for c in chunks:
            stmts.extend(c.got[0])
            comments.extend(c.got[1])
            errors.extend(c.got[2])
        self._text, self._chunks = text, chunks
        _rehome(self.source, text)
        self._result = Recovered(A.Program(tuple(stmts), self.source, tuple(comments)), errors)
        return self._result

    def _edit(self, old: str, text: str) -> list:
        """The chunks of ``text``, the old text's where they did not change."""
        chunks = self._chunks
        p = _common_prefix(old, text)
        sfx = _common_suffix(old, text, min(len(old), len(text)) - p)
        delta = len(text) - len(old)
        q_old, q_new = len(old) - sfx, len(text) - sfx     # where the common end begins
        starts = [c.start for c in chunks]
        from bisect import bisect_left, bisect_right
        k = bisect_right(starts, p) - 1          # the chunk that holds the edit's start
        a0 = starts[k]
        j = bisect_left(starts, q_old + 1, k + 1)  # the first old chunk wholly after it
        spans: list = []
        resume = len(text)           # where the old chunks take over again (none: the end)
        n = len(chunks)
        scan = _scan_from(text, a0, spans)
        for r in scan:               # each place where the scanner is fresh again
            while j < n and starts[j] + delta < r:
                j += 1
            if j == n:
                break
            if starts[j] + delta == r:
                resume = r
                break
        if resume == len(text):
            j = n
            for _ in scan:           # to the end, with the last statement
                pass
        line0 = chunks[k].line
        new = chunks[:k] + self._cut(text, a0, line0, resume, spans)
        if j < len(chunks):
            dl = text.count("\n", p, q_new) - old.count("\n", p, q_old)
            for c in chunks[j:]:
                new.append(c if not dl and not delta else
                           _Chunk(c.start + delta, c.line + dl, c.text, c.base,
                                  c.got if not dl else _moved(c.base, _shift(c) + dl,
                                                              self.source)))
        return new

    def _cut(self, text: str, a0: int, line0: int, end: int, spans: list) -> list:
        """Chunks of ``text[a0:end]`` (a0 the start of a chunk at line ``line0``, ``end`` the
        start of the next or the text's end), whose statements are ``spans``; each parsed."""
        least = max(1, self.chunk_lines // 4)
        every = max(1, self.chunk_lines - least)
        cuts = [a0]
        first_line = line = line0
        at = a0
        prev = None
        for sp in spans:
            if sp.start >= end:
                break
            line += text.count("\n", at, sp.start)
            at = sp.start
            d = line - first_line
            if sp.start > cuts[-1] and (sp.start == 0 or text[sp.start - 1] == "\n") \
                    and (prev is None or prev.macro != "open") and d >= least \
                    and (d >= 4 * self.chunk_lines or _cut_here(text, sp.start, every)):
                cuts.append(sp.start)
                first_line = line
            prev = sp
        cuts.append(end)
        out = []
        line = line0
        for a, b in zip(cuts, cuts[1:]):
            chunk = text[a:b]
            rec = parse_all(chunk if a == 0 else "\n" + chunk, self.name)
            base = (rec.program.statements, rec.program.comments, rec.errors)
            c = _Chunk(a, line, chunk, base, None)
            c.got = _moved(base, _shift(c), self.source)
            out.append(c)
            line += chunk.count("\n")
        return out


class _Chunk:
    """A run of whole statements of the text: where it starts (offset, line), its text, what
    it parses to where it stands alone (``base``) and placed in the whole text (``got``):
    (statements, comments, errors) each."""

    __slots__ = ("start", "line", "text", "base", "got")

    def __init__(self, start: int, line: int, text: str, base: tuple, got):
        self.start, self.line, self.text, self.base, self.got = start, line, text, base, got


def _shift(c: _Chunk) -> int:
    """The lines by which a chunk's positions alone are moved to stand in the whole text (a
    chunk after the first is parsed after a line break: the lexer reads some words by context)."""
    return c.line - 1 if c.start == 0 else c.line - 2


def _common_prefix(a: str, b: str) -> int:
    """The length of the longest common prefix (by halving: each comparison runs in C)."""
    lo, hi = 0, min(len(a), len(b))
    if a[:hi] == b[:hi]:
        return hi
    while hi - lo > 64:
        mid = (lo + hi) // 2
        if a[lo:mid] == b[lo:mid]:
            lo = mid
        else:
            hi = mid
    while lo < hi and a[lo] == b[lo]:
        lo += 1
    return lo


def _common_suffix(a: str, b: str, most: int) -> int:
    """The length of the longest common suffix, at most ``most``."""
    na, nb = len(a), len(b)
    lo, hi = 0, most
    if a[na - hi:] == b[nb - hi:]:
        return hi
    while hi - lo > 64:
        mid = (lo + hi) // 2
        if a[na - mid:na - lo] == b[nb - mid:nb - lo]:
            lo = mid
        else:
            hi = mid
    while lo < hi and a[na - lo - 1] == b[nb - lo - 1]:
        lo += 1
    return lo


def _cut_here(text: str, start: int, every: int) -> bool:
    """Whether a chunk may begin with the line at ``start``: chosen by the line's own text
    (one line in ``every``, on average), so that an edit moves no chunk boundary but its own
    and the text's chunks stay the same above and below it."""
    from zlib import crc32   # here: ptr check does not need it (it costs its import)
    end = text.find("\n", start)
    return crc32(text[start:end if end >= 0 else len(text)].encode("utf-8", "replace")) \
        % every == 0


_FIELDS: dict = {}


def _moved(base: tuple, dl: int, source: Source) -> tuple:
    """(statements, comments, errors) with every position ``dl`` lines further down and
    quoting ``source``."""
    from copy import copy   # here: ptr check does not need it (it costs its import)
    stmts, comments, errors = base
    moved_errors = []
    for e in errors:
        c = copy(e)
        c.pos = Pos(source, e.pos.line + dl, e.pos.col)
        c.via = tuple(Pos(source, p.line + dl, p.col) for p in e.via)
        moved_errors.append(c)
    return (tuple(_move(s, dl, source) for s in stmts),
            tuple(_move(c, dl, source) for c in comments), moved_errors)


def _move(node, dl: int, source: Source):
    t = type(node)
    if t is Pos:
        return Pos(source, node.line + dl, node.col) if node.line else node
    if t is tuple:
        return tuple([_move(x, dl, source) for x in node])
    fields = _FIELDS.get(t)
    if fields is None:
        names = getattr(t, "__record_fields__", None)
        if names is None:
            return node          # str, float, None …
        fields = _FIELDS[t] = tuple(t.__record_setters__)
    new = _new(t)
    for name, put in fields:
        v = getattr(node, name)
        tv = type(v)
        if tv in _PLAIN:
            put(new, v)
        elif tv is Pos:
            put(new, _new_pos(source, v.line + dl, v.col) if v.line else v)
        else:
            put(new, _move(v, dl, source))
    return new


_PLAIN = frozenset({str, float, int, bool, type(None)})
_new = object.__new__
