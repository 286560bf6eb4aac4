"""``ptr check`` of a text that arrives in pieces, in memory bounded independently of its length.

:func:`check_stream` gives exactly what :func:`pointing.lang.checker.check_text` gives for the
whole text (the same problems, messages, positions and order), but never holds the whole
text nor its AST:

* :func:`chunks` cuts the text, as it arrives, into runs of about :data:`CHUNK_LINES` lines
  made of whole statements.  A run ends where a statement starts at the beginning of a line
  (so that the next run begins where the statement scanner of :mod:`pointing.lang.recover`
  is in its fresh state: not in a ``{`` comment, not in a macro block) and not after an
  unfinished macro block: the cuts that :class:`pointing.lang.recover.IncrementalParser`
  makes, whose result is :func:`~pointing.lang.recover.parse_all`'s for the whole text.  The
  scanner reads left to right, so where a statement starts in what has arrived so far is
  where it starts in the whole text.
* Each run is parsed alone (with recovery, sharing the whole text's budget of
  :data:`~pointing.lang.recover.MAX_ERRORS` syntax errors) and its statements are checked
  one by one against one checker state (the stacks' types, the cursors' depths, the
  register defaults, the macro table, the queue of operator actions), then dropped.  The
  state grows with the number of distinct macros, not with lines.
* A run is parsed where it stands (not padded with the lines before it), so its positions
  are its own; a problem's position (and its macro call sites) are moved to the whole text's
  lines when it is rendered, and a macro definition or a ``use`` (whose positions live on,
  in the table and in later messages) is moved when it is defined.  An excerpt quotes the
  line of the run that holds it (a macro keeps the lines of its own definition).
* Problems are rendered as they are found and kept on disk beyond a few MiB (a
  :class:`tempfile.SpooledTemporaryFile`): the whole check's syntax errors come first, as
  in ``check_text``, so the check's own findings can be written only at the end.  The
  syntax errors are at most ``MAX_ERRORS`` and are kept rendered in memory.  The queue of
  operator actions (a ``hand touch`` that no ``free`` has carried out yet: a warning at
  the end) is kept rendered too, and beyond a few thousand on disk.

Memory is bounded by the longest statement (a macro block, a ``{`` comment: a ``{`` never
closed makes the rest of the text one comment, which is held), not by the number of lines.
"""
from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Iterator, Sequence
from functools import lru_cache

TYPE_CHECKING = False   # typing costs milliseconds to import at start-up
if TYPE_CHECKING:
    from typing import TextIO

from . import ast as A
from .checker import EXPANDS, _Checker, check_expanded
from .errors import Pos, PtrError, Source
from .fileio import script_folder
from .macros import Expander, MacroTable, builtin_table
from .recover import MAX_ERRORS, _move, parse_all, statements

__all__ = ["CHUNK_LINES", "Runs", "check_stream", "chunks"]

CHUNK_LINES = 1000   # statements are parsed and checked in runs of about this many lines
SPOOL_BYTES = 1024 * 1024       # rendered problems kept in memory before they go to disk
QUEUE_RECORDS = 2048            # rendered queue warnings kept in memory before they go to disk


# -- cutting the text into runs of whole statements -------------------------------------
def _last_cut(window: str) -> int | None:
    """The offset of the last statement in ``window`` that a run may begin with: one that
    starts a line and does not end an unfinished macro block; None if there is none."""
    spans = statements(window)
    for j in range(len(spans) - 1, -1, -1):
        s = spans[j].start
        if s > 0 and window[s - 1] == "\n" and (j == 0 or spans[j - 1].macro != "open"):
            return s
    return None


def _quick_cut(window: str) -> int | None:
    """The offset of the last line of ``window`` (but its first) that begins with a character
    that may begin a statement (not a blank, ``#``, ``{`` or ``}``): where a run may begin
    if the text before it parses without an error (then it is made of whole statements and
    the statement scanner is in its fresh state there)."""
    end = len(window) - 1           # the window ends with a line break
    while True:
        i = window.rfind("\n", 0, end)
        if i < 0:
            return None
        c = window[i + 1]
        if not c.isspace() and c not in "#{}":
            return i + 1
        end = i


