"""Highlighting and completion of PTR text in the input line.

:func:`tokens` classes the text by simple token kinds (it is not the grammar and
never fails); :func:`highlight` turns them into prompt_toolkit style fragments;
:func:`make_completer` offers commands, macros, nodes, scene frames and files.
"""
from __future__ import annotations

import re
from typing import Callable, Iterable

from pointing.lang.parser import RESERVED
from pointing.runtime.repl.core import REPL_COMMANDS, View
from pointing.runtime.repl.help import HELP

_TOKEN = re.compile(r"""
  (?P<comment>\{[^}]*\}?|\#[^\n]*)
| (?P<string>"[^"\n]*"?)
| (?P<frame>[a-z_][a-z0-9_]*(?:::[a-z_][a-z0-9_]*)+)
| (?P<register>[a-z]:(?!:))
| (?P<exch>↔|<->)
| (?P<arrow>←|<-)
| (?P<pop>↑|\^)
| (?P<number>[+-]?(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?)
| (?P<nav>∧|∨|/\\|\\/|<|>)
| (?P<op>--|[-+*/])
| (?P<loc>[@|])
| (?P<param>\$[a-z][a-z0-9_]*)
| (?P<word>[a-z][a-z0-9_]*(?:\.[a-z][a-z0-9_]*)*)
| (?P<sep>;)
| (?P<newline>\n)
| (?P<space>[ \t\r\f]+)
| (?P<other>.)
""", re.I | re.X)

KEYWORDS = frozenset(RESERVED - {"v", "t"}) | {"end"}
STATEMENT_WORDS = ("new", "rigid", "nonrigid", "independent", "kill", "copy", "merge", "free",
                   "joy", "save", "load", "al", "use", "edit", "print", "show", "set", "hand",
                   "scene", "macro")
PATH_WORDS = ("save", "load", "al", "use")
_PATH_TOKEN = re.compile(r"[^\s;{}#\"]+")


def tokens(text: str) -> list[tuple[str, str]]:
    """(class, text) tokens of PTR text, for highlighting and completion only.

    Words are classed as keyword, literal (v, t) or name; the word after save,
    load, al and use is a path.  This is not the grammar: it never fails."""
    out = []
    i = 0
    expect_path = False
    while i < len(text):
        if expect_path:
            m = re.compile(r"[ \t]+").match(text, i)
            if m:
                out.append(("space", m.group()))
                i = m.end()
                continue
            m = _PATH_TOKEN.match(text, i)
            expect_path = False
            if m and text[i] != '"':
                out.append(("path", m.group()))
                i = m.end()
                continue
        m = _TOKEN.match(text, i)
        kind = m.lastgroup
        tok = m.group()
        if kind == "word":
            low = tok.lower()
            if low in KEYWORDS:
                kind = "keyword"
                expect_path = low in PATH_WORDS
            elif low in ("v", "t"):
                kind = "literal"
            else:
                kind = "name"
        out.append((kind, tok))
        i = m.end()
    return out


STYLE_OF = {
    "comment": "class:pt.comment", "string": "class:pt.string", "path": "class:pt.string",
    "frame": "class:pt.frame", "register": "class:pt.register", "arrow": "class:pt.arrow",
    "exch": "class:pt.arrow", "pop": "class:pt.arrow", "number": "class:pt.number",
    "nav": "class:pt.op", "op": "class:pt.op", "loc": "class:pt.loc", "param": "class:pt.param",
    "keyword": "class:pt.keyword", "literal": "class:pt.literal", "name": "class:pt.name",
    "macro": "class:pt.macro", "sep": "", "space": "", "newline": "", "other": "class:pt.other",
}


def highlight(text: str, macros: Iterable[str] = ()) -> list[list[tuple[str, str]]]:
    """Style fragments per line (a ``{`` comment may span lines)."""
    macros = set(macros)
    lines: list[list[tuple[str, str]]] = [[]]
    first = True
    for kind, tok in tokens(text):
        if kind == "name" and tok.lower() in macros:
            kind = "macro"
        if kind == "name" and first and tok.lower() in REPL_COMMANDS:
            kind = "keyword"
        if kind not in ("space", "comment", "newline"):
            first = kind == "sep"
        if kind == "newline":
            first = True
        style = STYLE_OF.get(kind, "")
        parts = tok.split("\n")
        for j, part in enumerate(parts):
            if j:
                lines.append([])
            if part:
                lines[-1].append((style, part))
    return lines


def make_lexer(get_macros: Callable[[], Iterable[str]]):
    from prompt_toolkit.lexers import Lexer

    class PtrLexer(Lexer):
        """Highlights PTR by simple token classes (see :func:`tokens`)."""

        def lex_document(self, document):
            lines = highlight(document.text, get_macros())

            def get_line(n: int):
                return lines[n] if n < len(lines) else []
            return get_line

    return PtrLexer()


def make_completer(get_view: Callable[[], View], get_frames: Callable[[], tuple]):
    from prompt_toolkit.completion import Completer, Completion, PathCompleter
    from prompt_toolkit.document import Document

    paths = PathCompleter(expanduser=True)

    class PtrCompleter(Completer):
        """Commands and macros at the start of a statement; nodes after @ | ← kill copy
        show edit; scene frames after hand touch; files after save load al use."""

        def get_completions(self, document, complete_event):
            before = document.text_before_cursor
            stmt = re.split(r"[;\n]", before)[-1]
            m = re.search(r"[A-Za-z0-9_.:$~/\-]*$", stmt)
            word = m.group(0)
            head = stmt[: m.start()]
            toks = [(k, t) for k, t in tokens(head) if k not in ("space", "comment", "newline")]
            view = get_view()
            first = toks[0][1].lower() if toks else ""

            def offer(cands, meta):
                low = word.lower()
                for c in cands:
                    if c.lower().startswith(low) and c.lower() != low:
                        yield Completion(c, start_position=-len(word), display_meta=meta)

            if first in PATH_WORDS and len(toks) == 1:
                yield from paths.get_completions(Document(word, len(word)), complete_event)
                return
            if not toks:
                if ":" in word:
                    return
                yield from offer(STATEMENT_WORDS, "command")
                yield from offer(view.macros, "macro")
                yield from offer(REPL_COMMANDS, "REPL")
                return
            last_kind, last = toks[-1]
            if first == "hand":
                if len(toks) == 1:
                    yield from offer(("touch", "joints", "bend"), "hand action")
                elif len(toks) == 2 and toks[1][1].lower() == "touch":
                    yield from offer(get_frames(), "scene frame")
                return
            if first == "set":
                if len(toks) == 1:
                    yield from offer(("units", "noise", "seed"), "setting")
                elif len(toks) == 2 and toks[1][1].lower() == "units":
                    yield from offer(("inches", "cm", "mm", "m"), "unit")
                return
            if first == "help" and len(toks) == 1:
                yield from offer(sorted(HELP), "help")
                return
            if last_kind in ("loc", "arrow") or (len(toks) == 1 and first in ("kill", "copy", "show", "edit")):
                yield from offer(view.names, "node")

    return PtrCompleter()


