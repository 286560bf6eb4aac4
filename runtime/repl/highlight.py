"""Highlighting of PTR text in the input line: the language's own tokenizer
(:func:`pointing.lang.lexer.tokenize`, the grammar's terminals, the same one the
Pygments lexer ``ptr`` uses), its kinds turned into prompt_toolkit style fragments.
"""
from __future__ import annotations

from typing import Callable, Iterable

from pointing.lang.lexer import tokenize
from pointing.lang.lexicon import lexicon
from pointing.runtime.repl.core import REPL_COMMANDS

_LX = lexicon()
KEYWORDS = _LX.keywords                 # command words, from the grammar
STATEMENT_WORDS = _LX.statement_words   # the words that begin a statement
PATH_WORDS = _LX.path_words             # save load al use: a file name follows

__all__ = ["KEYWORDS", "STATEMENT_WORDS", "PATH_WORDS", "STYLE_OF", "tokens", "highlight",
           "make_lexer"]


def tokens(text: str) -> list[tuple[str, str]]:
    """(kind, text) tokens of PTR text (see :mod:`pointing.lang.lexer`); never fails."""
    return [(t.kind, t.text) for t in tokenize(text)]


STYLE_OF = {
    "comment": "class:pt.comment", "string": "class:pt.string", "path": "class:pt.string",
    "frame": "class:pt.frame", "register": "class:pt.register", "arrow": "class:pt.arrow",
    "exch": "class:pt.arrow", "pop": "class:pt.arrow", "number": "class:pt.number",
    "nav": "class:pt.op", "op": "class:pt.op", "loc": "class:pt.loc", "param": "class:pt.param",
    "keyword": "class:pt.keyword", "literal": "class:pt.literal", "name": "class:pt.name",
    "macro": "class:pt.macro", "sep": "", "eq": "", "space": "", "newline": "",
    "other": "class:pt.other",
}


def highlight(text: str, macros: Iterable[str] = ()) -> list[list[tuple[str, str]]]:
    """Style fragments per line (a ``{`` comment may span lines)."""
    lines: list[list[tuple[str, str]]] = [[]]
    first = True
    for tok in tokenize(text, macros):
        kind = tok.kind
        if kind == "name" and first and tok.text.lower() in REPL_COMMANDS:
            kind = "keyword"
        if kind not in ("space", "comment", "newline"):
            first = kind == "sep"
        if kind == "newline":
            first = True
        style = STYLE_OF.get(kind, "")
        parts = tok.text.split("\n")
        for j, part in enumerate(parts):
            if j:
                lines.append([])
            if part:
                lines[-1].append((style, part))
    return lines


def make_lexer(get_macros: Callable[[], Iterable[str]]):
    from prompt_toolkit.lexers import Lexer

    class PtrLexer(Lexer):
        """Highlights PTR by the language's token kinds (see :func:`tokens`)."""

        def lex_document(self, document):
            lines = highlight(document.text, get_macros())

            def get_line(n: int):
                return lines[n] if n < len(lines) else []
            return get_line

    return PtrLexer()