class Runs:
    """The runs of whole statements of the text made of ``pieces`` (cut anywhere), each
    about ``lines`` lines: :meth:`take` gives the next, :meth:`advance` goes past it."""

    def __init__(self, pieces: Iterable[str], lines: int = CHUNK_LINES):
        self.pieces = iter(pieces)
        self.lines = lines
        self.buf, self.pos, self.line, self.first = "", 0, 1, True
        self.have = 0           # line breaks in buf[pos:]
        self.need = lines       # lines to look through for a cut (doubled while none is found)
        self.done = False
        self._len = 0

    def take(self, careful: bool = False) -> tuple[str, int, bool, bool] | None:
        """(text, first line, first run?, sure?) of the next run, or None at the end.  A run
        that is not ``sure`` ends at a :func:`_quick_cut`, which holds only if the run parses
        without an error; else take it again, ``careful``: cut where the statement scanner
        says (the cuts of :class:`pointing.lang.recover.IncrementalParser`)."""
        while True:
            if self.have >= self.need:
                buf, pos = self.buf, self.pos
                end = pos
                for _ in range(self.need):
                    end = buf.find("\n", end) + 1
                window = buf[pos:end]
                cut = _last_cut(window) if careful or self.need > self.lines else _quick_cut(window)
                if cut is None and not careful:
                    careful = True
                    cut = _last_cut(window)
                if cut is None:     # one statement (or comment) longer than the window
                    self.need *= 2
                    continue
                self._len = cut
                return buf[pos:pos + cut], self.line, self.first, careful
            if self.done:
                if self.pos >= len(self.buf) and not self.first:
                    return None
                self._len = len(self.buf) - self.pos
                return self.buf[self.pos:], self.line, self.first, True
            piece = next(self.pieces, None)
            if piece is None:
                self.done = True
                continue
            if self.pos:
                self.buf, self.pos = self.buf[self.pos:], 0
            self.buf += piece
            self.have += piece.count("\n")

    def advance(self) -> None:
        """Go past the run :meth:`take` gave last."""
        n = self.buf.count("\n", self.pos, self.pos + self._len)
        self.line += n
        self.have -= n
        self.pos += self._len
        self.first, self.need = False, self.lines


def chunks(pieces: Iterable[str], lines: int = CHUNK_LINES) -> Iterator[tuple[str, int, bool]]:
    """(text, first line, first?) of each run of whole statements of the text made of
    ``pieces``, cut where the statement scanner says; the runs, joined, are the text."""
    runs = Runs(pieces, lines)
    while True:
        got = runs.take(careful=True)
        if got is None:
            return
        yield got[:3]
        runs.advance()


# -- positions in the whole text -------------------------------------------------------
class _Text(str):
    """A run's text as the parser reads it; ``off`` lines before its first (a run after the
    first is read after a line break, as the parser meets it in the whole text)."""

    @classmethod
    def of_run(cls, text: str, line: int, first: bool, name: str) -> "_Text":
        """The text of the run that begins on the whole text's line ``line``, as
        :meth:`Runs.take` gives it (``first``: the text's first run), in the file ``name``."""
        t = cls(text if first else "\n" + text)
        t.off, t.name = (0 if first else line - 2), name
        return t

    def lines(self) -> list:
        got = self.__dict__.get("_lines")
        if got is None:  # as Source.line counts: only \n ends a line
            got = self._lines = [t[:-1] if t.endswith("\r") else t for t in self.split("\n")]
        return got

    def window(self) -> "_Window":
        got = self.__dict__.get("_window")
        if got is None:
            got = self._window = _Window(self.name, self.lines(), 1 + self.off)
        return got


class _Window(Source):
    """Some lines of the whole text (the lines ``first`` … of it), as a Source."""

    __slots__ = ("first", "some")

    def __init__(self, name: str, some: list, first: int):
        super().__init__(name, "")
        self.first, self.some = first, some

    def line(self, n: int) -> str:
        i = n - self.first
        return self.some[i] if 0 <= i < len(self.some) else ""

    def __repr__(self) -> str:
        return f"Source({self.name!r}, lines {self.first}…)"


def _whole(pos: Pos) -> Pos:
    """``pos`` in the whole text's lines (a run's positions are its own)."""
    src = pos.source
    if src is None or type(src) is _Window or not pos.line:
        return pos
    t = src.text
    if type(t) is not _Text:
        return pos          # a library's, or already the whole text's
    return Pos(t.window(), pos.line + t.off, pos.col)


