"""The ``ptr check`` and ``ptr fmt`` commands (the CLI parses their arguments).

``ptr check FILE…``
    Parses, expands macros and checks each file (:mod:`pointing.lang.checker`):
    every syntax error (the parse recovers at the next statement,
    :mod:`pointing.lang.recover`), then the check's findings on what parsed.
    Every problem is written to standard output, rendered as
    ``file:line:col: error: message``, the source line, a caret and the macro
    call sites; then a summary line (``2 errors, 1 warning in 1 file``) goes to
    standard error.  Exit status: 0 if there are no errors (warnings are fine),
    1 if there is any, 2 if a file could not be read.

``ptr fmt [--ascii | --unicode] [--check] FILE…``
    Writes each file's canonical text (:mod:`pointing.lang.formatter`) to
    standard output, Unicode spellings unless ``--ascii``.  With ``--check``
    it writes, for each file whose text would change, a unified diff from its text
    to the canonical one (nothing for a file already canonical), and exits 1 if
    there is any.  A syntax error is reported on standard error as
    in check (exit 1).  Exit status 2 if a file could not be read.

``-`` names standard input.  Files are read as UTF-8 (a byte-order mark is
allowed).  Bad input never ends in a Python traceback.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Sequence, TextIO

from . import fileio
from .errors import PtrError
from .formatter import format_program
from .parser import parse

__all__ = ["cmd_check", "cmd_fmt"]

STDIN_NAME = "<stdin>"


class Unreadable(Exception):
    """A script that cannot be read (missing, a folder, not UTF-8 …); the message says why."""


def read_script(path: str, stdin=None) -> tuple[str, str]:
    """(name for messages, text) of a file, or of standard input for ``-``.  A file must be
    a regular file of at most ``fileio.LIMITS["script"]`` bytes (checked before reading)."""
    limit = fileio.LIMITS["script"]
    if path == "-":
        stream = stdin if stdin is not None else sys.stdin
        name = STDIN_NAME
        try:
            data = stream.buffer.read(limit + 1) if hasattr(stream, "buffer") else stream.read(limit + 1)
        except (OSError, ValueError) as e:
            raise Unreadable(f"cannot read standard input: {e}") from None
        if len(data) > limit:
            raise Unreadable(f"cannot read standard input: it is more than the "
                             f"{limit // fileio.MiB} MiB a script may be")
        if isinstance(data, str):
            return name, data
    else:
        name = path
        try:
            data = fileio.read_bytes(path, "script")
        except fileio.FileProblem as e:
            raise Unreadable(str(e)) from None
    try:
        return name, data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise Unreadable(f"cannot read {name}: it is not UTF-8 text "
                          f"(byte {e.start}, line {line})") from None


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def cmd_check(paths: Sequence[str], *, stdout: TextIO, stderr: TextIO, stdin=None,
              search_path: Sequence[Path] = ()) -> int:
    """``ptr check``: 0 no errors, 1 errors, 2 an unreadable file."""
    from .checker import check_text  # here, so that ptr fmt need not load it (nor numpy)
    errors = warnings = files = unreadable = 0
    for path in paths:
        try:
            name, text = read_script(path, stdin)
        except Unreadable as e:
            print(f"ptr check: {e}", file=stderr)
            unreadable += 1
            continue
        files += 1
        base = Path(path).parent if path != "-" else None
        try:
            problems = check_text(text, name, base_dir=base, search_path=search_path)
        except Exception as e:  # pragma: no cover - a bug must not end in a traceback
            print(f"ptr check: internal error while checking {name}: {type(e).__name__}: {e} "
                  "(please report it)", file=stderr)
            unreadable += 1
            continue
        for p in problems:
            if p.severity == "warning":
                warnings += 1
            else:
                errors += 1
            print(p.render(), file=stdout)
    summary = f"{_plural(errors, 'error')}, {_plural(warnings, 'warning')} in {_plural(files, 'file')}"
    if unreadable:
        summary += f" ({_plural(unreadable, 'file')} could not be read)"
    print(summary, file=stderr)
    if unreadable:
        return 2
    return 1 if errors else 0


def cmd_fmt(paths: Sequence[str], *, ascii: bool = False, unicode: bool = False,
            check: bool = False, stdout: TextIO, stderr: TextIO, stdin=None) -> int:
    """``ptr fmt``: 0 fine, 1 a syntax error (or, with check, a file would change), 2 unreadable."""
    if ascii and unicode:
        print("ptr fmt: choose one of --ascii and --unicode", file=stderr)
        return 2
    status = 0
    for path in paths:
        try:
            name, text = read_script(path, stdin)
        except Unreadable as e:
            print(f"ptr fmt: {e}", file=stderr)
            status = 2
            continue
        try:
            program = parse(text, name)
            out = format_program(program, ascii=ascii)
        except PtrError as e:
            print(e.render(), file=stderr)
            status = max(status, 1)
            continue
        except Exception as e:  # pragma: no cover - a bug must not end in a traceback
            print(f"ptr fmt: internal error while formatting {name}: {type(e).__name__}: {e} "
                  "(please report it)", file=stderr)
            status = 2
            continue
        if check:
            if out != text:  # say what would change: a unified diff, the file's name first
                import difflib
                diff = difflib.unified_diff(text.splitlines(keepends=True),
                                            out.splitlines(keepends=True),
                                            fromfile=name, tofile=f"{name} (ptr fmt)")
                for line in diff:
                    stdout.write(line if line.endswith("\n") else line + "\n\\ No newline at end of file\n")
                status = max(status, 1)
        else:
            stdout.write(out)
    return status
