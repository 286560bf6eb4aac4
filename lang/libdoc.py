"""``ptr doc LIB.ptr…``: a Markdown reference of the macros of libraries, to publish.

For each library: its opening comment, a table of its macros, then for each
macro its signature, its leading comment, where it is defined, which macros it
calls (and where those are defined: built in, in this library, or in a library
it uses) and which macros of the library call it.  What it knows it takes from
:mod:`pointing.lang.ide` (the same analysis the language server makes), so the
reference and the editor agree.

Exit status: 0; 1 if a library has a syntax error (the error goes to standard
error, and what parsed is still documented); 2 if a file cannot be read or the
output cannot be written.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Sequence, TextIO

from . import ast as A
from .ide import Analysis, MacroSite, _visible, analyse
from .tools import Unreadable, read_script

__all__ = ["document_library", "cmd_doc"]


def _calls(body) -> list[str]:
    out: list[str] = []
    for st in body:
        if isinstance(st, A.MacroCall) and st.name not in out:
            out.append(st.name)
    return out


def _opening_comment(an: Analysis) -> str:
    """The library's first comment, if it comes before its first statement and is not
    the leading comment of a macro."""
    from .ide import _comment_text
    comments = an.recovered.program.comments
    if not comments:
        return ""
    first = comments[0]
    stmts = an.recovered.program.statements
    if stmts and (stmts[0].pos.line, stmts[0].pos.col) < (first.pos.line, first.pos.col):
        return ""
    text = _comment_text(first.text)
    if any(m.doc and m.doc.startswith(text) for m in an.doc.macros):
        return ""
    return text


def _where(m: MacroSite, here: str) -> str:
    if m.builtin:
        return "built in"
    if m.file == here:
        return f"line {m.name_range.line}"
    return f"`{Path(m.file).name}`, line {m.name_range.line}"


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def document_library(text: str, name: str, shown: str | None = None) -> tuple[str, list]:
    """(Markdown, syntax errors) for one library; ``shown`` is the name the text gives it."""
    shown = shown or name
    an = analyse(text, name, check=False)
    known = _visible(an)
    macros = an.doc.macros
    called_by: dict[str, list[str]] = {}
    for m in macros:
        for c in _calls(m.mdef.body):
            called_by.setdefault(c, [])
            if m.name not in called_by[c]:
                called_by[c].append(m.name)
    lines = [f"# `{Path(shown).name}`", ""]
    opening = _opening_comment(an)
    if opening:
        lines += [opening, ""]
    uses = [u.path for u, _ in an.doc.uses]
    if uses:
        lines += ["Uses " + ", ".join(f"`{u}`" for u in uses) + ".", ""]
    if not macros:
        lines += ["This file defines no macros.", ""]
        return "\n".join(lines), an.recovered.errors
    lines += ["| macro | what it does |", "|---|---|"]
    for m in macros:
        first = _first_sentence(m.doc)
        lines.append(f"| [`{_md_cell(m.signature[len('macro '):])}`](#{_anchor(m)}) | "
                     f"{_md_cell(first)} |")
    lines.append("")
    for m in macros:
        lines += [f"## {m.name.lower()}", "", "```ptr", m.signature, "```", ""]
        if m.doc:
            lines += [m.doc, ""]
        lines.append(f"- defined in `{shown}`, line {m.name_range.line}"
                     + (" (a block macro)" if m.mdef.block else ""))
        calls = _calls(m.mdef.body)
        if calls:
            parts = []
            for c in calls:
                d = known.get(c)
                where = _where(d, an.name) if d is not None else "not defined anywhere it can see"
                parts.append(f"`{c.lower()}` ({where})")
            lines.append("- calls " + ", ".join(parts))
        else:
            lines.append("- calls no macro")
        users = called_by.get(m.name, [])
        if users:
            lines.append("- called by " + ", ".join(f"`{u.lower()}`" for u in users))
        lines.append("")
    return "\n".join(lines), an.recovered.errors


def _first_sentence(doc: str) -> str:
    text = " ".join(doc.split("\n\n")[0].split()) if doc else ""
    m = re.search(r"(?<=[.!?])\s", text)
    return text[:m.start()] if m else text


def _anchor(m: MacroSite) -> str:
    return m.name.lower()


def cmd_doc(paths: Sequence[str], *, output: str | None = None, stdout: TextIO,
            stderr: TextIO) -> int:
    """``ptr doc``: 0 fine, 1 a syntax error in a library, 2 unreadable or unwritable."""
    parts, status = [], 0
    for path in paths:
        try:
            name, text = read_script(path)
        except Unreadable as e:
            print(f"ptr doc: {e}", file=stderr)
            status = 2
            continue
        full = str(Path(path).resolve()) if path != "-" else name
        md, errors = document_library(text, full, shown=name)
        for e in errors:
            print(e.render(), file=stderr)
        if errors:
            status = max(status, 1)
        parts.append(md)
    out = "\n".join(parts)
    if output:
        from .model_io import write_atomic
        try:
            write_atomic(output, out)
        except OSError as e:
            print(f"ptr doc: cannot write {output}: {e.strerror or e}", file=stderr)
            return 2
    else:
        stdout.write(out)
    return status