def _placed(err: PtrError) -> PtrError:
    err.pos = _whole(err.pos)
    if err.via:
        err.via = tuple(_whole(p) for p in err.via)
    return err


def _last_line(node, hi: int) -> int:
    t = type(node)
    if t is Pos:
        return max(hi, node.line)
    if t is tuple:
        for x in node:
            hi = _last_line(x, hi)
        return hi
    fields = getattr(t, "__record_fields__", None)
    if fields:
        for n in fields:
            hi = _last_line(getattr(node, n), hi)
    return hi


def _defined(st, t: _Text):
    """A macro definition or ``use`` moved to the whole text's lines, quoting its own lines
    (its positions live on: in the macro table, in messages about later calls)."""
    lo = st.pos.line
    hi = _last_line(st, lo)
    return _move(st, t.off, _Window(t.name, t.lines()[lo - 1:hi], lo + t.off))


# -- records on disk: (anchor, warning?, rendered text) --------------------------------------
@lru_cache(maxsize=1)
def _head():
    import struct   # here: a check that finds nothing writes no record
    return struct.Struct("<qBI")


def _write(f, anchor: int, warn: bool, text: str) -> None:
    b = text.encode("utf-8", "surrogatepass")
    f.write(_head().pack(anchor, warn, len(b)))
    f.write(b)


def _read(f):
    head = _head()
    h = f.read(head.size)
    if len(h) < head.size:
        return None
    anchor, warn, n = head.unpack(h)
    return anchor, bool(warn), f.read(n).decode("utf-8", "surrogatepass")


class _Queue:
    """The checker's queue of operator actions, for a check that streams.

    The checker appends ``(kind, pos, via, anchor)``, pops from the front (``free``,
    ``joy``, ``calibrate``), clears it (``hand clear``) and asks its length.  Items are
    numbered; the queue is the numbers ``head`` … ``tail``.  A statement that fails is
    undone to a mark (``head``, ``tail``), so nothing is dropped until :meth:`commit`
    (after a run): then what was carried out is dropped, and what is still waiting becomes
    the warning it will be if no ``free`` comes, rendered (it quotes its own lines), in
    memory up to :data:`QUEUE_RECORDS` of them, beyond that on disk."""

    def __init__(self, render):
        self.render = render      # [(kind, pos, via, anchor)] → [(anchor, text)]
        self.head = self.tail = self.base = 0
        self.hot: list = []       # items base … tail-1, as the checker gave them
        self.mem: deque = deque()  # rendered: the newest of cold_seq … base-1
        self.disk = None          # rendered: the oldest of them
        self.disk_n = 0
        self.rd = 0               # where the oldest on disk begins
        self.cold_seq = 0

    def append(self, item) -> None:
        self.hot.append(item)
        self.tail += 1

    def popleft(self):
        if self.head >= self.tail:
            raise IndexError("pop from an empty queue")
        self.head += 1

    def clear(self) -> None:
        self.head = self.tail

    def __len__(self) -> int:
        return self.tail - self.head

    def __bool__(self) -> bool:
        return self.tail > self.head

    def mark(self) -> tuple:
        return self.head, self.tail

    def rewind(self, mark: tuple) -> None:
        self.head, self.tail = mark
        del self.hot[self.tail - self.base:]

    def commit(self) -> None:
        k = min(self.head, self.base) - self.cold_seq
        if k > 0:               # carried out: dropped, the oldest first
            self._drop(k)
            self.cold_seq += k
        if self.head > self.base:
            self.cold_seq = self.head
        live = self.hot[max(self.head - self.base, 0):]
        if live:
            self.mem.extend(self.render(live))
        self.base, self.hot = self.tail, []
        if len(self.mem) > QUEUE_RECORDS:
            if self.disk is None:
                import tempfile
                self.disk = tempfile.TemporaryFile(prefix="ptr-check-queue-")
            self.disk.seek(0, 2)
            for anchor, text in self.mem:
                _write(self.disk, anchor, True, text)
            self.disk_n += len(self.mem)
            self.mem.clear()

    def _drop(self, k: int) -> None:
        if self.disk_n:
            n = min(k, self.disk_n)
            self.disk.seek(self.rd)
            for _ in range(n):
                _read(self.disk)
            self.rd = self.disk.tell()
            self.disk_n -= n
            k -= n
            if not self.disk_n:
                self.disk.seek(0)
                self.disk.truncate()
                self.rd = 0
        for _ in range(k):
            self.mem.popleft()

    def waiting(self) -> Iterator[tuple[int, str]]:
        """(anchor, text) of every warning still waiting, in order (after :meth:`commit`)."""
        if self.disk_n:
            self.disk.seek(self.rd)
            for _ in range(self.disk_n):
                anchor, _w, text = _read(self.disk)
                yield anchor, text
        yield from self.mem

    def close(self) -> None:
        if self.disk is not None:
            self.disk.close()


