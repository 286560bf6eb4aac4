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
"""
from __future__ import annotations

import os
import shlex
import time
from dataclasses import dataclass, field
from pathlib import Path

FORMAT = "ptr journal 1"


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


@dataclass
class Header:
    """What a journal's header says about the session that wrote it."""
    folder: str | None = None
    scene: str | None = None
    no_arm: bool = False
    lib: list[str] = field(default_factory=list)

    def options(self) -> str:
        opts = []
        if self.no_arm:
            opts.append("--no-arm")
        if self.scene:
            opts += ["--scene", self.scene]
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
                elif w in ("-I", "--lib") and i + 1 < len(words):
                    h.lib.append(words[i + 1])
                    i += 1
                i += 1
    return h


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
        fh = open(path, "x", encoding="utf-8", newline="\n")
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
    def append_to(cls, path: Path) -> "Journal":
        """Carry on writing an existing journal (after a resume)."""
        path = Path(path)
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            ends_clean = f.tell() == 0
            if not ends_clean:
                f.seek(-1, os.SEEK_END)
                ends_clean = f.read(1) == b"\n"
        fh = open(path, "a", encoding="utf-8", newline="\n")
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
