"""The interactive interpreter's journal: every statement that ran, as a ``.ptr`` script.

A journal is a plain session script.  Each statement that ran is appended as it
was typed, then the file is flushed and fsync'd, so a crash or a closed terminal
loses nothing; ``ptr repl --resume JOURNAL`` replays it and carries on,
appending to the same file.  What the script cannot say directly is written as
statements that reproduce it:

* an interactive motion (jog mode, opened by ``free``/``joy`` with no ``hand``
  action queued) becomes the ``hand joints …`` of where the person left the
  arm, written before the statement whose ``free`` it answers;
* ``edit s:`` (a stack register popped into the line, O: untouched) becomes
  ``s:↑`` and ``o:↑`` (and statements that make S: the last register named
  again);
* a statement that failed changed nothing, so it is not written, but if the
  arm moved while it ran (the arm cannot be put back), ``hand joints …`` and
  ``free`` put the arm where it was left.

The header (``#`` comments) records when and where the session started and
the options it ran with, so that a resume can use the same scene.

A statement is journalled byte for byte as it was typed: text read with invalid
UTF-8 (held as surrogate escapes) is written back as the same bytes, and read so
again on resume, so every statement that ran replays.

A journal whose end was torn (the process killed mid-write, a disk that lost its
last block) can end in a partial line, or inside a ``macro … end`` block or a
``{`` comment that was never closed.  Nothing of such a tail ran, so a resume
does not replay it (:func:`split_torn`), and before it appends it turns the tail
into ``#`` comments (:meth:`Journal.append_to`), so that what is appended later
can never be absorbed into the unfinished block.
"""
from __future__ import annotations

import os
import shlex
import time
from dataclasses import dataclass, field
from pathlib import Path

from pointing.lang import fileio
from pointing.lang.errors import PtrError
from pointing.lang.parser import parse

FORMAT = "ptr journal 1"
ERRORS = "surrogateescape"   # bytes that are not UTF-8 go back to the file as they came
TORN_NOTE = "# the journal was cut here; these lines did not run (kept as comments):"


def read_journal(path) -> str:
    """A journal's text (a regular file within ``fileio.LIMITS['journal']``; invalid
    UTF-8 kept as surrogate escapes).  Raises FileProblem."""
    data = fileio.read_bytes(path, "journal")
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    return data.decode("utf-8", ERRORS)


def split_torn(text: str) -> tuple[str, str]:
    """(the intact journal, its torn tail).  The tail is a last line without its newline
    (every write ends one), and an unfinished macro block or ``{`` comment before it."""
    cut = text.rfind("\n") + 1
    intact, torn = text[:cut], text[cut:]
    try:
        parse(intact, "<journal>")
        return intact, torn
    except PtrError:
        pass
    # Find where the last chunk starts, chunking lines as the replay does.
    lines = intact.splitlines(keepends=True)
    chunk_start, chunk = 0, []
    offset = 0
    for line in lines:
        if not chunk:
            chunk_start = offset
        chunk.append(line)
        offset += len(line)
        try:
            parse("".join(chunk), "<journal>")
        except PtrError as e:
            if getattr(e, "incomplete", False):
                continue
        chunk = []
    if chunk:  # unfinished at the end
        return intact[:chunk_start], intact[chunk_start:] + torn
    return intact, torn


def quarantine(torn: str) -> str:
    """The torn tail as comment lines (ending in a newline)."""
    if not torn:
        return ""
    lines = torn.split("\n")
    if lines[-1] == "":
        lines.pop()
    return TORN_NOTE + "\n" + "".join(f"# | {line.rstrip(chr(13))}\n" for line in lines)


def state_dir() -> Path:
    """The per-user state folder: ``$XDG_STATE_HOME/pointing`` or ``~/.local/state/pointing``."""
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(base) / "pointing"


def history_path() -> Path:
    """Where the interpreter keeps the history of typed lines (across sessions)."""
    return state_dir() / "history"


def new_journal_path(now: float | None = None) -> Path:
    """A new, timestamped journal file name in the state folder (not created)."""
    folder = state_dir() / "journals"
    stamp = time.strftime("%Y%m%d-%H%M%S", time.localtime(now))
    path = folder / f"session-{stamp}.ptr"
    n = 1
    while path.exists():
        n += 1
        path = folder / f"session-{stamp}-{n}.ptr"
    return path


ARM_OPTIONS = ("arm", "arm_flange", "arm_base", "arm_pointer")