# -- the check -------------------------------------------------------------------------
def check_stream(pieces: Iterable[str], name: str = "<input>", *, out: TextIO,
                 base_dir: Path | None = None, search_path: Sequence[Path] = (),
                 table: MacroTable | None = None, interactive: bool = False,
                 chunk_lines: int = CHUNK_LINES) -> tuple[int, int]:
    """Check the text made of ``pieces`` as :func:`pointing.lang.checker.check_text` would
    the whole of it, and write every problem rendered (one ``print`` each) to ``out``;
    returns (errors, warnings).  Nothing is written until the last piece has been read, so
    a piece that cannot be read (its iterator raises) leaves ``out`` untouched."""
    if base_dir is None:
        base_dir = script_folder(name)
    checker = _Checker(interactive)

    def render_waiting(items):
        tmp = _Checker(interactive)
        tmp.state.queue = deque((k, _whole(p), tuple(_whole(v) for v in via), a)
                                for k, p, via, a in items)
        tmp.finish()
        return [(a, e.render()) for a, _, e in tmp.problems]

    queue = _Queue(render_waiting)
    checker.state.queue = queue     # the state's snapshot marks it; a restore rewinds it
    table = table.copy() if table is not None else builtin_table()
    expander = Expander(table, search_path, warn=checker.report)
    run = checker.run
    problems = checker.problems
    syntax: list[str] = []
    spool = None    # made at the first problem (tempfile costs milliseconds to import)
    errors = warnings = 0
    budget = MAX_ERRORS
    index = 0
    try:
        runs = Runs(pieces, chunk_lines)
        while True:
            got = runs.take()
            if got is None:
                break
            text, line, first, sure = got
            if budget <= 0:
                runs.advance()
                continue        # the rest is read all the same (it must be UTF-8, …)
            t = _Text.of_run(text, line, first, name)
            rec = parse_all(t, name, budget)
            if rec.errors and not sure:   # the quick cut may not hold: cut as the scanner says
                got = runs.take(careful=True)
                if got[0] != text:
                    text, line, first, sure = got
                    t = _Text.of_run(text, line, first, name)
                    rec = parse_all(t, name, budget)
            runs.advance()
            budget -= len(rec.errors)
            for e in rec.errors:
                syntax.append(_placed(e).render())
            for stmt in rec.program.statements:
                checker.anchor = index
                index += 1
                tp = type(stmt)
                if tp not in EXPANDS:       # its own expansion
                    run(stmt)
                    continue
                if tp is not A.MacroCall:   # a definition or use: its positions live on
                    stmt = _defined(stmt, t)
                check_expanded(checker, expander, stmt, base_dir)
            if problems and spool is None:
                import tempfile
                spool = tempfile.SpooledTemporaryFile(max_size=SPOOL_BYTES, prefix="ptr-check-")
            for anchor, _, e in problems:
                warn = e.severity == "warning"
                warnings += warn
                errors += not warn
                _write(spool, anchor, warn, _placed(e).render())
            problems.clear()
            queue.commit()
        errors += len(syntax)
        # The whole check's order: syntax errors, then the check's findings by statement,
        # each action never carried out after the findings of its own statement.
        for s in syntax:
            print(s, file=out)
        if spool is not None:
            spool.seek(0)
        waiting = queue.waiting()
        w = next(waiting, None)
        while True:
            r = _read(spool) if spool is not None else None
            if r is None:
                break
            while w is not None and w[0] < r[0]:
                print(w[1], file=out)
                warnings += 1
                w = next(waiting, None)
            print(r[2], file=out)
        while w is not None:
            print(w[1], file=out)
            warnings += 1
            w = next(waiting, None)
    finally:
        if spool is not None:
            spool.close()
        queue.close()
    return errors, warnings