@dataclass
class Header:
    """What a journal's header says about the session that wrote it."""
    folder: str | None = None
    scene: str | None = None
    no_arm: bool = False
    lib: list[str] = field(default_factory=list)
    #: The --arm options: {"arm": FILE, "arm_flange": …, "arm_base": …, "arm_pointer": …}.
    arm: dict = field(default_factory=dict)

    def options(self) -> str:
        opts = []
        if self.no_arm:
            opts.append("--no-arm")
        if self.scene:
            opts += ["--scene", self.scene]
        for key in ARM_OPTIONS:
            if self.arm.get(key):
                opts += ["--" + key.replace("_", "-"), self.arm[key]]
        for d in self.lib:
            opts += ["-I", d]
        return " ".join(shlex.quote(o) for o in opts)


def is_journal(text: str) -> bool:
    """True if ``text`` starts like a journal this module wrote (so it may be appended to)."""
    return any(line.strip() == f"# {FORMAT}" for line in text.splitlines()[:10])


def read_header(text: str) -> Header:
    """The ``# folder:`` and ``# options:`` lines at the top of a journal."""
    h = Header()
    for line in text.splitlines()[:40]:
        s = line.strip()
        if s.startswith("# folder:"):
            h.folder = s[len("# folder:"):].strip() or None
        elif s.startswith("# options:"):
            try:
                words = shlex.split(s[len("# options:"):])
            except ValueError:
                continue
            i = 0
            while i < len(words):
                w = words[i]
                if w == "--no-arm":
                    h.no_arm = True
                elif w == "--scene" and i + 1 < len(words):
                    h.scene = words[i + 1]
                    i += 1
                elif w.startswith("--arm") and w[2:].replace("-", "_") in ARM_OPTIONS \
                        and i + 1 < len(words):
                    h.arm[w[2:].replace("-", "_")] = words[i + 1]
                    i += 1
                elif w in ("-I", "--lib") and i + 1 < len(words):
                    h.lib.append(words[i + 1])
                    i += 1
                i += 1
    return h


def _newline_before(f, pos: int) -> bool:
    f.seek(pos - 1)
    ok = f.read(1) == b"\n"
    f.seek(pos)
    return ok


class Journal:
    """An append-only journal file; every write is flushed and fsync'd."""

    def __init__(self, path: Path, fh):
        self.path = path
        self._fh = fh

    @classmethod
    def create(cls, path: Path, header: Header) -> "Journal":
        """Start a new journal (the file must not exist yet)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(path, "x", encoding="utf-8", errors=ERRORS, newline="\n")
        j = cls(path, fh)
        stamp = time.strftime("%Y-%m-%d %H:%M:%S")
        j._write(
            "{ A journal of the pointing system's interactive interpreter: every statement\n"
            "  that ran, in order.  Replay it and carry on with: ptr repl --resume THIS-FILE }\n"
            f"# {FORMAT}\n"
            f"# started: {stamp}\n"
            f"# folder: {header.folder or os.getcwd()}\n"
            f"# options: {header.options()}\n")
        return j

    @classmethod
    def append_to(cls, path: Path, torn: str = "") -> "Journal":
        """Carry on writing an existing journal (after a resume).  ``torn`` is the tail
        that :func:`split_torn` found: it is rewritten as comments first."""
        path = Path(path)
        with open(path, "r+b") as f:
            end = f.seek(0, os.SEEK_END)
            if torn:
                tail = torn.encode("utf-8", ERRORS)
                start = max(end - len(tail), 0)
                f.seek(start)
                f.write(("\n" if start and not _newline_before(f, start) else "").encode()
                        + quarantine(torn).encode("utf-8", ERRORS))
                f.truncate()
                f.flush()
                os.fsync(f.fileno())
                end = f.tell()
            ends_clean = end == 0
            if not ends_clean:
                f.seek(-1, os.SEEK_END)
                ends_clean = f.read(1) == b"\n"
        fh = open(path, "a", encoding="utf-8", errors=ERRORS, newline="\n")
        j = cls(path, fh)
        j._write(("" if ends_clean else "\n") + f"# resumed: {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
        return j

    def _write(self, text: str) -> None:
        self._fh.write(text)
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def write(self, lines: list[str]) -> None:
        """Append statements (one text each; a text may span lines), durably."""
        if lines:
            self._write("".join(t.rstrip("\n") + "\n" for t in lines))

    def comment(self, text: str) -> None:
        self._write("".join(f"# {line}\n" for line in text.splitlines()))

    def close(self) -> None:
        try:
            self._fh.close()
        except OSError:  # pragma: no cover
            pass
